"""The Motion Library (seed 4.3.4): the table of interpreted skills, then the procedures."""

from __future__ import annotations

import inspect
from collections.abc import Callable, Iterable, Mapping
from importlib import resources
from importlib.resources.abc import Traversable
from pathlib import Path
from typing import Any

from bas.claims import Claim
from bas.errors import SkillError, did_you_mean
from bas.figure import Figure
from bas.limits import MAX_FRAMES, MAX_INT_DIGITS, MAX_REPEAT, check_number
from bas.procedural import SkillContext
from bas.skills.claims import skill_claim
from bas.skills.language import (
    SkillDefinition,
    SkillSyntaxError,
    check_against_figure,
    parse_skills,
)
from bas.skills.registry import PROCEDURES, choices_of
from bas.textfile import read_text

__all__ = [
    "SkillLibrary",
    "SKILL_DIR",
    "ChoiceError",
    "check_choices",
    "convert_args",
    "shipped_skill_dir",
]

# Where people edit the shipped skill files: the top-level skills/ folder of a source checkout.
# A built wheel carries copies of them as the package data bas/skills_data/ (setup.py copies
# them there at build time); shipped_skill_dir() finds whichever this install has.
SKILL_DIR = Path(__file__).resolve().parents[2] / "skills"


def shipped_skill_dir() -> Traversable:
    """The folder of the shipped ``*.skill`` files: the package data ``bas/skills_data`` of an
    installed wheel, else the ``skills/`` folder of a source checkout (an editable install).

    Raises
    ------
    SkillError
        If neither exists or holds a skill file: an install that lost its skills must not
        start with an empty skill table.
    """
    packaged = resources.files("bas").joinpath("skills_data")
    for folder in (packaged, SKILL_DIR):
        if folder.is_dir() and any(f.name.endswith(".skill") for f in folder.iterdir()):
            return folder
    raise SkillError(
        f"the shipped skill files are missing: neither {packaged} (an installed package) nor "
        f"{SKILL_DIR} (a source checkout) holds any *.skill file; reinstall bas"
    )


