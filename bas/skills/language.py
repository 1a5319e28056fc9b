"""The interpreted skill language (seed 4.2.6.1): parse skill files into plain definitions.

Grammar (``docs/skill-language.md`` has the full description)::

    file        = { line } ;
    line        = [ statement ] [ "#" comment ] NEWLINE ;
    instruction = "INSTRUCTION" name NEWLINE { move } "END" ;
    move        = "MOVE" frame NEWLINE { operation } ;
    operation   = "BEND" limb axis degrees frames
                | "PIVOT" limb axis degrees frames
                | "FIX" limb
                | "UNFIX" ;

Keywords are case-insensitive, names are case-sensitive. ``frame`` and ``frames`` are integers
>= 0 (frames relative to the skill's start), ``degrees`` a number, ``axis`` X, Y or Z. A keyframe
holds any number of bends and pivots and at most one FIX or UNFIX; they take place together.
Parsing checks the grammar; :func:`check_against_figure` checks limb names and DOFs.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from bas.errors import SkillSyntaxError, did_you_mean
from bas.figure import AXES, Figure
from bas.limits import MAX_COORD, MAX_FRAMES
from bas.textfile import check_text

__all__ = [
    "SkillSyntaxError",
    "Operation",
    "Keyframe",
    "SkillDefinition",
    "parse_skills",
    "check_against_figure",
    "KEYWORDS",
]

KEYWORDS = ("INSTRUCTION", "MOVE", "BEND", "PIVOT", "FIX", "UNFIX", "END")
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


@dataclass(frozen=True)
class Operation:
    """One operation of a keyframe: ``kind`` is "bend", "pivot", "fix" or "unfix"."""

    kind: str
    limb: str = ""
    axis: str = ""
    degrees: float = 0.0
    frames: int = 0
    line: int = 0
    col: int = 0  # column of the limb name (of the keyword for UNFIX)
    axis_col: int = 0


@dataclass(frozen=True)
class Keyframe:
    """A MOVE: operations starting together at ``start`` frames after the skill starts."""

    start: int
    operations: tuple[Operation, ...]
    line: int = 0


@dataclass(frozen=True)
class SkillDefinition:
    """An interpreted skill: its keyframes and where it was defined."""

    name: str
    keyframes: tuple[Keyframe, ...]
    file: str = "<string>"
    line: int = 0

    @property
    def duration(self) -> int:
        """Frames from the skill's start to the end of its last operation."""
        return max(
            (k.start + o.frames for k in self.keyframes for o in k.operations),
            default=max((k.start for k in self.keyframes), default=0),
        )


def _tokens(line: str) -> list[tuple[str, int]]:
    """Split a line (comment removed) into (token, 1-based column)."""
    code = line.split("#", 1)[0]
    return [(m.group(), m.start() + 1) for m in re.finditer(r"\S+", code)]


def _near_keyword(word: str) -> str:
    return did_you_mean(word.upper(), KEYWORDS, n=1, cutoff=0.6)


