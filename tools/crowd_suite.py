"""The crowd suite (issue 17): seeded scenes of many walkers built with the World API, and the
figures measured from their frame states only.

Scenarios (``SCENARIOS``, built by :func:`scenario`):

* ``circle_8``, ``circle_16``, ``circle_32``: walkers evenly on a circle, each walking to the
  point opposite (a seeded phase; exactly symmetric otherwise);
* ``lane_10``, ``lane_25``: two facing rows 6 m apart, 0.9 m between neighbours, each walking
  to the spot opposite (the lane swaps of 2x10 and 2x25);
* ``door_20``: 20 walkers in a block walking through a 1.2 m doorway in a wall of two boxes;
* ``cross_10``: two perpendicular flows of 10 (blocks of 2x5) crossing at the centre;
* ``room_30``: 30 walkers with seeded random starts and goals among the props of a furnished
  room (tables, chairs, a counter, a sofa, shelves).

Figures (:func:`measure`), over the walkers of one run or of the suite:

* ``arrival_rate``: walkers whose ``walk_to`` ended ok with the body within 0.1 m of its goal,
  over all walkers (a walk that failed, or still walked when the clock ran out, did not arrive);
* ``min_body_gap_m``: least distance between two bodies' bounding circles over all frames;
* ``time_ratio_p90``: the 90th percentile over walkers that arrived both ways of the frames
  to arrive over the frames of the same walk alone (the same props, no other walker);
* ``foot_skate_frames``: actor-frames in which a foot in contact with the floor (its ankle and
  toe tip within ``CONTACT_M`` of it in this frame and the one before) moves more than
  ``SKATE_M`` on the floor;
* ``us_per_walker_frame``: wall time of :meth:`World.step` only, per walker and frame.

    .venv/bin/python tools/crowd_suite.py [--avoid plan|orca] [--plot DIR] [NAME ...]

prints one line per scenario (default: all), under it each failed walk's reason, each reason
found untrue ("NOT TRUE"), each make-way failure ("make way: ...": an arrived walker asked to
step aside whose make_way failed, with the reason, or that ended off its goal;
tools/crowd_ends.py) and the walkers out of clock, and then the suite's figures;
``--avoid orca`` walks every walker with ``walk_to(..., avoid="orca")`` (the default:
walk_to's default, "plan"; the environment's ``BAS_CROWD_AVOID`` sets it too); ``--plot
DIR`` also draws each scenario's top view (``DIR/NAME.png``: props, goals, the bodies'
tracks and their circles at a few frames);
``--seeds N`` runs variants 0..N of each (``NAME@K``: tools/crowd_variants.py);
``BAS_ROOT=/path/to/checkout`` measures that checkout's ``bas`` (a before/after comparison).
"""

from __future__ import annotations

import math
import os
import re
import sys
import time
from dataclasses import dataclass, field
from types import SimpleNamespace

ROOT = os.environ.get("BAS_ROOT", os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.abspath(ROOT))

import numpy as np  # noqa: E402

from bas.defaults import default_world  # noqa: E402
from bas.figures import builtin_figure  # noqa: E402
from bas.simulate import World  # noqa: E402

try:  # a checkout before issue 17 (BAS_ROOT) has no walk_crowd: one walk_to per walker
    from bas.skills.walking import walk_crowd
except ImportError:
    walk_crowd = None

#: walk_to's avoid= for every walker ("" for its default) unless a call names its own:
#: BAS_CROWD_AVOID=orca measures ORCA
AVOID = os.environ.get("BAS_CROWD_AVOID", "")
SEED = 17
FPS = 25
FIG = builtin_figure("human")
ARRIVED_M = 0.1  # a walk that ended ok arrived if the body stands this close to its goal
CONTACT_M = 1e-4  # a foot is on the floor when its ankle and toe are this low (m)
SKATE_M = 0.0005  # ... and it skates when either moves more than this on the floor in a frame
SCENARIOS = (
    "circle_8",
    "circle_16",
    "circle_32",
    "lane_10",
    "lane_25",
    "door_20",
    "cross_10",
    "room_30",
)
#: the scenes the tests run: a circle swap of 4 in the fast tier, circle_8 and lane_10 in the
#: slow one (``make test``)
FAST = ("circle_4", "circle_8", "lane_10")


