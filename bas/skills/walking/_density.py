"""The pace of a walker among walkers: shorter steps where the crowd ahead is dense, the walk's
own pace where it is free (docs/walking.md, "Crowds").

People slow down as the crowd round them thickens; the relation between the density of a
crowd and its walking speed is its fundamental diagram. Weidmann's (U. Weidmann,
"Transporttechnik der Fussgaenger", ETH Zuerich, Schriftenreihe IVT 90, 1993) fits the
measurements of many studies::

    v(rho) = v_free * (1 - exp(-GAMMA * (1 / rho - 1 / RHO_MAX)))

with ``rho`` in persons per square metre, ``GAMMA`` = 1.913 persons/m^2 and ``RHO_MAX`` =
5.4 persons/m^2 (the jam density: nobody moves). Up to ``FREE_RHO`` (1 person/m^2: J. J.
Fruin, "Pedestrian Planning and Design", 1971: on walkways normal speed is still possible to
about 1 m^2 a person, at the border of his levels of service D and E, below which it is
restricted for everybody) a walker walks its own pace to the bit; beyond, the diagram
normalised to 1 there. (Normalised at 0.5 persons/m^2 instead, two walkers side by side
ahead slowed a third: the shipped bar scene's walks changed, and no crowd figure improved.)

The density a walker sees is that of the other walkers in the half-disc of radius
``AHEAD_M`` in front of it (towards where it steers): people adapt to the crowd they walk
into, not to the one behind them. The walk keeps its cadence (its stage: a swing's frames)
and takes the step that walks the diagram's speed at that cadence, as :func:`pace_for` makes
a speed's stride at its stage: ``step = v * 3 * stage / fps``, as a fraction of a full stride
``asin(step / 2 L) / (MAX_STRIDE_DEG / 2)``. Its speed never falls under ``MIN_SPEED_MPS``.
"""

from __future__ import annotations

import math

import numpy as np

from bas.skills.walking._gait import MAX_STRIDE_DEG, leg_length_m
from bas.skills.walking._places import walks_of

#: Weidmann's fundamental diagram: its shape (persons/m^2) and jam density (persons/m^2).
GAMMA = 1.913
RHO_MAX = 5.4
#: Up to this density (persons/m^2) a walker walks its free pace.
FREE_RHO = 1.0
#: The half-disc ahead whose walkers make the density a walker sees, radius (m).
AHEAD_M = 1.5
#: The slowest crowd pace, m/s (a shuffle in a dense crowd).
MIN_SPEED_MPS = 0.3


def weidmann(rho: float) -> float:
    """Weidmann's speed at density ``rho`` (persons/m^2) over the free speed, 0 to 1, normalised
    to 1 up to ``FREE_RHO``."""
    if rho <= FREE_RHO:
        return 1.0
    if rho >= RHO_MAX:
        return 0.0

    def raw(r):
        return 1.0 - math.exp(-GAMMA * (1.0 / r - 1.0 / RHO_MAX))

    return raw(rho) / raw(FREE_RHO)


def density_ahead(pos, forward, others) -> float:
    """The density (persons/m^2) of the points ``others`` (K, 2) in the half-disc of radius
    ``AHEAD_M`` in front of ``pos`` facing the floor direction ``forward`` (need not be
    unit)."""
    others = np.asarray(others, float).reshape(-1, 2)
    if not len(others):
        return 0.0
    f = np.asarray(forward, float)
    n = float(np.hypot(*f))
    rel = others - np.asarray(pos, float)
    near = np.hypot(*rel.T) < AHEAD_M
    if n > 1e-9:
        near &= rel @ (f / n) > 0.0
    return float(near.sum()) / (0.5 * math.pi * AHEAD_M**2)


def crowd_stride(free_stride: float, stage: int, fps: int, figure, rho: float) -> float:
    """The stride fraction (of a full stride) a walker whose free stride is ``free_stride``, at
    ``stage`` frames a stage and ``fps``, takes at density ``rho``: the free one up to
    ``FREE_RHO``, else the one that walks Weidmann's speed at the walk's cadence (not under
    ``MIN_SPEED_MPS``, not over the free stride)."""
    k = weidmann(rho)
    if k >= 1.0:
        return free_stride
    leg = leg_length_m(figure)
    half = math.radians(MAX_STRIDE_DEG / 2.0)
    free_step = 2.0 * leg * math.sin(free_stride * half)
    free_speed = free_step * fps / (3 * stage)
    speed = max(MIN_SPEED_MPS, k * free_speed)
    step = min(free_step, speed * 3 * stage / fps)
    return min(free_stride, math.asin(min(1.0, step / (2.0 * leg))) / half)


def pace_stride(walk, pos) -> float:
    """The stride fraction ``walk`` (a ``_WalkTo``) takes from ``pos`` (its rest point, m) at
    its next swing: :func:`crowd_stride` of the density of the other walkers (walks under way)
    ahead of it, towards the point it steers at."""
    body, world = walk.body, walk.world
    others = [
        w.body.actor.position()
        for n, w in walks_of(world).items()
        if n != walk.name and w.actor is world.cast.actors.get(n) and not w.process.done
    ]
    if not others or not walk.path:
        return walk.free_stride
    _, _, aim = walk.aim(pos)
    rho = density_ahead(pos, aim - pos, others)
    return crowd_stride(walk.free_stride, body.stage, world.fps, body.actor.figure, rho)
