"""Command-line programs: thin layers that parse arguments, call the library and report."""

from __future__ import annotations

import argparse

import bas

__all__ = ["add_version"]


def add_version(parser: argparse.ArgumentParser) -> None:
    """``--version``: the program's name and the installed bas version, then exit 0."""
    parser.add_argument(
        "--version",
        action="version",
        version=f"%(prog)s {bas.__version__}",
        help="print the program's version and exit",
    )
