"""The errors of bas: one root, one located error, one "did you mean".

Every error that bas raises on purpose, because of what a user wrote or asked for, is a
:class:`BasError`. The programs (``bas-render``, ``bas-session``, ``bas-batch``) and the command
interface catch ``BasError`` and report its message (exit status 2, or an ``error`` reply);
anything else is a program error and keeps its traceback. A :class:`MachineError` (a
``BasError``) is the machine's failure on valid input (an unwritable or full output folder,
missing OpenGL libraries, a platform that cannot be used): the programs print it on one line
and exit with status 3 (:func:`bas.cli.run_main`).

:class:`LocatedError` is the error of a file a user wrote (a scene, views, variants, skill or
figure file): it carries ``file``, ``line`` and ``col`` (1-based) and, for YAML files, the key
path of the value (``props[2].size``), and prints as ``file:line:col: message (at key.path)``.

The simulation core imports this module; it imports nothing of bas.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = [
    "BasError",
    "LocatedError",
    "did_you_mean",
    "os_error_message",
    "SceneError",
    "SkillSyntaxError",
    "FigureFileError",
    "CastError",
    "CommandError",
    "SkillError",
    "UnreachableGoal",
    "MachineError",
    "RenderBackendError",
    "PlatformNameError",
    "FigureError",
]


class BasError(Exception):
    """Root of every error bas raises on purpose about its input or its use. The message is
    for the user: it says what was wrong and, where it can, what would be right."""


class LocatedError(BasError, ValueError):
    """An error at a place in a file a user wrote: ``file:line:col: message (at key_path)``.

    Attributes
    ----------
    file : str
        The file's name as the user gave it (or ``<string>``, ``<stdin>``).
    line, col : int
        1-based position of the offending text.
    message : str
        What is wrong, without the location.
    key_path : str
        For YAML files, where the value sits in the document (``actors[0].position``), or "".
    """

    def __init__(self, file: str, line: int, col: int, message: str, key_path: str = ""):
        self.file, self.line, self.col = str(file), int(line), int(col)
        self.message, self.key_path = message, key_path
        where = f" (at {key_path})" if key_path else ""
        super().__init__(f"{self.file}:{self.line}:{self.col}: {message}{where}")

    def __reduce__(self):  # picklable across processes (bas-batch workers)
        return (type(self), (self.file, self.line, self.col, self.message, self.key_path))


class SceneError(LocatedError):
    """An invalid scene (or views or variants) file, located as ``file:line:col: message``."""


class SkillSyntaxError(LocatedError):
    """An error in a skill file, located as ``file:line:col: message`` (1-based)."""


class FigureError(BasError, ValueError):
    """A figure definition is invalid; the message names the limb and the field."""


class FigureFileError(LocatedError, FigureError):
    """An invalid figure file: ``file:line:col: message`` (the YAML or the definition)."""


class CastError(BasError, ValueError):
    """An unknown or duplicate actor, prop or area name, or an invalid holding operation."""


class CommandError(BasError, ValueError):
    """A command (a line of the command interface, or a command value) that cannot be decoded
    or executed; the message says why."""


class SkillError(BasError, ValueError):
    """A skill could not be scheduled: unknown skill, limb or axis, two fixes in a keyframe,
    bad parameters. The message says what and what would be right."""


class UnreachableGoal(BasError, ValueError):
    """A goal no configuration of the arm within its joint limits reaches; the message says
    why (beyond the stretched arm, too close, or which DOF's limit stands in the way)."""


class MachineError(BasError):
    """The machine cannot do what was asked, though the input is valid: an output that cannot
    be written (a read-only folder, a full disk), a missing system library (OpenGL, EGL,
    OSMesa), a platform that cannot be used. The programs print the message on one line and
    exit with status 3."""


class RenderBackendError(MachineError, RuntimeError):
    """The OpenGL platform cannot be used as asked (wrong platform already loaded, missing
    system library, no EGL device)."""


class PlatformNameError(RenderBackendError, ValueError):
    """A platform name that is not one of :data:`bas.render.PLATFORMS` (a ValueError, as
    documented)."""


def os_error_message(exc: OSError, verb: str = "write") -> str:
    """``cannot write out/bar: Read-only file system``: an OSError on one line, naming the
    file as the program gave it."""
    name = exc.filename if exc.filename is not None else ""
    why = exc.strerror or str(exc)
    return f"cannot {verb} {name}: {why}" if name else f"cannot {verb}: {why}"


def did_you_mean(name: str, names: Iterable[str], n: int = 3, cutoff: float = 0.5) -> str:
    """``"; did you mean a, b?"`` naming up to ``n`` of ``names`` close to ``name``, or ``""``.

    Meant to be appended to a message: ``f"unknown skill {name!r}{did_you_mean(name, known)}"``.
    """
    near = difflib.get_close_matches(str(name), [str(x) for x in names], n=n, cutoff=cutoff)
    return f"; did you mean {', '.join(near)}?" if near else ""
