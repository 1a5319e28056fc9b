"""``bas-session``: one animation session over standard input and output.

One command a line in; for each line, its event lines (``warning ...``, ``callback ...``) and
then exactly one final line, ``ok ...`` or ``error ...``: the protocol of docs/protocol.md.
The commands are those of :mod:`bas.interface` (send ``help``); every shipped figure can be
used. With ``--render DIR`` every frame that ``advance`` computes is also drawn, through the
session's active camera (``create camera``, ``camera NAME``; before any, the one of
``--camera-eye``), to ``DIR/frame_NNNNN.png``, NNNNN the frame (the folder appears when the
session ends).

A line is at most :data:`bas.limits.MAX_LINE` characters of UTF-8: a longer line is read
through without being held and answered with one ``error`` line, as is a line that is not
UTF-8; the session goes on.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import sys
from collections.abc import Iterator
from pathlib import Path

from bas import commands as cmd
from bas.cli import EXIT_HELP, add_version, run_main
from bas.errors import BasError
from bas.interface import Reply
from bas.limits import MAX_LINE, MAX_PIXELS


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="bas-session",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Drive a bas animation session over stdin/stdout, one command a line.",
        epilog="example:\n  printf 'init fps=25\\ncreate actor ann\\nskill ann wave\\n"
        "advance 40\\nwhere ann\\nfinish\\n' | bas-session\n\n"
        "Every reply ends with one line `ok ...` or `error ...`; the protocol, every command\n"
        "and its reply: docs/protocol.md (or `help` inside a session).\n"
        f"A line is at most {MAX_LINE:,} characters.\n" + EXIT_HELP,
    )
    p.add_argument("--render", type=Path, help="draw the frames into this folder (PNG)")
    add_version(p)
    p.add_argument("--size", default="640x480", help="image size for --render, WxH")
    p.add_argument("--style", choices=["wireframe", "shaded"], default="wireframe")
    p.add_argument("--camera-eye", default="6,4,6", help="camera position for --render, x,y,z")
    return p


def _lines(stdin, limit: int = MAX_LINE) -> Iterator[tuple[str | None, str]]:
    """``(line, "")`` for each line of ``stdin`` (text or, preferably, its binary buffer), or
    ``(None, why)`` for a line over ``limit`` characters (read through in pieces, never held
    whole) or not UTF-8."""
    source = getattr(stdin, "buffer", stdin)
    binary = source is not stdin or isinstance(stdin.read(0), bytes)
    eol = b"\n" if binary else "\n"
    while True:
        piece = source.readline(4 * limit + 4 if binary else limit + 1)
        if not piece:
            return
        if len(piece) > (4 * limit if binary else limit) and not piece.endswith(eol):
            while piece and not piece.endswith(eol):  # the rest of the long line, dropped
                piece = source.readline(1 << 16)
            yield None, f"the line is over {limit:,} characters"
            continue
        if binary:
            try:
                piece = piece.decode("utf-8")
            except UnicodeDecodeError as e:
                yield None, f"byte 0x{piece[e.start]:02x} at column {e.start + 1} is not UTF-8"
                continue
        if len(piece.rstrip("\r\n")) > limit:
            yield None, f"the line is over {limit:,} characters"
            continue
        yield piece, ""


def main(argv: list[str] | None = None, stdin=None, stdout=None) -> int:
    """Run bas-session; the exit status as its --help says."""
    return run_main("bas-session", lambda: _main(argv, stdin, stdout), argv)


def _main(argv: list[str] | None, stdin, stdout) -> int:
    args = parser().parse_args(argv)
    stdin = stdin or sys.stdin
    stdout = stdout or sys.stdout
    from bas.defaults import default_figures, default_world
    from bas.interface import Interface

    figures = default_figures("human")
    interface = Interface(lambda fps: default_world(fps, figures))
    renderer = writer = camera = None
    if args.render:
        from bas.camera import Camera
        from bas.render import PngSequenceWriter, Renderer

        try:
            w, h = (int(v) for v in args.size.lower().split("x"))
            eye = tuple(float(v) for v in args.camera_eye.split(","))
            if len(eye) != 3 or not all(map(math.isfinite, eye)) or not 0 < w * h <= MAX_PIXELS:
                raise ValueError
        except ValueError:
            print(
                f"bas-session: --size is WxH (at most {MAX_PIXELS:,} pixels) and --camera-eye "
                "x,y,z (finite)",
                file=sys.stderr,
            )
            return 2
        renderer = Renderer(w, h, style=args.style)
        writer = PngSequenceWriter(args.render, background=True)  # draw while compressing
        camera = Camera("session", "perspective", eye, (0.0, 0.8, 0.0))
    with contextlib.ExitStack() as stack:
        if writer is not None:  # atomic frames; the renderer's buffers freed at the end
            stack.enter_context(renderer)
            stack.enter_context(writer)
        for raw, why in _lines(stdin):
            if raw is None:  # too long or not UTF-8: one error line, and the session goes on
                value, reply = None, Reply(False, error=why)
            else:
                line = raw.rstrip("\r\n")
                value = _command(line)
                if writer is not None and _restarts(interface, value):
                    reply = _REFUSED_RESET
                else:
                    reply = interface.execute(line)
            stdout.write("\n".join(reply.lines()) + "\n")
            stdout.flush()
            if writer is not None:
                for state in reply.states:
                    cam = interface.cameras.get(state.camera, camera)
                    writer.write(renderer.render(state, cam), state.frame)
            if reply.ok and isinstance(value, cmd.Finish):
                break
    return 0


def _command(line: str):
    """The command value of a line, or None (blank, a comment, or a line that does not read:
    the interface gives its error)."""
    try:
        return cmd.parse_line(line)
    except BasError:
        return None


def _restarts(interface, value) -> bool:
    return isinstance(value, cmd.Init) and value.reset and interface.world is not None


_REFUSED_RESET = Reply(
    False,
    error="init reset=yes: not with --render (the new take would draw its frames over the "
    "numbers already drawn); finish, and start another bas-session",
)


if __name__ == "__main__":
    sys.exit(main())
