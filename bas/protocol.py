"""The wire format of the command protocol (docs/protocol.md): how a reply is written as lines.

:class:`bas.interface.Interface` answers every command with a :class:`bas.interface.Reply`
(values, warnings, callbacks); this module writes it for ``bas-session``:

* the event lines first, ``warning MESSAGE`` in the order raised, then ``callback PROCESS ACTOR
  SKILL FRAME ok|failed [REASON]`` in the order they fired;
* then exactly one final line, ``ok [WORD ...]`` or ``error MESSAGE``: the end of the reply;
* every word of an ``ok`` line and the ACTOR and SKILL of a callback quoted as input needs
  (:func:`quote`, POSIX shell rules, as :func:`shlex.split` reads them back); MESSAGE and
  REASON are free text to the end of the line.

Pure Python: part of the simulation core's interface, no dependency.
"""

from __future__ import annotations

import inspect
import shlex
from collections.abc import Callable, Iterable

__all__ = [
    "PROTOCOL_VERSION",
    "quote",
    "final_line",
    "callback_line",
    "reply_lines",
    "parameter_words",
    "one_line",
]

#: Raised on every change a client could notice (a reply's words, the order of lines).
PROTOCOL_VERSION = 2


def quote(word: object) -> str:
    """``word`` as a command line needs it: as it is when it holds only letters, digits and
    ``@%+=:,./-_``, else in single quotes (``shlex.quote``; ``''`` for the empty word)."""
    return shlex.quote(str(word))


def one_line(text: object) -> str:
    """Free text (a message, a reason) on one line: line breaks become blanks."""
    return " ".join(str(text).splitlines())


def final_line(ok: bool, values: Iterable[object] = (), error: str = "") -> str:
    """``ok WORD ...`` (each word quoted) or ``error MESSAGE``."""
    if not ok:
        return f"error {one_line(error)}"
    return " ".join(["ok", *(quote(v) for v in values)])


def callback_line(process: int, actor: str, skill: str, frame: int, ok: bool, reason="") -> str:
    """``callback PROCESS ACTOR SKILL FRAME ok`` or ``... FRAME failed REASON``."""
    head = f"callback {int(process)} {quote(actor)} {quote(skill)} {int(frame)}"
    return f"{head} ok" if ok else f"{head} failed {one_line(reason)}".rstrip()


def reply_lines(reply) -> list[str]:
    """Every line of a reply in protocol order: warnings, callbacks, then the final line.

    ``reply`` is a :class:`bas.interface.Reply` (``ok``, ``values``, ``error``, ``warnings``,
    ``callbacks`` of :class:`bas.motion.Completion`)."""
    lines = [f"warning {one_line(w)}" for w in reply.warnings]
    lines += [
        callback_line(c.process, c.actor, c.skill, c.frame, c.ok, c.reason) for c in reply.callbacks
    ]
    lines.append(final_line(reply.ok, reply.values, reply.error))
    return lines


def parameter_words(fn: Callable) -> list[str]:
    """A procedure's parameters after its context as ``NAME:TYPE`` (required) or
    ``NAME:TYPE=DEFAULT``: ``['prop:str', 'arm:str=right', 'frames:int=0']``."""
    words = []
    for p in list(inspect.signature(fn).parameters.values())[1:]:
        if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
            continue
        ann = p.annotation
        kind = "str" if ann is p.empty else getattr(ann, "__name__", str(ann))
        word = f"{p.name}:{kind}"
        if p.default is not p.empty:
            default = p.default
            if isinstance(default, bool):
                default = "true" if default else "false"
            word += f"={default}"
        words.append(word)
    return words
