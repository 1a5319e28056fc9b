# bas: the two commands a new user needs are `make demo` and `make test` (see README.md).
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

# The installer: uv, pinned, in a small venv of its own (.uv/). `uv sync --locked` installs
# exactly uv.lock and refuses, instead of resolving again, when the lock no longer matches
# pyproject.toml (README.md, "Installs").
UV_VERSION := 0.13.15
UV         := .uv/bin/uv
UV_ENV     := UV_PROJECT_ENVIRONMENT=$(VENV) UV_PYTHON=$(PYTHON)

.PHONY: venv demo test test-fast lint format bench golden lock upgrade test-latest system-deps clean

# The Khronos glTF validator (Node.js, npm) used by tests/test_export.py.
VALIDATOR := tools/gltf-validate/node_modules/.package-lock.json

$(UV):
	test -x .uv/bin/python || $(PYTHON) -m venv .uv
	.uv/bin/python -m pip install --quiet --disable-pip-version-check uv==$(UV_VERSION)

# The project's environment: exactly the versions of uv.lock, the project itself editable (so
# the top-level skills/ and scenes/ are the ones in use). bas itself is rebuilt whenever its
# build files change (an editable install records whether bas is a package).
$(STAMP): pyproject.toml uv.lock setup.py bas/__init__.py | $(UV)
	@$(UV_ENV) $(UV) sync --locked --extra test --extra bench --reinstall-package bas --quiet || { \
	  echo "make: uv.lock does not match pyproject.toml (or could not be installed);" \
	       "run 'make lock', check the diff of uv.lock and commit it" >&2; exit 2; }
	touch $(STAMP)

$(VALIDATOR): tools/gltf-validate/package.json tools/gltf-validate/package-lock.json
	if command -v npm >/dev/null 2>&1; then \
	  cd tools/gltf-validate && npm ci --no-audit --no-fund --loglevel=error; \
	else echo "npm not found: the glTF validator test will be skipped"; fi

venv: $(STAMP) $(VALIDATOR)

# System libraries for headless OpenGL (Mesa's EGL and OSMesa), installed only when missing and
# only where this is allowed: as root with apt-get. Otherwise it says what to install.
system-deps:
	@sh tools/system-deps.sh

# The main job: render the shipped bar scenario to out/bar/bar.mp4.
demo: $(STAMP)
	$(VENV)/bin/bas-render scenes/bar.yaml --format mp4 -o out/bar

# The whole test suite, after the lint and format checks (ruff, configured in pyproject.toml).
test: $(STAMP) $(VALIDATOR) system-deps lint
	$(PY) -m pytest -q

# The quick tier while working: everything but the tests marked slow.
test-fast: $(STAMP) $(VALIDATOR)
	$(PY) -m pytest -q -m "not slow"

lint: $(STAMP)
	$(VENV)/bin/ruff check --quiet .
	$(VENV)/bin/ruff format --check --quiet .

# Apply the formatter and the linter's safe fixes.
format: $(STAMP)
	$(VENV)/bin/ruff check --fix --quiet .
	$(VENV)/bin/ruff format --quiet .

# Speed figures, one `NAME VALUE UNIT` line each.
bench: $(STAMP) system-deps
	$(PY) -m bench

# Regenerate the golden images after an intended change to the drawing (look at them!).
golden: $(STAMP)
	BAS_UPDATE_GOLDEN=1 $(PY) -m pytest -q tests/test_render.py tests/test_golden_scenes.py

# Refresh uv.lock after a change to pyproject.toml (keeps every pin that still fits).
lock: $(UV)
	$(UV_ENV) $(UV) lock

# A deliberate upgrade: every dependency to its newest release that pyproject.toml allows.
upgrade: $(UV)
	$(UV_ENV) $(UV) lock --upgrade

# The tests against the newest releases, in .venv-latest, without touching uv.lock or .venv
# (not run by CI: it shows what an upgrade would break before you make it).
test-latest: $(UV) $(VALIDATOR) system-deps
	rm -rf .venv-latest
	$(UV) venv --quiet --python $(PYTHON) .venv-latest
	VIRTUAL_ENV=.venv-latest $(UV) pip install --quiet --upgrade -e '.[test,bench]'
	.venv-latest/bin/python -m pytest -q

clean:
	rm -rf $(VENV) .venv-latest .uv out .pytest_cache .hypothesis tools/gltf-validate/node_modules
