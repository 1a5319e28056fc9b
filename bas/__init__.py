"""bas, the Basic Animation System: articulated actors moved by bend, fix and pivot, skills,
path planning and reach, rendered headless. Start at docs/architecture.md.

Importing ``bas`` imports nothing else (the simulation core needs numpy only); ``__version__``
is looked up in the installed metadata when first asked for, so that a ``bas-*`` program
reaches its Ctrl-C handler (:mod:`bas.cli`) without first importing ``importlib.metadata``."""

__all__ = ["__version__"]


def __getattr__(name: str) -> str:
    if name != "__version__":
        raise AttributeError(f"module 'bas' has no attribute {name!r}")
    from importlib.metadata import PackageNotFoundError, version

    try:
        value = version("bas")
    except PackageNotFoundError:  # a source tree on sys.path, not installed
        value = "0+unknown"
    globals()["__version__"] = value
    return value