class SkillLibrary:
    """Skills by name: interpreted definitions first, procedures second (seed 4.3.4).

    Parameters
    ----------
    figure : Figure
        The figure skill files are checked against when loaded (limb names, DOFs).
    procedures : mapping of name -> callable, optional
        Defaults to every registered procedure (:data:`bas.skills.registry.PROCEDURES`).
    """

    def __init__(self, figure: Figure, procedures: dict[str, Callable] | None = None):
        self.figure = figure
        self.table: dict[str, SkillDefinition] = {}
        self.procedures: dict[str, Callable] = dict(
            PROCEDURES if procedures is None else procedures
        )

    @classmethod
    def default(cls, figure: Figure, extra_dirs: Iterable[str | Path] = ()) -> SkillLibrary:
        """The shipped skills (``skills/*.skill`` and every procedure) plus ``extra_dirs``.

        Raises
        ------
        SkillError
            If the shipped skill files are missing (:func:`shipped_skill_dir`) or an extra
            folder does not exist.
        SkillSyntaxError
            For an invalid skill file.
        """
        lib = cls(figure)
        lib.load_dir(shipped_skill_dir())
        for d in extra_dirs:
            lib.load_dir(d)
        return lib

    def load_text(self, text: str, file: str = "<string>") -> list[str]:
        """Add the skills of one file's text; returns their names.

        Raises
        ------
        SkillSyntaxError
            ``file:line:col: message`` for a syntax error, an unknown limb or axis, or a name
            defined twice.
        """
        skills = parse_skills(text, file)
        for s in skills:
            check_against_figure(s, self.figure)
            if s.name in self.procedures:
                raise SkillSyntaxError(
                    file,
                    s.line,
                    1,
                    f"skill {s.name!r} has the name of a procedural skill; choose another name",
                )
            if s.name in self.table:
                old = self.table[s.name]
                raise SkillSyntaxError(
                    file, s.line, 1, f"skill {s.name!r} is already defined at {old.file}:{old.line}"
                )
        for s in skills:
            self.table[s.name] = s
        return [s.name for s in skills]

    def load_file(self, path: str | Path | Traversable) -> list[str]:
        """Add the skills of one file: a path is read by :func:`bas.textfile.read_text` (a
        regular UTF-8 file within the size limit, no control characters; a BOM dropped), a
        packaged resource (a wheel's shipped skills) as text, checked the same way."""
        if isinstance(path, Traversable) and not isinstance(path, Path):
            return self.load_text(path.read_text(encoding="utf-8"), str(path))
        return self.load_text(read_text(path, SkillSyntaxError), str(path))

    def load_dir(self, directory: str | Path | Traversable) -> list[str]:
        """Load every ``*.skill`` file of a folder, in name order.

        Raises
        ------
        SkillError
            If ``directory`` is not a readable folder.
        """
        if not isinstance(directory, Traversable):
            directory = Path(directory)
        try:
            files = sorted(
                (f for f in directory.iterdir() if f.name.endswith(".skill") and f.is_file()),
                key=lambda f: f.name,
            )
        except OSError as e:
            reason = e.strerror or type(e).__name__
            raise SkillError(f"cannot read the skill folder {str(directory)!r}: {reason}") from None
        names: list[str] = []
        for p in files:
            names += self.load_file(p)
        return names

    def register(self, name: str, fn: Callable) -> None:
        """Add a procedural skill to this library only."""
        self.procedures[name] = fn

    def names(self) -> list[str]:
        return sorted(set(self.table) | set(self.procedures))

    def __contains__(self, name: str) -> bool:
        return name in self.table or name in self.procedures

    def unknown_message(self, name: str) -> str:
        hint = did_you_mean(name, self.names(), cutoff=0.4)
        return f"unknown skill {name!r}{hint}"

    def lookup(self, name: str) -> SkillDefinition | Callable:
        """The interpreted definition or, failing that, the procedure named ``name``.

        Raises
        ------
        SkillError
            With the nearest known names.
        """
        if name in self.table:
            return self.table[name]
        if name in self.procedures:
            return self.procedures[name]
        raise SkillError(self.unknown_message(name))

    def _check_args(self, name: str, args, kwargs) -> SkillDefinition | Callable:
        skill = self.lookup(name)
        if isinstance(skill, SkillDefinition):
            if args or kwargs:
                raise SkillError(f"skill {name!r} is interpreted and takes no parameters")
        else:
            try:
                bound = inspect.signature(skill).bind(None, *args, **kwargs)
            except TypeError as e:
                raise SkillError(f"skill {name!r}{signature_text(skill)}: {e}") from None
            check_choices(skill, bound.arguments)
        return skill

    def expand(self, name: str, ctx: SkillContext, *args: Any, **kwargs: Any) -> None:
        """Expand skill ``name`` into moves of ``ctx``'s actor and process."""
        skill = self._check_args(name, args, kwargs)
        if isinstance(skill, SkillDefinition):
            _expand_interpreted(skill, ctx)
        else:
            skill(ctx, *args, **kwargs)

    def claim_of(self, name: str, actor, args=(), kwargs=None) -> Claim:
        """What invoking ``name`` on ``actor`` with these arguments claims
        (:func:`bas.skills.claims.skill_claim`).

        Raises
        ------
        SkillError
            Unknown skill or arguments that do not fit it, as :meth:`expand` would.
        ClaimError
            A claim naming a limb or DOF the actor's figure lacks.
        """
        self._check_args(name, tuple(args), dict(kwargs or {}))
        return skill_claim(self, actor, name, args, kwargs)


def _expand_interpreted(skill: SkillDefinition, ctx: SkillContext) -> None:
    for kf in skill.keyframes:
        ctx.start(kf.start)
        for op in kf.operations:
            if op.kind == "bend":
                ctx.bend(op.limb, op.axis, op.degrees, op.frames)
            elif op.kind == "pivot":
                ctx.pivot(op.limb, op.axis, op.degrees, op.frames)
            elif op.kind == "fix":
                ctx.fix(op.limb)
            else:
                ctx.fix(None)
    ctx.save_callback(skill.duration)


class ChoiceError(SkillError):
    """A parameter given a word outside its choices (:func:`bas.skills.registry.procedure`);
    ``parameter`` names it."""

    def __init__(self, message: str, parameter: str):
        super().__init__(message)
        self.parameter = parameter


