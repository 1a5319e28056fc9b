"""A contact sheet of one stride, seen from the side (docs/walking.md, "The walk cycle").

``python tools/stride_sheet.py [OUT.png] [--speed V]`` simulates ``tools/stride_scene.yaml``
(one actor walking along +x; with ``--speed``, ``walk_to(speed=V)`` m/s), finds the first right
heel strike after 2 s (a steady stride), and draws every second frame of the stride that follows
it (two swings: 30 frames, 15 pictures, at the default pace), each from a parallel camera on the
actor's right that follows the body, labelled with its frame and which feet touch the floor.
Needs the renderer (OpenGL: EGL or OSMesa).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from bas.export.track import PoseTrack
from bas.render import Renderer
from bas.scene import Session, load_scene

HERE = Path(__file__).resolve().parent
SCENE = HERE / "stride_scene.yaml"
SIZE = (200, 260)


def stride_frames(scene) -> tuple[list, int, np.ndarray, int]:
    """The frame states, the first right heel strike after 2 s, each frame's contact flags
    (F, 2): left, right foot on the floor, and the frames of the stride that follows it (to
    the next right heel strike)."""
    states = list(Session(scene).frames(scene.spec.length))
    track = PoseTrack(scene.spec.fps)
    for s in states:
        track.add(s)
    a = track.arrays()
    limbs = list(a["actor/ann/limbs"])
    w, tip = a["actor/ann/world"], a["actor/ann/tip"]
    low = []
    for side in "lr":
        idx = [limbs.index(f"{side}_{p}") for p in ("heel", "toe", "foot")]
        pts = np.concatenate([w[:, idx][..., 1, 3], tip[:, idx][..., 1]], axis=1)
        low.append(pts.min(axis=1))
    contact = np.stack(low, axis=1) < 1e-3
    heel = w[:, limbs.index("r_heel"), 1, 3]
    strikes = np.flatnonzero((heel[1:] < 1e-9) & (heel[:-1] > 1e-6)) + 1
    after = strikes[strikes >= 2 * scene.spec.fps]
    first = int(after[0])
    return states, first, contact, int(after[1]) - first


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("out", nargs="?", type=Path, default=HERE.parent / "docs" / "walk_stride.png")
    p.add_argument("--speed", type=float, default=0.0, help="walk_to's speed, m/s (0: default)")
    args = p.parse_args(sys.argv[1:] if argv is None else argv)
    out = args.out
    text = SCENE.read_text()
    if args.speed:
        text = text.replace(
            'args: ["3.5,0"]}', f'args: ["3.5,0"], params: {{speed: {args.speed}}}}}'
        )
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / SCENE.name
        path.write_text(text)
        scene = load_scene(path)
        states, first, contact, stride = stride_frames(scene)
    frames = list(range(first, first + stride, 2))
    base = scene.cameras["side"]
    r = Renderer(*SIZE, style="shaded", floor=(-5.0, -1.5, 5.0, 1.5))
    tiles = []
    for f in frames:
        x = float(states[f].actors["ann"].limb2world[0, 0, 3])
        cam = dataclasses.replace(
            base, eye=(x, base.eye[1], base.eye[2]), target=(x, base.target[1], base.target[2])
        )
        img = Image.fromarray(r.render(states[f], cam))
        d = ImageDraw.Draw(img)
        feet = {(True, True): "both feet", (True, False): "left foot", (False, True): "right foot"}
        d.text((4, 4), f"frame {f - first:2d}", fill=(0, 0, 0))
        d.text((4, 16), feet.get(tuple(contact[f]), "none"), fill=(0, 0, 0))
        tiles.append(img)
    cols = 8
    rows = (len(tiles) + cols - 1) // cols
    sheet = Image.new("RGB", (cols * SIZE[0], rows * SIZE[1]), (255, 255, 255))
    for i, t in enumerate(tiles):
        sheet.paste(t, ((i % cols) * SIZE[0], (i // cols) * SIZE[1]))
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.NamedTemporaryFile(dir=out.parent, suffix=".png", delete=False) as tmp:
        sheet.save(tmp.name)
    Path(tmp.name).replace(out)
    print(f"{out}: frames {frames[0]}..{frames[-1]} (right heel strike at {first})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
