"""``bas-session``: one animation session over standard input and output.

One command a line in, one reply a line out (``ok ...`` or ``error ...``); the completion
callbacks of finished skills come as their own ``callback ...`` lines right after the reply of
the command during which they fired, and warnings as ``warning ...`` lines. The commands are
those of :mod:`bas.interface` (send ``help``). With ``--render DIR`` every frame that
``advance`` computes is also drawn to ``DIR/frame_00001.png`` ... (written when the session ends).
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path

from bas.cli import add_version


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="bas-session",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Drive a bas animation session over stdin/stdout, one command a line.",
        epilog="example:\n  printf 'init fps=25\\ncreate actor ann\\nskill ann wave\\n"
        "advance 40\\nwhere ann\\nfinish\\n' | bas-session\n\n"
        "Commands: see `help` inside a session, or the bas.interface docstring.",
    )
    p.add_argument("--render", type=Path, help="draw the frames into this folder (PNG)")
    add_version(p)
    p.add_argument("--size", default="640x480", help="image size for --render, WxH")
    p.add_argument("--style", choices=["wireframe", "shaded"], default="wireframe")
    p.add_argument("--camera-eye", default="6,4,6", help="camera position for --render, x,y,z")
    return p


def main(argv: list[str] | None = None, stdin=None, stdout=None) -> int:
    args = parser().parse_args(argv)
    stdin = stdin or sys.stdin
    stdout = stdout or sys.stdout
    from bas.defaults import default_world
    from bas.interface import Interface, format_callback

    interface = Interface(default_world)
    renderer = writer = camera = None
    if args.render:
        from bas.camera import Camera
        from bas.render import PngSequenceWriter, Renderer

        try:
            w, h = (int(v) for v in args.size.lower().split("x"))
            eye = tuple(float(v) for v in args.camera_eye.split(","))
        except ValueError:
            print("bas-session: --size is WxH and --camera-eye x,y,z", file=sys.stderr)
            return 2
        renderer = Renderer(w, h, style=args.style)
        writer = PngSequenceWriter(args.render, background=True)  # draw while compressing
        camera = Camera("session", "perspective", eye, (0.0, 0.8, 0.0))
    with contextlib.ExitStack() as stack:
        if writer is not None:  # atomic frames; the renderer's buffers freed at the end
            stack.enter_context(renderer)
            stack.enter_context(writer)
        for line in stdin:
            line = line.strip()
            if not line:
                continue
            reply = interface.execute(line)
            out = [reply.line()]
            out += [f"warning {w}" for w in reply.warnings]
            out += [format_callback(c) for c in reply.callbacks]
            stdout.write("\n".join(out) + "\n")
            stdout.flush()
            if writer is not None:
                for state in reply.states:
                    writer.write(renderer.render(state, camera))
            if line.split()[0].lower() == "finish":
                break
    return 0


if __name__ == "__main__":
    sys.exit(main())