@dataclass
class Scenario:
    """A crowd scene: props ``(name, kind, size, (x, z), facing_deg)`` and walkers
    ``(name, (x, z), facing_deg, (gx, gz))``; ``clock`` frames at most (None: the walks'
    own bounds, :func:`clock_of`)."""

    name: str
    walkers: list[tuple[str, tuple[float, float], float, tuple[float, float]]]
    props: list[tuple[str, str, tuple[float, float, float], tuple[float, float], float]] = field(
        default_factory=list
    )
    clock: int | None = None


def _facing(a, b) -> float:
    """Heading (degrees, 0 = +x, positive towards -z) from floor point a to b."""
    return math.degrees(math.atan2(-(b[1] - a[1]), b[0] - a[0]))


def _walker(name, start, goal, facing=None):
    start = (float(start[0]), float(start[1]))
    goal = (float(goal[0]), float(goal[1]))
    return (name, start, _facing(start, goal) if facing is None else float(facing), goal)


def _circle(n, rng) -> Scenario:
    r = max(3.0, n * 0.9 / (2 * math.pi))
    phase = rng.uniform(0, 2 * math.pi)
    out = []
    for i in range(n):
        a = phase + 2 * math.pi * i / n
        p = (r * math.cos(a), r * math.sin(a))
        out.append(_walker(f"w{i}", p, (-p[0], -p[1])))
    return Scenario(f"circle_{n}", out)


def _lane(n) -> Scenario:
    out = []
    for i in range(n):
        z = (i - (n - 1) / 2) * 0.9
        out.append(_walker(f"a{i}", (-3.0, z), (3.0, z)))
        out.append(_walker(f"b{i}", (3.0, z), (-3.0, z)))
    return Scenario(f"lane_{n}", out)


def _door() -> Scenario:
    gap, thick, length = 1.2, 0.2, 6.0
    props = [
        ("wall_n", "box", (thick, 2.0, length), (0.0, -(gap / 2 + length / 2)), 0.0),
        ("wall_s", "box", (thick, 2.0, length), (0.0, gap / 2 + length / 2), 0.0),
    ]
    out = []
    for i in range(20):
        row, col = divmod(i, 5)
        z = (col - 2) * 0.9
        out.append(_walker(f"d{i}", (-2.0 - 0.9 * row, z), (2.0 + 0.9 * (3 - row), z)))
    return Scenario("door_20", out, props)


def _cross() -> Scenario:
    out = []
    for i in range(10):
        row, col = divmod(i, 5)
        s = (col - 2) * 0.9
        out.append(_walker(f"e{i}", (-5.0 - 0.9 * row, s), (5.0 - 0.9 * row, s)))
        out.append(_walker(f"n{i}", (s, 5.0 + 0.9 * row), (s, -5.0 + 0.9 * row)))
    return Scenario("cross_10", out)


def _room(rng) -> Scenario:
    props = [
        ("counter", "counter", (3.0, 1.1, 0.6), (0.0, -4.2), 0.0),
        ("sofa", "box", (2.0, 0.8, 0.8), (-3.6, 2.5), 90.0),
        ("shelf", "box", (1.6, 1.8, 0.4), (4.6, 1.0), 90.0),
    ]
    for k, (x, z) in enumerate([(-2.0, -1.0), (1.8, 1.6), (-0.4, 2.8), (2.4, -2.0)]):
        props.append((f"t{k}", "table", (0.9, 0.75, 0.9), (x, z), 0.0))
        props.append((f"c{k}", "chair", (0.45, 0.9, 0.45), (x + 0.75, z + 0.1), 0.0))
    # free points: 0.45 m (+ the body radius) from every prop's bounding circle, 0.8 m apart
    centres = np.array([p[3] for p in props])
    radii = np.array([0.5 * math.hypot(p[2][0], p[2][2]) for p in props])

    def free(taken):
        while True:
            q = rng.uniform(-5.5, 5.5, 2)
            if (np.hypot(*(centres - q).T) - radii).min() < FIG.radius + 0.45:
                continue
            if taken and np.hypot(*(np.array(taken) - q).T).min() < 0.8:
                continue
            return (float(q[0]), float(q[1]))

    starts, goals = [], []
    for _ in range(30):
        starts.append(free(starts))
        while True:
            g = free(goals)
            if math.dist(g, starts[-1]) >= 3.0:
                goals.append(g)
                break
    out = [
        _walker(f"r{i}", s, g, facing=rng.uniform(-180, 180))
        for i, (s, g) in enumerate(zip(starts, goals))
    ]
    return Scenario("room_30", out, props)


