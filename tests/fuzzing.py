"""The fuzz harness shared by tests/test_fuzz.py and bench/fuzz_bench.py.

Targets, each run in this process under a time and memory budget (:func:`run_case`):

* ``scene``: a scene file's bytes, loaded and checked as ``bas-render --check`` does (the
  shipped scenes' views file and skill folders beside it);
* ``run``: a scene that passes the check, run frame by frame as ``bas-render --no-render``
  does (the promise: if ``--check`` passes, the run does not fail on input);
* ``skill``: a skill file's bytes, read and loaded into a library;
* ``session``: ``bas-session`` command lines, through the interface.

Every case ends as one :class:`Outcome`: ``ok``, ``located`` (a :class:`bas.errors.BasError`
saying ``file:line:col: ...``, or an ``error`` reply), ``traceback`` (any other exception: a
bug) or ``over_budget`` (past the time or memory budget). Inputs come from seeded mutations of
the shipped files (:func:`mutate`), driven by a list of :data:`Mutation` tuples so that
hypothesis can draw and shrink them.
"""

from __future__ import annotations

import os
import random
import re
import resource
import shutil
import signal
import tempfile
import time
import traceback
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "scenes"
SKILLS = ROOT / "skills"

#: Seconds one case may take (a hang detector, far above any honest case).
TIME_BUDGET_S = 20.0
#: Memory one case may add to the process, bytes (address space, enforced by RLIMIT_AS).
MEMORY_BUDGET = 1 << 30

# Tokens inserted by the mutations: what broke bas before, and YAML's sharp edges.
TOKENS = [
    "!!float abc",
    "!!bool parallel",
    "!!timestamp x",
    "!!binary aGk=",
    "!!python/object/apply:os.system ['true']",
    "&a [*a]",
    "*a",
    "&x",
    ".nan",
    ".inf",
    "-.inf",
    "1e308",
    "1e-308",
    "-1",
    "0",
    "99999999999999999999",
    "9" * 5000,
    "\x00",
    "\x1b",
    "\x7f",
    "\ufeff",
    "\u2028",
    "caf\xe9",
    "\t",
    "\r",
    "\n",
    "\n  ",
    "[",
    "]",
    "{",
    "}",
    ": ",
    "- ",
    "'",
    '"',
    "#",
    "~",
    "null",
    "true",
    "on",
    "2001-12-14",
    "<<: *a",
    "? [a]\n: b",
    "{at: 0, command: frobnicate}",
    "{at: 0, command: finish}",
    "{at: 1, command: 'advance 1000000000'}",
    "{at: 0, actor: ann, skill: nod_times, params: {times: 1000000000}}",
    "{at: 0, actor: ann, bend: {limb: head, axis: Y, angle: abc, frames: 5}}",
    "skills: [missing]",
    "walk_to",
    "wave",
    "ann",
    "[.inf, .inf]",
    "[1e308, 1e308]",
    "[.nan, 0]",
]

#: (operation, where in 0..1, extent in 0..1, token index)
Mutation = tuple[str, float, float, int]
OPERATIONS = ("insert", "delete", "replace", "duplicate", "number", "swap_lines", "byte")
_NUMBER = re.compile(r"-?\d+(?:\.\d+)?")


def mutate(text: str, mutations: list[Mutation]) -> bytes:
    """``text`` with ``mutations`` applied in order, as the bytes of a file."""
    data = text
    raw: bytes | None = None
    for op, where, extent, tok in mutations:
        token = TOKENS[tok % len(TOKENS)]
        n = len(data)
        at = int(where * n)
        span = max(1, int(extent * min(n, 200)))
        if op == "insert":
            data = data[:at] + token + data[at:]
        elif op == "delete":
            data = data[:at] + data[at + span :]
        elif op == "replace":
            data = data[:at] + token + data[at + span :]
        elif op == "duplicate":
            data = data[:at] + data[at : at + span] * (1 + tok % 3) + data[at:]
        elif op == "number":
            nums = list(_NUMBER.finditer(data))
            if nums:
                m = nums[int(where * len(nums)) % len(nums)]
                choice = ["0", "-1", "1e308", ".nan", ".inf", "99999999999999999999", "1e9"]
                data = data[: m.start()] + choice[tok % len(choice)] + data[m.end() :]
        elif op == "swap_lines":
            lines = data.split("\n")
            if len(lines) > 1:
                i = int(where * len(lines)) % len(lines)
                j = int(extent * len(lines)) % len(lines)
                lines[i], lines[j] = lines[j], lines[i]
                data = "\n".join(lines)
        elif op == "byte":  # a raw byte that is not UTF-8, or a UTF-16 file
            b = data.encode("utf-8", "surrogatepass")
            pos = int(where * len(b))
            raw = (
                b[:pos] + bytes([0x80 + tok % 0x80]) + b[pos:]
                if tok % 5
                else b"\xff\xfe" + data.encode("utf-16-le", "surrogatepass")
            )
            data = raw.decode("utf-8", "surrogateescape")
    return data.encode("utf-8", "surrogateescape")


def random_mutations(rng: random.Random, most: int = 4) -> list[Mutation]:
    """1..``most`` mutations drawn from ``rng`` (the bench's seeded stream)."""
    return [
        (rng.choice(OPERATIONS), rng.random(), rng.random(), rng.randrange(len(TOKENS)))
        for _ in range(rng.randint(1, most))
    ]


@dataclass
class Outcome:
    kind: str  # ok | located | traceback | over_budget
    detail: str = ""


class _OverTime(BaseException):
    """Raised by the alarm when a case runs past its time budget."""


def _address_space() -> int:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")


