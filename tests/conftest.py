import atexit
import os
import shutil
import tempfile

# Hypothesis keeps its example database and caches under the working directory by default;
# tests write only to temporary folders (this one is removed when the run ends), and every run
# is seeded (derandomize).
if "HYPOTHESIS_STORAGE_DIRECTORY" not in os.environ:
    _storage = tempfile.mkdtemp(prefix="bas-hypothesis-")
    os.environ["HYPOTHESIS_STORAGE_DIRECTORY"] = _storage
    atexit.register(shutil.rmtree, _storage, ignore_errors=True)

from hypothesis import settings  # noqa: E402

settings.register_profile("bas", derandomize=True, database=None, deadline=None)
settings.load_profile("bas")

import pytest  # noqa: E402

from bas.defaults import default_world  # noqa: E402
from bas.figures import builtin_figure  # noqa: E402


@pytest.fixture
def human():
    return builtin_figure("human")


@pytest.fixture
def world(human):
    return default_world(25, {"human": human})