def _tool(name: str):
    """tools/NAME.py, beside this file (crowd_variants: the seeded variants ``NAME@K``;
    crowd_ends: the clock, the make-way failures)."""
    if name not in sys.modules:
        import importlib.util

        path = os.path.join(os.path.dirname(os.path.abspath(__file__)), f"{name}.py")
        spec = importlib.util.spec_from_file_location(name, path)
        sys.modules[name] = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(sys.modules[name])
    return sys.modules[name]


def scenario(name: str) -> Scenario:
    """The scenario ``name`` of :data:`SCENARIOS` (each seeded on its own), or a circle swap
    of another size, ``circle_N`` (the tests' small one: seeded by its size); ``NAME@K``, its
    seeded variant K (tools/crowd_variants.py; ``@0``: the scenario itself)."""
    if "@" in name:  # this module's names (another copy may be sys.modules["crowd_suite"])
        return _tool("crowd_variants").variant(SimpleNamespace(**globals()), name)
    kind, _, n = name.partition("_")
    if name in SCENARIOS:
        rng = np.random.default_rng([SEED, SCENARIOS.index(name)])
    elif kind == "circle" and n.isdigit() and int(n) >= 2:
        rng = np.random.default_rng([SEED, 100 + int(n)])
    else:
        raise ValueError(f"no crowd scenario {name!r}: one of {', '.join(SCENARIOS)} or circle_N")
    if kind == "circle":
        return _circle(int(n), rng)
    if kind == "lane":
        return _lane(int(n))
    if kind == "door":
        return _door()
    if kind == "cross":
        return _cross()
    return _room(rng)


def build(sc: Scenario, only: tuple[str, ...] | None = None) -> World:
    """A world with the scenario's props and walkers (``only`` those named)."""
    world = default_world(FPS, figures={"human": FIG})
    for name, kind, size, pos, facing in sc.props:
        world.cast.create_prop(name, kind, size, position=pos, facing_deg=facing)
    for name, start, facing, _ in sc.walkers:
        if only is None or name in only:
            world.create_actor(name, position=start, facing_deg=facing)
    return world


@dataclass
class Run:
    """What one run of a scenario left: per walker its completion (``None`` when the clock
    ran out), who still ran a skill at the end, and per frame the bodies' and feet's
    positions from the frame states."""

    names: list[str]
    goals: np.ndarray  # (N, 2)
    radii: np.ndarray  # (N,)
    done: dict  # name -> Completion
    body: np.ndarray  # (F, N, 2) floor position of each body
    ankle: np.ndarray  # (F, N, 2, 3) each foot's ankle (the foot limb's origin), l then r
    toe: np.ndarray  # (F, N, 2, 3) each foot's toe tip
    frames: int
    step_s: float  # wall time of World.step only
    #: walkers with a skill still running at the end (making way for a late walker: it did
    #: not end on its place)
    busy: list = field(default_factory=list)
    #: the completions of ``make_way`` (walkers asked to step aside), in the order they came
    make_way: list = field(default_factory=list)


def clock_of(world) -> int:
    """The frames to run a world whose walks have all started (tools/crowd_ends.py)."""
    return _tool("crowd_ends").clock_of(world)


