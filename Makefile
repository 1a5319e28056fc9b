# bas: the two commands a new user needs are `make demo` and `make test` (see README.md).
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: venv demo test bench golden clean

# The Khronos glTF validator (Node.js, npm) used by tests/test_export.py.
VALIDATOR := tools/gltf-validate/node_modules/.package-lock.json

# Create the virtual environment if it is missing and (re)install the project whenever
# pyproject.toml changes. Editable, so the top-level skills/ and scenes/ are found.
$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test,bench]'
	touch $(STAMP)

$(VALIDATOR): tools/gltf-validate/package.json tools/gltf-validate/package-lock.json
	if command -v npm >/dev/null 2>&1; then \
	  cd tools/gltf-validate && npm ci --no-audit --no-fund --loglevel=error; \
	else echo "npm not found: the glTF validator test will be skipped"; fi

venv: $(STAMP) $(VALIDATOR)

# The main job: render the shipped bar scenario to out/bar/bar.mp4.
demo: $(STAMP)
	$(VENV)/bin/bas-render scenes/bar.yaml --format mp4 -o out/bar

# The whole test suite.
test: $(STAMP) $(VALIDATOR)
	$(PY) -m pytest -q

# Speed figures, one `NAME VALUE UNIT` line each.
bench: $(STAMP)
	$(PY) -m bench

# Regenerate the golden images after an intended change to the drawing (look at them!).
golden: $(STAMP)
	BAS_UPDATE_GOLDEN=1 $(PY) -m pytest -q tests/test_render.py tests/test_golden_scenes.py

clean:
	rm -rf $(VENV) out .pytest_cache .hypothesis tools/gltf-validate/node_modules