def parse_skills(text: str, file: str = "<string>") -> list[SkillDefinition]:
    """Parse the text of a skill file.

    Returns
    -------
    list of SkillDefinition, in file order.

    Raises
    ------
    SkillSyntaxError
        At the first error, with its file, line and column.
    """
    text = check_text(text, file, SkillSyntaxError)
    skills: list[SkillDefinition] = []
    current: dict | None = None  # {"name", "line", "keyframes": [(start, line, [ops])]}
    names_seen: dict[str, int] = {}

    def err(ln: int, col: int, msg: str) -> SkillSyntaxError:
        return SkillSyntaxError(file, ln, col, msg)

    def number(tok: str, col: int, ln: int, what: str) -> float:
        try:
            v = float(tok)
        except ValueError:
            raise err(ln, col, f"expected {what} (a number), got {tok!r}") from None
        if not math.isfinite(v):
            raise err(ln, col, f"expected {what} (a finite number), got {tok!r}")
        if abs(v) > MAX_COORD:
            raise err(ln, col, f"{what} must be within ±{MAX_COORD:g}, got {tok!r}")
        return v

    def frames(tok: str, col: int, ln: int, what: str) -> int:
        if not re.fullmatch(r"[0-9]+", tok):
            raise err(ln, col, f"expected {what} (a whole number of frames >= 0), got {tok!r}")
        if len(tok.lstrip("0")) > len(str(MAX_FRAMES)) or int(tok) > MAX_FRAMES:
            raise err(ln, col, f"{what} must be at most {MAX_FRAMES:,} frames, got {tok}")
        return int(tok)

    def arity(toks, n: int, ln: int, usage: str) -> None:
        if len(toks) > n:
            raise err(ln, toks[n][1], f"extra text {toks[n][0]!r}: expected '{usage}'")
        if len(toks) < n:
            last, lcol = toks[-1]
            raise err(ln, lcol + len(last), f"missing operand: expected '{usage}'")

    def finish(ln: int, col: int) -> None:
        nonlocal current
        if not current["keyframes"]:
            raise err(ln, col, f"skill {current['name']!r} has no MOVE")
        kfs = []
        for start, kline, ops in current["keyframes"]:
            kfs.append(Keyframe(start, tuple(ops), kline))
        kfs.sort(key=lambda k: k.start)
        skills.append(SkillDefinition(current["name"], tuple(kfs), file, current["line"]))
        current = None

    lines = text.splitlines()
    for ln, raw in enumerate(lines, start=1):
        toks = _tokens(raw)
        if not toks:
            continue
        word, col = toks[0]
        kw = word.upper()
        if kw == "INSTRUCTION":
            if current is not None:
                raise err(
                    ln, col, f"INSTRUCTION inside skill {current['name']!r}: end it with END first"
                )
            arity(toks, 2, ln, "INSTRUCTION name")
            name, ncol = toks[1]
            if not _NAME.match(name):
                raise err(ln, ncol, f"invalid skill name {name!r}: use letters, digits and _")
            if name in names_seen:
                raise err(ln, ncol, f"skill {name!r} is already defined at line {names_seen[name]}")
            names_seen[name] = ln
            current = {"name": name, "line": ln, "keyframes": []}
        elif kw == "END":
            if current is None:
                raise err(ln, col, "END without INSTRUCTION")
            arity(toks, 1, ln, "END")
            finish(ln, col)
        elif kw == "MOVE":
            if current is None:
                raise err(ln, col, "MOVE outside a skill: start one with INSTRUCTION name")
            arity(toks, 2, ln, "MOVE start_frame")
            start = frames(*toks[1], ln, "the keyframe's start")
            current["keyframes"].append((start, ln, []))
        elif kw in ("BEND", "PIVOT", "FIX", "UNFIX"):
            if current is None:
                raise err(ln, col, f"{kw} outside a skill: start one with INSTRUCTION name")
            if not current["keyframes"]:
                raise err(ln, col, f"{kw} before the first MOVE: open a keyframe with MOVE frame")
            ops = current["keyframes"][-1][2]
            if kw in ("BEND", "PIVOT"):
                arity(toks, 5, ln, f"{kw} limb axis degrees frames")
                limb, lcol = toks[1]
                if not _NAME.match(limb):
                    raise err(ln, lcol, f"invalid limb name {limb!r}")
                axis, acol = toks[2]
                if axis.upper() not in AXES:
                    raise err(ln, acol, f"unknown axis {axis!r}: expected X, Y or Z")
                deg = number(*toks[3], ln, "the target angle in degrees")
                dur = frames(*toks[4], ln, "the duration")
                ops.append(Operation(kw.lower(), limb, axis.upper(), deg, dur, ln, lcol, acol))
            else:
                if any(o.kind in ("fix", "unfix") for o in ops):
                    raise err(ln, col, "at most one FIX or UNFIX per keyframe (seed 4.2.6.1)")
                if kw == "FIX":
                    arity(toks, 2, ln, "FIX limb")
                    limb, lcol = toks[1]
                    if not _NAME.match(limb):
                        raise err(ln, lcol, f"invalid limb name {limb!r}")
                    ops.append(Operation("fix", limb, line=ln, col=lcol))
                else:
                    arity(toks, 1, ln, "UNFIX")
                    ops.append(Operation("unfix", line=ln, col=col))
        else:
            raise err(
                ln,
                col,
                f"unknown keyword {word!r}: expected one of "
                f"{', '.join(KEYWORDS)}{_near_keyword(word)}",
            )
    if current is not None:
        raise err(
            len(lines) + 1 if lines else 1,
            1,
            f"skill {current['name']!r} (line {current['line']}) has no END",
        )
    return skills


def check_against_figure(skill: SkillDefinition, figure: Figure) -> None:
    """Check every limb and axis of ``skill`` exists in ``figure``.

    Raises
    ------
    SkillSyntaxError
        Naming the unknown limb (with the nearest names) or the missing DOF.
    """
    for kf in skill.keyframes:
        for op in kf.operations:
            if op.kind == "unfix":
                continue
            if op.limb not in figure.index:
                raise SkillSyntaxError(
                    skill.file, op.line, op.col, figure.unknown_limb_message(op.limb)
                )
            if op.kind in ("bend", "pivot"):
                li = figure.index[op.limb]
                if not figure.has_dof[li, AXES.index(op.axis)]:
                    have = figure.dof_axes(li) or "none"
                    raise SkillSyntaxError(
                        skill.file,
                        op.line,
                        op.axis_col,
                        f"limb {op.limb!r} has no {op.axis} DOF (it has: {have})",
                    )