def run(
    sc: Scenario,
    only: tuple[str, ...] | None = None,
    record: bool = True,
    avoid: str | None = None,
) -> Run:
    """Run the scenario's walks (``walk_to`` to each goal, all at frame 0, with ``avoid`` as
    walk_to's ``avoid=``: None for :data:`AVOID`, "" for walk_to's default) until every walk
    has ended or the clock runs out."""
    avoid = AVOID if avoid is None else avoid
    world = build(sc, only)
    walkers = [w for w in sc.walkers if only is None or w[0] in only]
    got = []
    world.listeners.append(got.append)
    moves = [(name, f"{goal[0]:.4f},{goal[1]:.4f}") for name, _, _, goal in walkers]
    if walk_crowd is None:
        procs = {world.run_skill(n, "walk_to", g).process: n for n, g in moves}
    else:
        extra = {"avoid": avoid} if avoid else {}
        procs = {m.invocation.process: m.actor for m in walk_crowd(world, moves, **extra)}
    names = [w[0] for w in walkers]
    body, ankle, toe = [], [], []
    step_s, frames = 0.0, 0
    clock = clock_of(world) if sc.clock is None else sc.clock
    for frames in range(1, clock + 1):  # noqa: B007 (the frames it took)
        t0 = time.perf_counter()
        state = world.step()
        step_s += time.perf_counter() - t0
        if record:
            a = [state.actors[n] for n in names]
            root = list(a[0].parents).index(-1)
            body.append([s.limb2world[root][[0, 2], 3] for s in a])
            ankle.append([[s.limb(f"{f}_foot")[:3, 3] for f in "lr"] for s in a])
            toe.append([[s.tip[s.limbs.index(f"{f}_foot")] for f in "lr"] for s in a])
        # every walk ended, and nobody still making way for another (walking._giveway)
        if set(procs) <= {c.process for c in got} and all(
            a.motion.is_idle() for a in world.cast.actors.values()
        ):
            break
    done = {procs[c.process]: c for c in got if c.process in procs}
    return Run(
        names,
        np.array([w[3] for w in walkers]),
        np.array([world.cast.actors[n].radius for n in names]),
        done,
        np.array(body).reshape(-1, len(names), 2),
        np.array(ankle).reshape(-1, len(names), 2, 3),
        np.array(toe).reshape(-1, len(names), 2, 3),
        frames,
        step_s,
        [n for n in names if not world.cast.actors[n].motion.is_idle()],
        [c for c in got if c.skill == "make_way"],
    )


# -- the figures, from the frame states ---------------------------------------------------------


def arrived(r: Run) -> np.ndarray:
    """(N,) bool: the walk ended ok with the body within ``ARRIVED_M`` of its goal."""
    end = r.body[-1]
    ok = np.array([n in r.done and r.done[n].ok for n in r.names])
    return ok & (np.hypot(*(end - r.goals).T) <= ARRIVED_M)


def min_body_gap(body: np.ndarray, radii: np.ndarray) -> float:
    """Least distance (m) between two bounding circles over all frames: body (F, N, 2)."""
    if body.shape[1] < 2:
        return math.inf
    i, j = np.triu_indices(body.shape[1], 1)
    d = np.hypot(*(body[:, i] - body[:, j]).transpose(2, 0, 1)) - (radii[i] + radii[j])
    return float(d.min())


def foot_skate_frames(ankle: np.ndarray, toe: np.ndarray) -> int:
    """Actor-frames in which a foot on the floor (ankle and toe within ``CONTACT_M`` of it in
    this frame and the one before) moves more than ``SKATE_M`` along the floor: ankle and toe
    (F, N, 2, 3)."""
    if len(ankle) < 2:
        return 0
    down = (np.abs(ankle[..., 1]) < CONTACT_M) & (np.abs(toe[..., 1]) < CONTACT_M)
    held = down[1:] & down[:-1]
    move = np.maximum(
        np.hypot(*(ankle[1:] - ankle[:-1])[..., [0, 2]].transpose(3, 0, 1, 2)),
        np.hypot(*(toe[1:] - toe[:-1])[..., [0, 2]].transpose(3, 0, 1, 2)),
    )
    return int((held & (move > SKATE_M)).any(axis=2).sum())


