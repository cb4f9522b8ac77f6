# Everything runs from a virtual environment this Makefile makes itself (.venv), installed
# from the lock files in requirements/ (exact versions with hashes), so that a fresh machine
# runs the same libraries that produced the shipped results. `make lock` refreshes them.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
MAIN_STAMP := $(VENV)/.main-stamp
TEST_STAMP := $(VENV)/.test-stamp

.PHONY: setup setup-test paper paper-quick test lint bench models lock clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

# The main job's libraries only; the tests' tools come with setup-test.
# -qq on the editable step: setuptools >= 80 prints an information notice ("Editable
# installation ... be careful with folders named like your package") on every editable
# install, whatever the project; errors still show.
$(MAIN_STAMP): pyproject.toml requirements/main.lock | $(BIN)/python
	$(BIN)/python -m pip install --quiet --require-hashes -r requirements/main.lock
	$(BIN)/python -m pip install -qq --no-deps -e .
	touch $@

$(TEST_STAMP): pyproject.toml requirements/test.lock | $(BIN)/python
	$(BIN)/python -m pip install --quiet --require-hashes -r requirements/test.lock
	$(BIN)/python -m pip install -qq --no-deps -e .
	touch $@

setup: $(MAIN_STAMP)

setup-test: $(TEST_STAMP)

## The main job: every paper scenario for every controller -> renders/paper/report.md
## (--force: it replaces its own earlier result; a folder with anything else is still refused)
paper: setup
	$(BIN)/auvsim paper --force

paper-quick: setup
	$(BIN)/auvsim paper --quick --no-video --out renders/paper-quick --force

## Lint and the whole test suite (what CI runs)
test: setup-test
	$(BIN)/ruff check .
	$(BIN)/python -m pytest -q

lint: setup-test
	$(BIN)/ruff check .

bench: setup
	$(BIN)/python benchmarks/bench_startup.py
	$(BIN)/python benchmarks/bench_physics.py
	$(BIN)/python benchmarks/bench_controllers.py
	$(BIN)/python benchmarks/bench_render.py
	$(BIN)/python benchmarks/accuracy_integrators.py
	$(BIN)/python benchmarks/bench_envs.py
	$(BIN)/python benchmarks/bench_navigation.py

## Regenerate the vehicles' MJCF from their data files
models: setup
	$(BIN)/python -m auvsim.vehicles.build_models

## Re-resolve the lock files from pyproject.toml (newest versions that fit; needs the network
## to PyPI). Commit the result with the results it changes.
lock:
	$(PYTHON) -m venv $(VENV)-lock
	$(VENV)-lock/bin/python -m pip install --quiet uv
	$(VENV)-lock/bin/uv pip compile pyproject.toml --python-version 3.11 --generate-hashes \
		-o requirements/main.lock
	$(VENV)-lock/bin/uv pip compile pyproject.toml --extra test --python-version 3.11 \
		--generate-hashes -o requirements/test.lock
	rm -rf $(VENV)-lock

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .ruff_cache
