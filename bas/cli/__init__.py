"""Command-line programs: thin layers that parse arguments, call the library and report.

Every program exits with one of these statuses (each says so in ``--help``):

* 0 done (also when Ctrl-C comes after the output is complete);
* 1 a program error (a bug: its traceback is printed) or, for bas-batch, a failed variant;
* 2 invalid input: the message says ``file:line:col``; nothing is written;
* 3 the machine failed: an output that cannot be written (a read-only folder, a full disk),
  missing OpenGL libraries, a platform that cannot be used; one line, nothing left behind;
* 130 interrupted (Ctrl-C, at any moment, imports included): nothing that looks complete.

Until a program's ``main`` runs, Ctrl-C ends the process at once with status 130 (importing
this package from a ``bas-*`` console script installs that handler); nothing has been written
then. Once the output is complete (:func:`completed`), Ctrl-C is ignored until the process
ends, when the program was started from the command line (``main()`` with no ``argv``).
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
from collections.abc import Callable

import bas

__all__ = ["add_version", "add_gl_options", "run_main", "completed", "EXIT_HELP"]

EXIT_OK, EXIT_FAILED, EXIT_INPUT, EXIT_MACHINE, EXIT_INTERRUPTED = 0, 1, 2, 3, 130

EXIT_HELP = (
    "Exit status: 0 done, 1 program error, 2 invalid input (the message says file:line:col; "
    "nothing written), 3 the machine failed (an unwritable or full output folder, missing GL "
    "libraries; one line, nothing left), 130 interrupted (Ctrl-C: nothing that looks complete)."
)


def _interrupted_early(signum, frame) -> None:  # pragma: no cover - timing dependent
    try:
        prog = os.path.basename(sys.argv[0] if sys.argv else "bas")
        os.write(2, f"\n{prog}: interrupted; nothing written\n".encode())
    finally:
        os._exit(EXIT_INTERRUPTED)


_SCRIPT = os.path.basename(sys.argv[0] if sys.argv else "").startswith("bas-")
if _SCRIPT and signal.getsignal(signal.SIGINT) is signal.default_int_handler:
    signal.signal(signal.SIGINT, _interrupted_early)

_own_signals = False  # run_main was called for the command line: completed() may ignore SIGINT


def run_main(prog: str, body: Callable[[], int], argv: list[str] | None = None) -> int:
    """Run a program's ``body`` and turn invalid input, the machine's failures and Ctrl-C
    into one line and an exit status (see the module's docstring); a program error keeps its
    traceback. ``argv`` None means the program runs from the command line (it may then leave
    SIGINT ignored once its output is complete)."""
    global _own_signals
    from bas.errors import BasError, MachineError, os_error_message

    _own_signals = argv is None and _SCRIPT
    if _own_signals:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        return body()
    except KeyboardInterrupt:
        print(f"\n{prog}: interrupted; nothing written", file=sys.stderr)
        return EXIT_INTERRUPTED
    except MachineError as e:
        print(f"{prog}: {e}", file=sys.stderr)
        return EXIT_MACHINE
    except BasError as e:
        print(f"{prog}: {e}", file=sys.stderr)
        return EXIT_INPUT
    except OSError as e:
        print(f"{prog}: {os_error_message(e)}", file=sys.stderr)
        return EXIT_MACHINE
    except MemoryError:
        print(f"{prog}: out of memory", file=sys.stderr)
        return EXIT_MACHINE


def completed() -> None:
    """Call when the output is complete: from here on Ctrl-C is ignored (exit 0, output
    kept), when the program runs from the command line."""
    if _own_signals:
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def add_gl_options(parser: argparse.ArgumentParser, antialias_help: str) -> None:
    """``--antialias`` and ``--platform``, their choices taken from the renderer
    (:data:`bas.render.SAMPLE_COUNTS`, :data:`bas.render.PLATFORMS`; importing bas.render
    imports neither OpenGL nor pyrender)."""
    from bas.render import PLATFORMS, SAMPLE_COUNTS

    counts = list(SAMPLE_COUNTS)
    parser.add_argument(
        "--antialias",
        type=int,
        choices=counts,
        metavar="{" + ",".join(map(str, counts)) + "}",
        help=antialias_help,
    )
    parser.add_argument(
        "--platform",
        choices=list(PLATFORMS),
        help="OpenGL platform (default: $PYOPENGL_PLATFORM or egl)",
    )


def add_version(parser: argparse.ArgumentParser) -> None:
    """``--version``: the program's name and the installed bas version, then exit 0."""
    parser.add_argument(
        "--version",
        action="version",
        version=f"%(prog)s {bas.__version__}",
        help="print the program's version and exit",
    )