#: A walker named in a failure's reason stood this close (m, between the bounding circles) to
#: the one that failed, at the frame it failed; one it was "blocked by" that close to the way
#: the reason names ("on its way to (x, z)": the segment from where it stood to that point;
#: a reason naming none, the segment towards its goal, ``WAY_M`` long at most)
NEAR_M = 1.0
WAY_M = 2.0
_BLOCK_M = 0.5
#: One it let reach its place first has its goal this close (m) to the walker's (the places
#: judged together, walking._places._GROUP_M)
PLACES_M = 3.0


def _quoted(reason: str) -> list[str]:
    return re.findall(r"'([^']*)'", reason)


def reason_problems(sc: Scenario, r: Run) -> list[str]:
    """Each failure of the run whose reason is not true of the frame states, as a sentence
    (empty: every reason checks out). At the frame a walk failed: every actor its reason
    names stood within ``NEAR_M`` of the walker (a prop it names: its bounding circle), or,
    for those it says enclose a point ("the goal (x, z) is enclosed by ..."), of a body of
    the walker's size at that point; one that ``blocked`` it, within ``_BLOCK_M`` of the way
    it names (from where it stood to the point "on its way to (x, z)"; naming none, towards its
    goal); a position ``(x, z)`` it names ("no progress from", "cannot move on
    from") is where its body was (5 cm); and the one it says occupies its goal stood on that
    goal (wherever the walker was); one it let reach its place first had its goal within
    ``PLACES_M`` of the walker's and was not on it yet."""
    props = {
        name: (np.asarray(pos, float), 0.5 * math.hypot(size[0], size[2]))
        for name, _, size, pos, _ in sc.props
    }
    index = {n: k for k, n in enumerate(r.names)}
    out = []
    for name, c in r.done.items():
        if c.ok:
            continue
        k = index[name]
        # the frame it failed at (World.step records frame f at body[f]; the completion's
        # frame is the frame its walk ended in)
        f = int(np.clip(c.frame, 0, len(r.body) - 1))
        frames = range(max(0, f - 2), min(len(r.body), f + 3))  # the frame, give or take
        here = r.body[f, k]
        why = c.reason

        def gap(j, fr, k=k):
            return float(np.hypot(*(r.body[fr, j] - r.body[fr, k])) - r.radii[j] - r.radii[k])

        m = re.search(r"from \((-?[\d.]+), (-?[\d.]+)\)", why)
        if m and math.dist(here, (float(m[1]), float(m[2]))) > 0.05:
            out.append(f"{name}: says it stood at ({m[1]}, {m[2]}), stood at {here.round(2)}")
        # "the goal (x, z) is enclosed by 'a', 'b'": those it names stand round that point
        # (a body of the walker's size there), not round the walker
        m = re.search(r"the (?:start|goal) \((-?[\d.]+), (-?[\d.]+)\) is enclosed by ([^;]*)", why)
        ring = set(_quoted(m[3])) if m else set()
        at = np.array([float(m[1]), float(m[2])]) if m else here
        # the occupant of its goal is checked on the goal (below), not near the walker; one
        # it let reach its place first, at its place (below)
        occupant = re.findall(r"goal is occupied by '([^']*)'", why)
        letting = re.findall(r"letting '([^']*)' reach its place first", why)
        # the one it was blocked by is checked on the way the reason names (below): it may
        # stand further ahead on it than NEAR_M
        blocking = re.findall(r"blocked by '([^']*)' on its way to", why)
        for who in _quoted(why):
            if who in occupant or who in letting or who in blocking:
                continue
            there = at if who in ring else here
            if who in index and who != name:
                j = index[who]
                if who in ring:
                    d = min(
                        float(np.hypot(*(r.body[fr, j] - there))) - r.radii[j] - r.radii[k]
                        for fr in frames
                    )
                else:
                    d = min(gap(j, fr) for fr in frames)
                if d > NEAR_M:
                    where = f"from ({there[0]:.2f}, {there[1]:.2f})" if who in ring else "away"
                    out.append(f"{name}: names {who!r}, {d:.2f} m {where}")
            elif who in props:
                centre, rad = props[who]
                if float(np.hypot(*(centre - there))) - rad - r.radii[k] > NEAR_M:
                    out.append(f"{name}: names prop {who!r}, which is not near")
        m = re.search(r"blocked by '([^']*)'(?: on its way to \((-?[\d.]+), (-?[\d.]+)\))?", why)
        if m and m[1] in index:
            j = index[m[1]]
            if m[2] is not None:  # the way it names: from where it stood to that point
                end = np.array([float(m[2]), float(m[3])])
            else:  # a reason naming no way (an older checkout): its way towards its goal
                to = r.goals[k] - here
                end = here + to * min(1.0, WAY_M / max(float(np.hypot(*to)), 1e-9))
            d = end - here
            best = math.inf
            for fr in frames:
                q = r.body[fr, j] - here
                t = float(np.clip(q @ d / max(float(d @ d), 1e-12), 0.0, 1.0))
                best = min(best, float(np.hypot(*(q - t * d))) - r.radii[j] - r.radii[k])
            if best > _BLOCK_M:
                out.append(f"{name}: blocked by {m[1]!r}, {best:.2f} m off its way")
        # "letting 'x' reach its place first": x's goal lies within PLACES_M of the walker's
        # and x was not on it yet
        for who in letting:
            if who not in index:
                continue
            j = index[who]
            if float(np.hypot(*(r.goals[j] - r.goals[k]))) > PLACES_M:
                out.append(f"{name}: lets {who!r} in first, whose goal is not near its own")
            elif min(float(np.hypot(*(r.body[fr, j] - r.goals[j]))) for fr in frames) <= ARRIVED_M:
                out.append(f"{name}: lets {who!r} in first, which stood on its goal")
        m = re.search(r"goal is occupied by '([^']*)'", why)
        if m and m[1] in index:
            j = index[m[1]]
            if float(np.hypot(*(r.body[f, j] - r.goals[k]))) > r.radii[j] + r.radii[k] + 0.1:
                out.append(f"{name}: its goal was not occupied by {m[1]!r}")
    return out


