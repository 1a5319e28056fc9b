"""Commands as data: one typed value per command of the interface (seed 4.3).

The text protocol (``bas-session``, :meth:`bas.interface.Interface.execute`) and the scene
timeline (:class:`bas.scene.Session`) both produce these values, and one executor
(:meth:`bas.interface.Interface.run`) runs them, so a scene runs exactly as a controller's
commands do. Numbers are carried as Python floats and ints, never printed and read back.

- :func:`parse_words` turns the words of one command line into a value (raising
  :class:`bas.errors.CommandError` with the reply's message);
- :func:`format_command` writes a value back as a command line (for messages and logs; floats
  print as ``:g`` where that is exact, else in full), and ``parse_words(split(format(c)))``
  gives ``c`` back.

The package: ``_values`` (the dataclasses), ``_parse`` (reading), ``_format`` (writing).
Adding a command: a frozen dataclass in ``_values`` (its ``verb``), a branch in
:func:`parse_words` and :func:`format_command`, and a ``_run_<class>`` method on
:class:`bas.interface.Interface`.

Units: metres for positions and sizes (floor ``x, z``), degrees for angles, frames for time.
"""

from bas.commands._format import format_command, format_number
from bas.commands._parse import parse_line, parse_words, split
from bas.commands._values import (
    VERBS,
    Actors,
    Advance,
    Area,
    Areas,
    Bend,
    Cameras,
    Cancel,
    Command,
    CreateActor,
    CreateCamera,
    CreateProp,
    Destroy,
    Finish,
    Frame,
    Gesture,
    Help,
    Holding,
    Init,
    Load,
    Near,
    Params,
    ProcessState,
    PropInfo,
    Props,
    Skill,
    Skills,
    SwitchCamera,
    Version,
    Where,
    Who,
)

__all__ = [
    "Command",
    "Init",
    "Finish",
    "Help",
    "Area",
    "CreateActor",
    "CreateProp",
    "Destroy",
    "Skill",
    "Bend",
    "Cancel",
    "Gesture",
    "SwitchCamera",
    "Advance",
    "Where",
    "Near",
    "Who",
    "Skills",
    "Version",
    "Frame",
    "Load",
    "CreateCamera",
    "PropInfo",
    "Holding",
    "ProcessState",
    "Actors",
    "Props",
    "Areas",
    "Cameras",
    "Params",
    "VERBS",
    "split",
    "parse_words",
    "parse_line",
    "format_command",
    "format_number",
]
