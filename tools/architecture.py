"""Draw the house: bas's parts and which imports which, as an SVG for docs/architecture.md.

    python tools/architecture.py                 # writes docs/architecture.svg
    python tools/architecture.py --check         # exit 1 if docs/architecture.svg is stale
    python tools/architecture.py --print         # the part graph as text

Every ``import`` of a ``bas`` module in ``bas/`` (at module level or inside a function) is read
with ``ast``; modules are grouped into parts (a subpackage is one part: ``bas.render``; a
top-level module is its own part: ``bas.cast``); an arrow from part A to part B means some
module of A imports one of B. Parts are drawn in layers by the longest import chain below
them (the bottom row imports no other part), coloured by their role: the simulation core,
reading scenes, the outputs, running things, the programs. The picture is made only from the
code, deterministically, so a test can tell when the committed one is stale.
"""

from __future__ import annotations

import argparse
import ast
import sys
from collections import defaultdict
from html import escape
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
BAS = REPO / "bas"
SVG = REPO / "docs" / "architecture.svg"

# Roles, for the colours and the legend (a part not named here is "core").
ROLES = {
    "bas.scene": "scene",
    "bas.figures": "scene",
    "bas.defaults": "scene",
    "bas.textfile": "scene",
    "bas.yamlfile": "scene",
    "bas.render": "outputs",
    "bas.export": "outputs",
    "bas.meshes": "outputs",
    "bas.outfile": "outputs",
    "bas.pipeline": "running",
    "bas.batch": "running",
    "bas.cli": "programs",
}
COLOURS = {
    "core": ("#dbe8f6", "the simulation core (numpy only)"),
    "scene": ("#f6ecd2", "reading files a user wrote"),
    "outputs": ("#dcefd9", "outputs: frames, exports (read the frame state)"),
    "running": ("#eadcf2", "running a scene, a batch"),
    "programs": ("#f3d9d9", "the programs (thin)"),
}


def module_name(path: Path) -> str:
    rel = path.relative_to(REPO).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def imports_of(path: Path, name: str) -> set[str]:
    """The ``bas`` modules that the module ``name`` at ``path`` imports (absolute names)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.split(".")[0] == "bas"}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            if module.split(".")[0] != "bas":
                continue
            out.add(module)
            for alias in node.names:  # `from bas.skills import walking` imports a module
                out.add(f"{module}.{alias.name}")
    return out


def module_graph() -> dict[str, set[str]]:
    """Every module of bas and the bas modules it imports (only ones that exist)."""
    paths = {module_name(p): p for p in sorted(BAS.rglob("*.py"))}
    graph = {}
    for name, path in paths.items():
        graph[name] = {m for m in imports_of(path, name) if m in paths and m != name}
    return graph


def part_of(module: str) -> str:
    parts = module.split(".")
    if len(parts) == 1:
        return module
    top = ".".join(parts[:2])
    return top


def part_graph(graph: dict[str, set[str]]) -> dict[str, set[str]]:
    parts: dict[str, set[str]] = defaultdict(set)
    for module, deps in graph.items():
        if module == "bas":
            continue
        a = part_of(module)
        parts[a]
        for d in deps:
            b = part_of(d)
            if b != a and b != "bas":
                parts[a].add(b)
    return dict(parts)


def layers(parts: dict[str, set[str]]) -> dict[str, int]:
    """Longest chain of imports below each part (0: imports no other part). Parts in a circle
    share the layer of the circle's deepest member (a circle is drawn, not hidden)."""
    depth: dict[str, int] = {}
    visiting: set[str] = set()

    def visit(p: str) -> int:
        if p in depth:
            return depth[p]
        if p in visiting:
            return 0
        visiting.add(p)
        d = 1 + max((visit(q) for q in sorted(parts[p])), default=-1)
        visiting.discard(p)
        depth[p] = d
        return d

    for p in sorted(parts):
        visit(p)
    return depth