def arrival_frames(r: Run) -> dict[str, int]:
    """The frame each walker that arrived ended its walk at."""
    ok = arrived(r)
    return {n: int(r.done[n].frame) for n, a in zip(r.names, ok) if a}


def alone_frames(sc: Scenario, avoid: str | None = None) -> dict[str, int]:
    """name -> the frames each walker of the scenario takes to arrive alone (the same props, no
    other walker), for those that arrive. Alone, both ways of avoiding walkers walk the same
    (nobody to avoid), so one set serves both."""
    alone = {}
    for name, *_ in sc.walkers:
        alone.update(arrival_frames(run(sc, only=(name,), record=True, avoid=avoid)))
    return alone


def measure(
    sc: Scenario, crowd: Run | None = None, alone: dict | None = None, avoid: str | None = None
) -> dict:
    """The figures of one scenario: run it with ``avoid`` (:func:`run`; or take ``crowd``),
    and each walker alone (or take ``alone``: name -> frames, :func:`alone_frames`)."""
    crowd = crowd or run(sc, avoid=avoid)
    if alone is None:
        alone = alone_frames(sc, avoid)
    frames = arrival_frames(crowd)
    ratios = [frames[n] / alone[n] for n in frames if n in alone and alone[n] > 0]
    fails = {n: c.reason for n, c in crowd.done.items() if not c.ok}
    return {
        "walkers": len(crowd.names),
        "arrived": int(arrived(crowd).sum()),
        "failed": fails,
        "out_of_clock": [n for n in crowd.names if n not in crowd.done or n in crowd.busy],
        "min_body_gap_m": min_body_gap(crowd.body, crowd.radii),
        "ratios": ratios,
        "foot_skate_frames": foot_skate_frames(crowd.ankle, crowd.toe),
        "frames": crowd.frames,
        "us_per_walker_frame": crowd.step_s / (crowd.frames * len(crowd.names)) * 1e6,
        "false_reasons": reason_problems(sc, crowd),
        "make_way_failed": _tool("crowd_ends").make_way_failures(crowd, ARRIVED_M),
        "run": crowd,
    }


