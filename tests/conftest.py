import pytest

from bas.figures import builtin_figure
from bas.simulate import World


@pytest.fixture
def human():
    return builtin_figure("human")


@pytest.fixture
def world(human):
    return World(fps=25, figures={"human": human})