def svg(parts: dict[str, set[str]]) -> str:
    depth = layers(parts)
    rows: dict[int, list[str]] = defaultdict(list)
    for p in sorted(parts):
        rows[depth[p]].append(p)
    box_w, box_h, gap_x, gap_y, margin = 118, 30, 14, 46, 20
    width = margin * 2 + max(len(r) for r in rows.values()) * (box_w + gap_x) - gap_x
    n_rows = max(rows) + 1
    legend_h = 22 * len(COLOURS) + 30
    height = margin * 2 + n_rows * (box_h + gap_y) - gap_y + legend_h
    where: dict[str, tuple[float, float]] = {}
    for level, names in rows.items():
        y = margin + (n_rows - 1 - level) * (box_h + gap_y)
        row_w = len(names) * (box_w + gap_x) - gap_x
        x0 = (width - row_w) / 2
        for i, name in enumerate(names):
            where[name] = (x0 + i * (box_w + gap_x), y)
    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" height="{height:.0f}" '
        f'viewBox="0 0 {width:.0f} {height:.0f}" font-family="sans-serif" font-size="12">',
        '<defs><marker id="a" viewBox="0 0 10 10" refX="10" refY="5" markerWidth="7" '
        'markerHeight="7" orient="auto"><path d="M0,0 L10,5 L0,10 z" fill="#667"/></marker></defs>',
        f'<rect width="{width:.0f}" height="{height:.0f}" fill="white"/>',
    ]
    for a in sorted(parts):
        ax, ay = where[a]
        for b in sorted(parts[a]):
            bx, by = where[b]
            up = depth[b] >= depth[a]  # an arrow that does not point down: a circle
            colour = "#c0392b" if up else "#99a"
            x1, y1 = ax + box_w / 2, ay + (0 if up else box_h)
            x2, y2 = bx + box_w / 2, by + (box_h if not up else 0)
            if up:
                y2 = by + box_h
            out.append(
                f'<line x1="{x1:.1f}" y1="{y1:.1f}" x2="{x2:.1f}" y2="{y2:.1f}" '
                f'stroke="{colour}" stroke-width="1" marker-end="url(#a)" opacity="0.7"/>'
            )
    for name, (x, y) in sorted(where.items()):
        fill = COLOURS[ROLES.get(name, "core")][0]
        label = name.removeprefix("bas.")
        out.append(
            f'<rect x="{x:.1f}" y="{y:.1f}" width="{box_w}" height="{box_h}" rx="5" '
            f'fill="{fill}" stroke="#556"/>'
        )
        out.append(
            f'<text x="{x + box_w / 2:.1f}" y="{y + box_h / 2 + 4:.1f}" '
            f'text-anchor="middle">{escape(label)}</text>'
        )
    y = height - margin - legend_h + 14
    for fill, text in COLOURS.values():
        out.append(
            f'<rect x="{margin}" y="{y - 11}" width="14" height="14" fill="{fill}" stroke="#556"/>'
        )
        out.append(f'<text x="{margin + 20}" y="{y}">{escape(text)}</text>')
        y += 22
    out.append(
        f'<text x="{width - margin}" y="{height - margin}" text-anchor="end" fill="#667">'
        "an arrow: imports; made by python tools/architecture.py</text>"
    )
    out.append("</svg>")
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--check", action="store_true", help="exit 1 if the committed SVG is stale")
    p.add_argument("--print", action="store_true", help="print the part graph as text")
    args = p.parse_args(argv)
    parts = part_graph(module_graph())
    if args.print:
        depth = layers(parts)
        for name in sorted(parts, key=lambda n: (-depth[n], n)):
            deps = ", ".join(q.removeprefix("bas.") for q in sorted(parts[name]))
            print(f"{depth[name]}  {name.removeprefix('bas.'):<12} -> {deps}")
        return 0
    text = svg(parts)
    if args.check:
        if not SVG.exists() or SVG.read_text() != text:
            print(f"{SVG.relative_to(REPO)} is stale: run python tools/architecture.py")
            return 1
        return 0
    SVG.write_text(text)
    print(f"wrote {SVG.relative_to(REPO)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