def problem_lines(res: dict) -> list[str]:
    """The lines under a scenario's figures (:func:`measure`): failed walks' reasons, reasons
    found untrue, the walks still going when the clock ran out."""
    lines = [f"  {n} failed: {why}" for n, why in res["failed"].items()]
    lines += [f"  NOT TRUE: {why}" for why in res["false_reasons"]]
    lines += [f"  make way: {why}" for why in res.get("make_way_failed", ())]
    return lines + ([f"  out of clock: {', '.join(oc)}"] if (oc := res["out_of_clock"]) else [])


def suite_figures(results: dict[str, dict]) -> dict[str, float]:
    """The suite's figures over the scenarios' results."""
    walkers = sum(r["walkers"] for r in results.values())
    ratios = [x for r in results.values() for x in r["ratios"]]
    return {
        "crowd_arrival_rate": sum(r["arrived"] for r in results.values()) / walkers,
        "crowd_min_body_gap_m": min(r["min_body_gap_m"] for r in results.values()),
        "crowd_time_ratio_p90": float(np.percentile(ratios, 90)) if ratios else math.inf,
        "crowd_foot_skate_frames": float(sum(r["foot_skate_frames"] for r in results.values())),
    }


def us_per_walker_frame_50(frames: int = 200, avoid: str | None = None) -> float:
    """Wall time of ``World.step`` per walker-frame in the 2x25 lane swap (simulation only),
    over its first ``frames`` frames (while everyone walks), walking with ``avoid``."""
    sc = scenario("lane_25")
    sc.clock = frames
    r = run(sc, record=False, avoid=avoid)
    return r.step_s / (r.frames * len(r.names)) * 1e6


def main(argv) -> None:
    import argparse

    global AVOID
    if any(a == "--seeds" or a.startswith("--seeds=") for a in argv):
        return _tool("crowd_variants").main(sys.modules[__name__], argv)
    ap = argparse.ArgumentParser(description="The crowd suite (issue 17), by scenario.")
    ap.add_argument("names", nargs="*", help=f"scenarios (default all): {', '.join(SCENARIOS)}")
    ap.add_argument("--avoid", default=AVOID, choices=("", "plan", "orca"), help="walk_to's avoid=")
    ap.add_argument("--plot", metavar="DIR", help="also draw each scenario's top view there")
    ap.add_argument("--seeds", metavar="N", help="variants 0..N of each (crowd_variants.py)")
    args = ap.parse_args(argv)
    AVOID = args.avoid
    results = {}
    for name in args.names or SCENARIOS:
        t0 = time.perf_counter()
        sc = scenario(name)
        res = results[name] = measure(sc)
        ratios = res["ratios"]
        print(
            f"{name}: {res['arrived']}/{res['walkers']} arrived, {len(res['failed'])} failed, "
            f"{len(res['out_of_clock'])} out of clock; min gap {res['min_body_gap_m']:.3f} m; "
            f"time ratio p90 {np.percentile(ratios, 90) if ratios else math.nan:.2f}; "
            f"skate {res['foot_skate_frames']}; {res['frames']} frames, "
            f"{res['us_per_walker_frame']:.0f} us/walker-frame ({time.perf_counter() - t0:.0f} s)",
            flush=True,
        )
        for line in problem_lines(res):
            print(line)
        if args.plot:
            os.makedirs(args.plot, exist_ok=True)
            from crowd_plot import plot  # tools/, beside this file

            plot(
                sc,
                res,
                arrived(res["run"]),
                AVOID or "default",
                os.path.join(args.plot, f"{name}.png"),
            )
    for k, v in suite_figures(results).items():
        print(f"{k} {v:.4g}")


if __name__ == "__main__":
    main(sys.argv[1:])
