"""``bas-render``: render a scene file to a PNG sequence or an MP4."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from bas.cli import add_gl_options, add_version, completed, run_main
from bas.limits import MAX_PIXELS

EXAMPLES = """\
examples:
  bas-render scenes/bar.yaml                      PNG frames in out/bar/
  bas-render scenes/bar.yaml --format mp4         out/bar/bar.mp4
  bas-render scenes/bar.yaml --style shaded --size 320x240 --frames 0:50
  bas-render scenes/bar.yaml --format mp4 --antialias 0   aliased lines, ~2x the speed
  bas-render scenes/bar.yaml --camera top --track out/bar.npz
  bas-render --check scenes/bar.yaml              validate only, write nothing
  bas-render --schema > scene.schema.json         JSON Schema for editors

Exit status: 0 done; 1 a program error (with its traceback); 2 invalid input (the message says
file:line:col; nothing written); 3 the machine failed (an output folder that cannot be written or
a full disk, missing OpenGL libraries, a bad $PYOPENGL_PLATFORM: one line, nothing left behind);
130 interrupted (Ctrl-C: nothing that looks complete; once "rendered" is printed, 0).
Limits (frames, fps, sizes, file size): docs/scene-format.md, "Limits".
Scene format: docs/scene-format.md. Skills: docs/skill-language.md.
"""


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
        if w <= 0 or h <= 0:
            raise ValueError
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected WIDTHxHEIGHT such as 640x480, got {text!r}"
        ) from None
    if w * h > MAX_PIXELS:
        raise argparse.ArgumentTypeError(f"at most {MAX_PIXELS:,} pixels, got {text!r}")
    return w, h


def _frames(text: str) -> slice:
    try:
        a, b = text.split(":")
        s = slice(int(a) if a else None, int(b) if b else None)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected A:B (frames A to B-1, like a Python slice), got {text!r}"
        ) from None
    return s


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="bas-render",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Render a bas scene file (YAML) to an animation: a PNG sequence or an MP4.",
        epilog=EXAMPLES,
    )
    p.add_argument("scene", nargs="?", type=Path, help="the scene file (YAML)")
    add_version(p)
    p.add_argument(
        "-o", "--out", type=Path, help="output folder, or FILE.mp4 (default: out/<scene name>/)"
    )
    p.add_argument("--format", choices=["png", "mp4"], help="default: the scene's render.format")
    p.add_argument("--camera", help="render every frame through this camera (ignores cuts)")
    p.add_argument("--style", choices=["wireframe", "shaded"], help="default: the scene's")
    p.add_argument("--size", type=_size, help="WIDTHxHEIGHT in pixels, e.g. 640x480")
    p.add_argument(
        "--frames",
        type=_frames,
        default=slice(None),
        help="A:B renders frames A to B-1 (a Python slice); default all",
    )
    p.add_argument("--track", type=Path, help="also write the pose track (.npz)")
    p.add_argument("--bvh", type=Path, help="also write one BVH per actor into this folder")
    p.add_argument("--gltf", type=Path, help="also write the scene as binary glTF (.glb)")
    p.add_argument("--plan-map", type=Path, help="also draw the floor plan (.png or .svg)")
    p.add_argument("--curves", type=Path, help="also plot joint-angle curves (.png)")
    add_gl_options(
        p,
        "samples a pixel: 0 none (fastest), 4 smooth; default: the scene's render.antialias",
    )
    p.add_argument("--no-render", action="store_true", help="simulate and export only")
    p.add_argument("--check", action="store_true", help="validate the scene and exit")
    p.add_argument("--schema", action="store_true", help="print the scene JSON Schema and exit")
    return p


def main(argv: list[str] | None = None) -> int:
    """Run bas-render; the exit status as its --help says."""
    return run_main("bas-render", lambda: _main(argv), argv)


def _main(argv: list[str] | None) -> int:
    args = parser().parse_args(argv)
    from bas.errors import SceneError
    from bas.scene import json_schema, load_scene

    if args.schema:
        json.dump(json_schema(), sys.stdout, indent=2)
        sys.stdout.write("\n")
        return 0
    if args.scene is None:
        parser().error("the scene file is required")
    try:
        scene = load_scene(args.scene)
        if args.camera and args.camera not in scene.cameras:
            raise SceneError(
                str(args.scene),
                1,
                1,
                f"--camera {args.camera!r}: no such camera; "
                f"the scene has: {', '.join(scene.cameras) or 'none'}",
            )
        first, stop, _ = args.frames.indices(scene.spec.length)
        if args.frames.step not in (None, 1) or first >= stop:
            raise SceneError(
                str(args.scene),
                1,
                1,
                f"--frames {args.frames.start}:{args.frames.stop} selects no frames of "
                f"0..{scene.spec.length - 1}",
            )
    except SceneError as e:
        print(f"bas-render: {e}", file=sys.stderr)
        return 2
    if args.check:
        print(
            f"{args.scene}: ok ({scene.spec.length} frames, {len(scene.spec.actors)} actors, "
            f"{len(scene.spec.timeline)} timeline entries)"
        )
        return 0
    from bas.pipeline import RenderOptions, output_path, render_scene, tty_progress

    spec = scene.spec.render
    opts = RenderOptions(
        out=args.out or Path("out") / scene.name,
        format=args.format or spec.format,
        camera=args.camera,
        style=args.style or spec.style,
        size=args.size or spec.size,
        antialias=spec.antialias if args.antialias is None else args.antialias,
        frames=args.frames,
        track=args.track,
        bvh=args.bvh,
        gltf=args.gltf,
        plan_map=args.plan_map,
        curves=args.curves,
        platform=args.platform,
        draw=not args.no_render,
    )
    # invalid input says file:line:col (exit 2), the machine's failures one line (exit 3),
    # Ctrl-C 130: bas.cli.run_main; the writers removed their partial output on the way out
    result = render_scene(scene, opts, progress=tty_progress())
    completed()  # the output is in place: from here Ctrl-C changes nothing
    for note in result.notes:
        print(f"bas-render: note: {note}", file=sys.stderr)
    fps = result.frames / max(result.seconds, 1e-9)
    took = f"{result.frames} frames in {result.seconds:.1f} s ({fps:.1f} fps)"
    if opts.draw:
        print(f"rendered {took} -> {output_path(scene, opts)}")
    elif result.outputs:  # --no-render: nothing drawn, only the exports
        print(f"simulated {took}, nothing drawn -> {', '.join(map(str, result.outputs))}")
    else:
        print(f"simulated {took}, nothing drawn or written (--no-render without an export)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
