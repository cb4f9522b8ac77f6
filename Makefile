# Everything runs from a virtual environment this Makefile makes itself (.venv), installed
# from the lock files in requirements/ (exact versions with hashes), so that a fresh machine
# runs the same libraries that produced the shipped results. `make lock` refreshes them.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
MAIN_STAMP := $(VENV)/.main-stamp
TEST_STAMP := $(VENV)/.test-stamp

.PHONY: setup setup-test setup-system paper paper-quick test lint bench models lock clean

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

setup-test: setup-system $(TEST_STAMP)

## The Debian packages the viewer's tests need (tests/test_viewer.py): an X server (Xvfb), a
## key sender (xdotool) and the X and GL libraries that MuJoCo's GLFW window loads (GLFW itself
## comes with the glfw wheel). Installed only where apt-get exists, as root, and only those
## missing; elsewhere it says what to install and the Xvfb tests skip.
SYSTEM_PACKAGES := xvfb xdotool libgl1 libglx-mesa0 libgl1-mesa-dri libegl1 libx11-6 \
	libxrandr2 libxinerama1 libxcursor1 libxi6
setup-system:
	@missing=$$(for p in $(SYSTEM_PACKAGES); do \
		dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q 'ok installed' || echo $$p; \
	done); \
	if [ -z "$$missing" ]; then exit 0; fi; \
	if command -v apt-get >/dev/null 2>&1 && [ "$$(id -u)" = 0 ]; then \
		echo "setup-system: installing $$missing"; \
		{ apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
			--no-install-recommends $$missing >/dev/null; } \
		|| echo "setup-system: apt-get failed; the viewer's window tests will skip"; \
	else \
		echo "setup-system: missing Debian packages: $$missing (as root: apt-get install" \
			"$$missing); the viewer's window tests will skip"; \
	fi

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
