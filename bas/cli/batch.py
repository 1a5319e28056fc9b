"""``bas-batch``: render every variant of a variants file (a base scene and a matrix)."""

from __future__ import annotations

import argparse
import fnmatch
import json
import sys
import time
from pathlib import Path

from bas.cli import add_gl_options, add_version, run_main

EXAMPLES = """\
examples:
  bas-batch scenes/variants.yaml                  every variant, one worker per core
  bas-batch --list scenes/variants.yaml           the variants and their overrides, no render
  bas-batch scenes/variants.yaml --workers 2 -o out/v
  bas-batch scenes/variants.yaml --only 'v00[0-3]_*'
  bas-batch scenes/variants.yaml --scheduler tcp://scheduler-host:8786   on a Dask cluster

Variants whose outputs are complete (OUT/<variant>/.complete.json matches) are skipped: run the
same command again after an interruption. --force renders them again.
Exit status: 0 all done or skipped, 1 a variant failed (see the table), 2 invalid variants file
(the message says file:line:col), 3 the machine failed (an output folder that cannot be written,
missing OpenGL libraries: one line), 130 interrupted (complete variants are kept: run again).
Format, naming, resume, Dask: docs/batch.md.
"""


def _workers(text: str) -> int:
    try:
        n = int(text)
        if n < 1:
            raise ValueError
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a positive number of workers, got {text!r}"
        ) from None
    return n


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="bas-batch",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Render the variants of a bas variants file (a base scene and a matrix of "
        "overrides), each into OUT/<variant>/ with its frames and pose track.",
        epilog=EXAMPLES,
    )
    p.add_argument("variants", type=Path, help="the variants file (YAML)")
    add_version(p)
    p.add_argument(
        "--list", action="store_true", help="print the variants and their overrides, render nothing"
    )
    p.add_argument(
        "-o", "--out", type=Path, help="output folder (default: the file's out, else out/<name>/)"
    )
    p.add_argument(
        "--workers",
        type=_workers,
        help="local worker processes (default: the "
        "cores this process may use); 1 renders in this process",
    )
    p.add_argument(
        "--scheduler",
        metavar="tcp://HOST:PORT",
        help="run the jobs on this Dask scheduler's workers instead",
    )
    p.add_argument("--only", metavar="GLOB", help="only the variants whose name matches")
    p.add_argument("--force", action="store_true", help="render complete variants again")
    add_gl_options(
        p,
        "samples a pixel for every variant (over the file's render.antialias and matrix)",
    )
    return p


def _value(v) -> str:
    return v if isinstance(v, str) else json.dumps(v, separators=(",", ":"))


def _listing(batch) -> str:
    lines = [f"{batch.name}: {len(batch.variants)} variants of {batch.base} -> {batch.out}"]
    if batch.defaults:
        lines.append("defaults: " + " ".join(f"{o.key}={_value(o.value)}" for o in batch.defaults))
    width = max((len(v.name) for v in batch.variants), default=0)
    for v in batch.variants:
        sets = " ".join(f"{o.key}={_value(o.value)}" for o in v.overrides) or "(base scene)"
        lines.append(f"{v.name:<{width}}  {sets}")
    return "\n".join(lines)


def _tty_progress(total: int, stream=sys.stderr):
    if not stream.isatty():
        return None
    t0 = time.perf_counter()

    def show(report) -> None:
        n = len(report.results)
        fps = report.frames / max(time.perf_counter() - t0, 1e-9)
        stream.write(
            f"\rvariants {n}/{total} ({report.count('skipped')} skipped, "
            f"{report.count('failed')} failed)  {report.frames} frames  "
            f"{fps:5.1f} fps"
        )
        if n == total:
            stream.write("\n")
        stream.flush()

    return show


def main(argv: list[str] | None = None) -> int:
    """Run bas-batch; the exit status as its --help says."""
    return run_main("bas-batch", lambda: _main(argv), argv)


def _main(argv: list[str] | None) -> int:
    args = parser().parse_args(argv)
    from bas.batch import format_table, load_variants, run_batch
    from bas.errors import BasError

    try:
        batch = load_variants(args.variants, out=args.out)
    except BasError as e:  # invalid input (a program error keeps its traceback)
        print(f"bas-batch: {e}", file=sys.stderr)
        return 2
    if args.list:
        print(_listing(batch))
        return 0
    accept = (lambda name: fnmatch.fnmatchcase(name, args.only)) if args.only else None
    total = sum(1 for v in batch.variants if accept is None or accept(v.name))
    try:
        report = run_batch(
            batch,
            workers=args.workers,
            scheduler=args.scheduler,
            platform=args.platform,
            antialias=args.antialias,
            force=args.force,
            names=accept,
            progress=_tty_progress(total),
        )
    except (OSError, TimeoutError) as e:
        where = f"the Dask scheduler at {args.scheduler}" if args.scheduler else batch.out
        print(f"bas-batch: cannot use {where}: {e}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print(
            "\nbas-batch: interrupted; run the same command again to resume (complete "
            "variants are skipped)",
            file=sys.stderr,
        )
        return 130
    print(format_table(report))
    fps = report.frames / max(report.seconds, 1e-9)
    print(
        f"batch {batch.name}: {len(report.results)} variants: {report.count('done')} done, "
        f"{report.count('skipped')} skipped, {report.count('failed')} failed in "
        f"{report.seconds:.1f} s ({report.frames} frames, {fps:.1f} fps, {report.workers}) "
        f"-> {batch.out}"
    )
    return 0 if report.ok else 1


if __name__ == "__main__":
    sys.exit(main())