def check_choices(fn: Callable, arguments: Mapping[str, Any]) -> None:
    """Refuse a value of ``arguments`` (parameter name -> value) outside the choices its
    parameter declares for procedure ``fn``.

    Raises
    ------
    ChoiceError
        Naming the words the parameter takes and the nearest of them.
    """
    for pname, one in choices_of(fn).items():
        if pname in arguments and not one.allows(arguments[pname]):
            skill = getattr(fn, "skill_name", fn.__name__)
            raise ChoiceError(one.refusal(skill, pname, arguments[pname]), pname)


def signature_text(fn: Callable) -> str:
    """``(times: int = 3, arm: str = 'right')``: a procedure's parameters after the context."""
    params = list(inspect.signature(fn).parameters.values())[1:]
    return "(" + ", ".join(str(p) for p in params) + ")"


_CONVERT = {int: int, float: float, str: str, "int": int, "float": float, "str": str}


def _to_bool(word: str) -> bool:
    w = word.lower()
    if w in ("1", "true", "yes", "on"):
        return True
    if w in ("0", "false", "no", "off"):
        return False
    raise ValueError(f"expected true or false, got {word!r}")


def _word(value: Any) -> str:
    """A value as the word a command line would carry it in (booleans as true/false)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def convert_args(fn: Callable, words: list, named: dict) -> tuple[list, dict]:
    """Convert the parameters of a command to a procedure's annotated types (int, float, str,
    bool; others are passed as words), and check the words of parameters with choices.

    ``words`` and ``named``'s values are the words of a command line, or values of a scene file
    (str, int, float, bool): a value converts exactly as its word would (``str(value)``,
    booleans ``true``/``false``), without a round trip through text where it already has the
    annotated type (an int or float for a float, an int for an int, a bool for a bool).

    Raises
    ------
    SkillError
        Unknown parameter name or a value that does not convert; :class:`ChoiceError` for a
        word outside a parameter's choices.
    """
    params = list(inspect.signature(fn).parameters.values())[1:]
    by_name = {p.name: p for p in params}

    def conv(p: inspect.Parameter, value):
        ann = p.annotation
        who = f"parameter {p.name!r} of {getattr(fn, 'skill_name', fn.__name__)}"
        typed = not isinstance(value, str) and (
            (ann in (float, "float") and type(value) in (int, float))
            or (ann in (int, "int") and type(value) is int)
            or (ann in (bool, "bool") and type(value) is bool)
        )
        if typed:  # already the annotated type: no round trip through text
            value = float(value) if ann in (float, "float") else value
        else:
            word = value if isinstance(value, str) else _word(value)
            try:
                if ann in (bool, "bool"):
                    return _to_bool(word)
                if ann in (int, "int") and len(word.strip().lstrip("+-")) > MAX_INT_DIGITS:
                    raise ValueError
                value = _CONVERT.get(ann, lambda w: w)(word)
            except ValueError:
                raise SkillError(
                    f"{who} expects {getattr(ann, '__name__', ann)}, got {word!r}"
                ) from None
        try:  # bounded work: counts and numbers within bas.limits
            if ann in (int, "int"):
                limit = MAX_REPEAT if p.name == "times" else MAX_FRAMES
                if abs(value) > limit:
                    raise ValueError(f"{who} must be within ±{limit:,}, got {value:,}")
            elif ann in (float, "float"):
                check_number(value, who)
        except ValueError as e:
            raise SkillError(str(e)) from None
        check_choices(fn, {p.name: value})
        return value

    args = [
        conv(params[i], w) if i < len(params) else w if isinstance(w, str) else _word(w)
        for i, w in enumerate(words)
    ]
    kwargs = {}
    for k, v in named.items():
        if k not in by_name:
            hint = did_you_mean(k, by_name, n=2, cutoff=0.6)
            raise SkillError(
                f"skill {getattr(fn, 'skill_name', fn.__name__)!r} has no "
                f"parameter {k!r}{hint} (parameters: {signature_text(fn)})"
            )
        kwargs[k] = conv(by_name[k], v)
    return args, kwargs
