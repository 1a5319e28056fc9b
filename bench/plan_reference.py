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
ratio planner / reference a hair above the planner's true ratio. For the same reason a
polygonised arc never narrows a gap: a doorway of 5 mm stays at least 5 mm wide.

Exact for narrow gaps, whatever the union's floating-point noise: the rings are cleaned of
repeated points (``SNAP_M`` apart or less: ``union_all`` leaves pairs 1e-15 m apart where two
grown walls overlap, and the turn at such a pair reads as none, which dropped the corner where
an arc meets a straight side and cut the graph in two), every vertex that is not a reflex one
of the free region (a convex obstacle corner, or one on a straight side) is a node, turns and
tangency are judged on unit vectors, and an edge is free when the free region grown by
``SNAP_M`` covers it (a segment along a side through a union's vertex may pass 1e-16 m out).
``SNAP_M`` (1 nm) opens no gap and closes none that the bench builds (5 mm and up).
"""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import shapely
from shapely.geometry import Point, Polygon, box
from shapely.geometry.polygon import orient

QUAD_SEGS = 12
#: Points of one ring this close (m) are one; edges are tested against the free region grown
#: by this much.
SNAP_M = 1e-9
#: A vertex whose turn (sine of the angle between unit edge vectors) is above this is a reflex
#: vertex of the free region (a concave corner of the obstacles' union), never on a shortest path.
_REFLEX_SIN = 1e-9
#: Tangency at a vertex: the products of the sines of its neighbours' sides down to this count
#: as on one side (a neighbour on the line itself).
_TANGENT_EPS = 1e-12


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
    """Each ring of the free region as (K, 2) vertices, free space on the left, no two
    consecutive ones within ``SNAP_M``."""
    polys = list(region.geoms) if hasattr(region, "geoms") else [region]
    for p in polys:
        if p.is_empty:
            continue
        p = orient(p, 1.0)  # exterior counter-clockwise, holes clockwise: free on the left
        for ring in (p.exterior, *p.interiors):
            yield _dedupe(np.asarray(ring.coords)[:-1])


def _dedupe(ring: np.ndarray) -> np.ndarray:
    """The ring without the vertices within ``SNAP_M`` of the last one kept (cyclically)."""
    keep = [0]
    for i in range(1, len(ring)):
        if np.hypot(*(ring[i] - ring[keep[-1]])) > SNAP_M:
            keep.append(i)
    while len(keep) > 1 and np.hypot(*(ring[keep[-1]] - ring[keep[0]])) <= SNAP_M:
        keep.pop()
    return ring[keep]


def _unit(v):
    n = np.hypot(v[..., 0], v[..., 1])[..., None]
    return v / np.maximum(n, 1e-300)


class Reference:
    """The free region of one room and the visibility edges among its reflex vertices, built
    once; :meth:`length` adds the start and the goal."""

    def __init__(self, obstacles, clearance: float, floor):
        self.region = free_region(obstacles, clearance, floor)
        shapely.prepare(self.region)
        self._tested = self.region.buffer(SNAP_M, quad_segs=2)
        shapely.prepare(self._tested)
        verts, prevs, nexts = [], [], []
        for ring in _rings(self.region):
            if len(ring) < 3:
                continue
            prv, nxt = np.roll(ring, 1, axis=0), np.roll(ring, -1, axis=0)
            turn = _cross2(_unit(ring - prv), _unit(nxt - ring))
            # a right turn with free on the left is a convex obstacle corner; no turn, a vertex
            # on a straight side (kept: a path along the side passes it); a left turn, reflex
            keep = turn <= _REFLEX_SIN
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
            keep &= self._tangent(k, p, d)
        i, j, a, b = i[keep], j[keep], a[keep], b[keep]
        if i.size == 0:
            return
        ok = self._free(a, b)
        length = np.hypot(*(b[ok] - a[ok]).T)
        self.graph.add_weighted_edges_from(zip(i[ok].tolist(), j[ok].tolist(), length.tolist()))

    def _tangent(self, k, p, d):
        """Whether the lines through vertices k = p along d keep the vertices' two ring
        neighbours on one side (a bitangent there: a shortest path may turn at it)."""
        u = _unit(d)
        s1 = _cross2(u, _unit(self.prv[k] - p))
        s2 = _cross2(u, _unit(self.nxt[k] - p))
        return s1 * s2 >= -_TANGENT_EPS

    def _free(self, a, b):
        """(M,) bool: whether the segments a[m]-b[m] lie in the free region (grown by
        ``SNAP_M``)."""
        return shapely.covers(self._tested, shapely.linestrings(np.stack([a, b], axis=1)))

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
        if self._free(s[None], g[None])[0]:
            return float(np.hypot(*(g - s)))
        gr = self.graph.copy()
        n = len(self.v)
        js = np.arange(n)
        for node, p in (("S", s), ("G", g)):
            gr.add_node(node)
            a = np.broadcast_to(p, (n, 2))
            d = self.v - a
            keep = np.hypot(d[:, 0], d[:, 1]) > 0.0
            keep &= self._tangent(js, self.v, d)
            jj = js[keep]
            ok = self._free(a[keep], self.v[jj])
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
