# bas: the two commands a new user needs are `make demo` and `make test` (see README.md).
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: venv demo test bench golden clean

# Create the virtual environment if it is missing and (re)install the project whenever
# pyproject.toml changes. Editable, so the top-level skills/ and scenes/ are found.
$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test,bench]'
	touch $(STAMP)

venv: $(STAMP)

# The main job: render the shipped bar scenario to out/bar/bar.mp4.
demo: $(STAMP)
	$(VENV)/bin/bas-render scenes/bar.yaml --format mp4 -o out/bar

# The whole test suite.
test: $(STAMP)
	$(PY) -m pytest -q

# Speed figures, one `NAME VALUE UNIT` line each.
bench: $(STAMP)
	$(PY) -m bench

# Regenerate the golden images after an intended change to the drawing (look at them!).
golden: $(STAMP)
	BAS_UPDATE_GOLDEN=1 $(PY) -m pytest -q tests/test_render.py tests/test_golden_scenes.py

clean:
	rm -rf $(VENV) out .pytest_cache .hypothesis
