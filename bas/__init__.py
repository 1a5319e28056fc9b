"""bas, the Basic Animation System: articulated actors moved by bend, fix and pivot, skills,
path planning and reach, rendered headless. Start at docs/architecture.md.

Importing ``bas`` imports nothing else (the simulation core needs numpy only)."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("bas")
except PackageNotFoundError:  # a source tree on sys.path, not installed
    __version__ = "0+unknown"

__all__ = ["__version__"]
