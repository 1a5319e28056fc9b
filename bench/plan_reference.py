"""An independent exact shortest path among grown obstacles, for the planner's bench and tests.

Built with shapely and networkx, not with anything in :mod:`bas.planning`: each obstacle is
grown by the clearance with ``shapely.buffer`` (a circle becomes a polygon of ``4 * QUAD_SEGS``
sides, a rectangle gets rounded corners: the Minkowski sum with a disc, polygonised), the free
region is the floor minus their union, and the shortest path is Dijkstra's on the reduced
visibility graph of the free region's reflex vertices (the obstacles' convex corners), each edge
tested with ``shapely.covers``.

The buffered polygons are inscribed in the true arcs (their vertices lie on them), so the free
region is a little larger than the true one: the reference length is a hair *below* the true
optimum (by at most ``1 - cos(pi / (4 QUAD_SEGS))`` of the arc lengths, 0.21 % at 12), and a
ratio planner / reference a hair above the planner's true ratio.
"""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import shapely
from shapely.geometry import Point, Polygon, box
from shapely.geometry.polygon import orient

QUAD_SEGS = 12


def grown_polygon(ob, clearance: float):
    """The obstacle (a bas.planning Circle or Rect, read by its fields) grown by
    ``clearance`` m, as a shapely polygon."""
    if hasattr(ob, "radius"):
        return Point(ob.center).buffer(ob.radius + clearance, quad_segs=QUAD_SEGS)
    hx, hz = ob.half_size
    a = math.radians(ob.angle_deg)
    ex = np.array([math.cos(a), -math.sin(a)])  # local +x in world (x, z)
    ez = np.array([math.sin(a), math.cos(a)])  # local +z
    c = np.asarray(ob.center, float)
    corners = [c + su * hx * ex + sw * hz * ez for su, sw in ((1, 1), (-1, 1), (-1, -1), (1, -1))]
    poly = Polygon(corners)
    r = getattr(ob, "corner_radius", 0.0)
    if r > 0.0:  # an already rounded rectangle: shrink its core, then grow it back
        poly = poly.buffer(-r, join_style="mitre").buffer(r, quad_segs=QUAD_SEGS)
    if clearance > 0.0:
        poly = poly.buffer(clearance, quad_segs=QUAD_SEGS)
    return poly


def free_region(obstacles, clearance: float, floor):
    """The floor ``(x0, z0, x1, z1)`` minus the grown obstacles."""
    region = box(*floor)
    if obstacles:
        region = region.difference(
            shapely.union_all([grown_polygon(o, clearance) for o in obstacles])
        )
    return region


def _rings(region):
    polys = list(region.geoms) if hasattr(region, "geoms") else [region]
    for p in polys:
        if p.is_empty:
            continue
        p = orient(p, 1.0)  # exterior counter-clockwise, holes clockwise: free on the left
        yield np.asarray(p.exterior.coords)[:-1]
        for hole in p.interiors:
            yield np.asarray(hole.coords)[:-1]


class Reference:
    """The free region of one room and the visibility edges among its reflex vertices, built
    once; :meth:`length` adds the start and the goal."""

    def __init__(self, obstacles, clearance: float, floor):
        self.region = free_region(obstacles, clearance, floor)
        shapely.prepare(self.region)
        verts, prevs, nexts = [], [], []
        for ring in _rings(self.region):
            if len(ring) < 3:
                continue
            prv, nxt = np.roll(ring, 1, axis=0), np.roll(ring, -1, axis=0)
            turn = _cross2(ring - prv, nxt - ring)
            keep = turn < -1e-14  # a right turn with free on the left: a convex obstacle corner
            verts.append(ring[keep])
            prevs.append(prv[keep])
            nexts.append(nxt[keep])
        self.v = np.concatenate(verts) if verts else np.zeros((0, 2))
        self.prv = np.concatenate(prevs) if prevs else np.zeros((0, 2))
        self.nxt = np.concatenate(nexts) if nexts else np.zeros((0, 2))
        n = len(self.v)
        self.graph = nx.Graph()
        self.graph.add_nodes_from(range(n))
        for lo in range(0, n, 256):  # pairs in chunks of rows, to bound the memory
            i, j = np.nonzero(np.triu(np.ones((min(256, n - lo), n), dtype=bool), lo + 1))
            i = i + lo
            self._add(i, j, self.v[i], self.v[j], True)

    def _add(self, i, j, a, b, both: bool):
        """Add the free bitangent edges a[k]-b[k] between nodes i[k] and j[k] (a the vertex
        i, or the start or goal when not ``both``)."""
        d = b - a
        keep = np.hypot(d[:, 0], d[:, 1]) > 0.0
        ends = ((i, a), (j, b)) if both else ((j, b),)
        for k, p in ends:
            # a bitangent: the line keeps the vertex's two ring neighbours on one side
            s1 = _cross2(d, self.prv[k] - p)
            s2 = _cross2(d, self.nxt[k] - p)
            keep &= s1 * s2 >= -1e-18
        i, j, a, b = i[keep], j[keep], a[keep], b[keep]
        if i.size == 0:
            return
        ok = shapely.covers(self.region, shapely.linestrings(np.stack([a, b], axis=1)))
        length = np.hypot(*(b[ok] - a[ok]).T)
        self.graph.add_weighted_edges_from(zip(i[ok].tolist(), j[ok].tolist(), length.tolist()))

    def covers_path(self, points, tol: float = 1e-6) -> bool:
        """Whether the polyline stays in the free region grown by ``tol`` m."""
        line = shapely.linestrings(np.asarray(points, float))
        return bool(self.region.buffer(tol, quad_segs=2).covers(line))

    def length(self, start, goal) -> float | None:
        """Length (m) of the shortest path from start to goal, or ``None`` when there is none
        (or an end is not in the free region)."""
        s, g = np.asarray(start, float), np.asarray(goal, float)
        if not (self.region.covers(Point(s)) and self.region.covers(Point(g))):
            return None
        if self.region.covers(shapely.linestrings([s, g])):
            return float(np.hypot(*(g - s)))
        gr = self.graph.copy()
        n = len(self.v)
        js = np.arange(n)
        for node, p in (("S", s), ("G", g)):
            gr.add_node(node)
            a = np.broadcast_to(p, (n, 2))
            d = self.v - a
            keep = np.hypot(d[:, 0], d[:, 1]) > 0.0
            s1 = _cross2(d, self.prv - self.v)
            s2 = _cross2(d, self.nxt - self.v)
            keep &= s1 * s2 >= -1e-18
            jj = js[keep]
            ok = shapely.covers(
                self.region, shapely.linestrings(np.stack([a[keep], self.v[jj]], 1))
            )
            ln = np.hypot(*(self.v[jj[ok]] - p).T)
            gr.add_weighted_edges_from((node, int(k), float(w)) for k, w in zip(jj[ok], ln))
        try:
            return float(nx.shortest_path_length(gr, "S", "G", weight="weight"))
        except nx.NetworkXNoPath:
            return None


def _cross2(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def shortest_length(start, goal, obstacles, clearance: float, floor) -> float | None:
    """:meth:`Reference.length` for one query."""
    return Reference(obstacles, clearance, floor).length(start, goal)
