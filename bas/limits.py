"""The limits on what a user's input may ask for, in one place (docs/scene-format.md, "Limits").

Every loop a user's number drives (frames, repeats, ``advance N``), every file bas reads and
every number it accepts is bounded here, so that hostile or mistaken input fails fast with a
clear message instead of running for ever or filling memory. Each limit is far above what a
real scene needs. The simulation core imports this module; it imports nothing.
"""

from __future__ import annotations

import math

__all__ = [
    "MAX_FILE_BYTES",
    "MAX_YAML_DEPTH",
    "MAX_YAML_NODES",
    "MAX_YAML_ALIASES",
    "MAX_INT_DIGITS",
    "MAX_FPS",
    "MAX_FRAMES",
    "MAX_ADVANCE",
    "MAX_REPEAT",
    "MAX_COORD",
    "MAX_LINE",
    "MAX_TIMELINE",
    "MAX_PIXELS",
    "check_number",
    "check_count",
]

#: A scene, views, variants, skill or figure file, bytes (4 MiB).
MAX_FILE_BYTES = 4 * 2**20
#: Nesting of YAML collections (mappings and lists) in one document.
MAX_YAML_DEPTH = 64
#: Values of one YAML document counted with aliases expanded (an alias bomb stops here).
MAX_YAML_NODES = 200_000
#: Aliases (``*name``) in one YAML document.
MAX_YAML_ALIASES = 1_000
#: Digits of an integer written in a file or a command.
MAX_INT_DIGITS = 30
#: Frames per second of a scene or session.
MAX_FPS = 1_000
#: Frames of a scene (``length``) or a session's frame count: 1,000,000 (11 h at 25 fps).
MAX_FRAMES = 1_000_000
#: Frames one ``advance N`` command computes (a controller sends several for more).
MAX_ADVANCE = 10_000
#: Repeat counts and other counts a skill takes (``nod_times times:``, a bend's frames).
MAX_REPEAT = 10_000
#: Largest magnitude of a coordinate, size, angle or other real number, m or degrees (1e6).
MAX_COORD = 1e6
#: Characters of one ``bas-session`` command line.
MAX_LINE = 8_192
#: Entries of a scene's timeline.
MAX_TIMELINE = 100_000
#: Pixels of one rendered image (width x height; 8192 x 8192).
MAX_PIXELS = 8192 * 8192


def check_number(value: float, what: str, limit: float = MAX_COORD) -> float:
    """``value`` as a float if it is finite and within ``±limit``; else ValueError saying so."""
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{what} must be a finite number, got {value!r}")
    if abs(v) > limit:
        raise ValueError(f"{what} must be within ±{limit:g}, got {value!r}")
    return v


def check_count(value: int, what: str, limit: int, low: int = 0) -> int:
    """``value`` if ``low <= value <= limit``; else ValueError saying the limit."""
    n = int(value)
    if n < low:
        raise ValueError(f"{what} must be {low} or more, got {n}")
    if n > limit:
        raise ValueError(f"{what} must be at most {limit:,} (bas's limit), got {n:,}")
    return n
