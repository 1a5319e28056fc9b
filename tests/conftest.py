import os
import tempfile

# Hypothesis keeps its example database and caches under the working directory by default;
# tests write only to temporary folders, and every run is seeded (derandomize).
os.environ.setdefault("HYPOTHESIS_STORAGE_DIRECTORY", tempfile.mkdtemp(prefix="bas-hypothesis-"))

from hypothesis import settings  # noqa: E402

settings.register_profile("bas", derandomize=True, database=None, deadline=None)
settings.load_profile("bas")

import pytest

from bas.figures import builtin_figure
from bas.simulate import World


@pytest.fixture
def human():
    return builtin_figure("human")


@pytest.fixture
def world(human):
    return World(fps=25, figures={"human": human})