@contextmanager
def budget(seconds: float = TIME_BUDGET_S, memory: int = MEMORY_BUDGET):
    """Raise :class:`_OverTime` after ``seconds``; let the process grow by at most ``memory``
    bytes (MemoryError past it). Main thread only; restores both on the way out."""

    def alarm(signum, frame):
        raise _OverTime()

    old_handler = signal.signal(signal.SIGALRM, alarm)
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    limit = _address_space() + memory
    if hard != resource.RLIM_INFINITY:
        limit = min(limit, hard)
    resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old_handler)
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


_LOCATED = re.compile(r"^[^\n]+:\d+:\d+: \S")


def _classify(fn) -> Outcome:
    from bas.errors import BasError

    try:
        with budget():
            value = fn()
    except _OverTime:
        return Outcome("over_budget", "time")
    except MemoryError:
        return Outcome("over_budget", "memory")
    except BasError as e:
        if _LOCATED.match(str(e)) and "\n" not in str(e):
            return Outcome("located", str(e))
        return Outcome("traceback", f"unlocated {type(e).__name__}: {e}")
    except RecursionError:
        return Outcome("traceback", traceback.format_exc(limit=-3))
    except Exception:
        return Outcome("traceback", traceback.format_exc(limit=-4))
    return value if isinstance(value, Outcome) else Outcome("ok")


class SceneFolder:
    """A temporary folder holding the shipped scenes' companions (views file, skill
    folders), where each case's scene file is written."""

    def __init__(self) -> None:
        self.path = Path(tempfile.mkdtemp(prefix="bas-fuzz-"))
        for p in SCENES.iterdir():
            if p.is_file():
                shutil.copy(p, self.path / p.name)
        self.scene = self.path / "case.yaml"

    def close(self) -> None:
        shutil.rmtree(self.path, ignore_errors=True)


def check_scene(folder: SceneFolder, data: bytes) -> Outcome:
    """The ``scene`` target: what ``bas-render --check`` says of this file."""
    from bas.scene import load_scene

    folder.scene.write_bytes(data)
    return _classify(lambda: load_scene(folder.scene))


def run_scene(folder: SceneFolder, data: bytes, frames: int | None = None) -> Outcome:
    """The ``run`` target: check the scene; if it passes, simulate its frames (at most
    ``frames``) as ``bas-render --no-render`` does; a failure of a checked scene's run is a
    ``traceback`` (``--check`` missed it), even when it is located."""
    from bas.errors import BasError
    from bas.scene import Session, load_scene

    folder.scene.write_bytes(data)
    first = _classify(lambda: load_scene(folder.scene))
    if first.kind != "ok":
        return first

    def body():
        scene = load_scene(folder.scene)
        try:
            for _ in Session(scene).frames(frames):
                pass
        except BasError as e:
            return Outcome("traceback", f"--check passed but the run failed: {e}")
        return Outcome("ok")

    return _classify(body)


def load_skill(folder: SceneFolder, data: bytes) -> Outcome:
    """The ``skill`` target: a skill file read and loaded into a library with every
    procedure (names checked against the figure, the procedures and each other)."""
    from bas.figures import builtin_figure
    from bas.skills import SkillLibrary

    path = folder.path / "case.skill"
    path.write_bytes(data)
    return _classify(lambda: SkillLibrary(builtin_figure("human")).load_file(path))


def session_lines(lines: list[str]) -> Outcome:
    """The ``session`` target: lines sent to a fresh interface; every reply must be ``ok``
    or ``error`` (an error reply counts as ``located``)."""
    from bas.defaults import default_world
    from bas.interface import Interface

    def body():
        interface = Interface(default_world)
        errors = 0
        for line in lines:
            reply = interface.execute(line)
            if not reply.ok:
                if not reply.error or "\n" in reply.error:
                    return Outcome("traceback", f"bad error reply {reply.error!r} to {line!r}")
                errors += 1
        return Outcome("located" if errors else "ok")

    return _classify(body)


SESSION_SCRIPT = [
    "init fps=25",
    "area bar -6 -5 -2 0 colour=0.5,0.3,0.2",
    "create prop table1 table size=0.9,0.75,0.9 x=2 z=2",
    "create prop glass1 glass x=2 z=2 height=0.75",
    "create actor ann x=0 z=0 facing=90",
    "create actor bob x=3 z=-1",
    "skill ann wave",
    "skill ann nod_times times=2",
    "bend ann head Y 30 10",
    "gesture ann r_arm_swing off",
    "advance 5",
    "skill bob walk_to table1",
    "advance 3",
    "where ann",
    "near ann bob 2",
    "who -5 -5 5 5 margin=0.5",
    "skills",
    "cancel ann",
    "destroy bob",
    "advance",
    "finish",
]


def mutate_session(mutations: list[Mutation]) -> list[str]:
    """The session script with its text mutated (lines may split, join or vanish)."""
    text = "\n".join(SESSION_SCRIPT)
    data = mutate(text, mutations).decode("utf-8", "replace")
    return data.split("\n")


def shipped_scene_texts() -> list[tuple[str, str]]:
    """(name, text) of each shipped scene file (not the views or variants files)."""
    out = []
    for p in sorted(SCENES.glob("*.yaml")):
        text = p.read_text(encoding="utf-8")
        if "length:" in text and "matrix:" not in text:
            out.append((p.name, text))
    return out


def shipped_skill_texts() -> list[tuple[str, str]]:
    return [(p.name, p.read_text(encoding="utf-8")) for p in sorted(SKILLS.glob("*.skill"))]


def timed(fn, *args) -> tuple[Outcome, float]:
    t0 = time.perf_counter()
    out = fn(*args)
    return out, time.perf_counter() - t0
