# wallclimb: the two set-up commands are `make demo` and `make test`; each creates .venv if missing.
# Every Python package comes from uv.lock (exact versions and hashes); uv itself from
# requirements/uv.txt (hashes). `make lock` refreshes both after a change to pyproject.toml.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
TOOLS := .venv-tools
UV := $(TOOLS)/bin/uv
STAMP := $(VENV)/.installed
TEST_STAMP := $(VENV)/.installed-test
MUT_STAMP := $(VENV)/.installed-mutation
INSTALL_DEPS := pyproject.toml uv.lock setup.py src/wallclimb/control/_hotpath.c
export MUJOCO_GL ?= egl
# uv uses this machine's Python and never downloads one; the project's environment is .venv. Installs
# compile every module's bytecode (as pip does; uv does not by default), so that a run does not compile
# its imports again each time where Python may not write bytecode (PYTHONDONTWRITEBYTECODE).
export UV_PYTHON_DOWNLOADS := never
export UV_PROJECT_ENVIRONMENT := $(VENV)
# `uv sync --locked` on a lock that no longer matches pyproject.toml says this, once, and stops.
LOCK_CHECK = $(UV) lock --check --quiet --python $(PYTHON) 2>/dev/null || \
	{ echo "uv.lock does not match pyproject.toml: run \`make lock\` and commit uv.lock" >&2; exit 1; }

.PHONY: demo test lint format bench clean images system-deps studio mutation lock lock-check

$(UV): requirements/uv.txt
	$(PYTHON) -m venv $(TOOLS)
	$(TOOLS)/bin/pip install --quiet --disable-pip-version-check --require-hashes -r requirements/uv.txt
	touch $@

$(STAMP): $(INSTALL_DEPS) | $(UV)
	@$(LOCK_CHECK)
	$(UV) sync --locked --inexact --quiet --compile-bytecode --python $(PYTHON)
	$(PY) -m compileall -q -j 0 src
	touch $@

$(TEST_STAMP): $(INSTALL_DEPS) | $(UV)
	@$(LOCK_CHECK)
	$(UV) sync --locked --extra test --quiet --compile-bytecode --python $(PYTHON)
	$(PY) -m compileall -q -j 0 src
	touch $@ $(STAMP)

# `make lock-check`: fails with one line when pyproject.toml changed and uv.lock was not refreshed.
lock-check:
	@$(LOCK_CHECK)

# `make lock`: re-resolve uv.lock from pyproject.toml (newest versions within its ranges) and commit it.
lock: | $(UV)
	$(UV) lock --python $(PYTHON)

# `make demo`: 30 s of the default strategy with video, then the five paper strategies compared.
demo: $(STAMP)
	$(VENV)/bin/wallclimb run --strategy crosswise --duration 30 --out out/demo --force
	$(VENV)/bin/wallclimb compare --duration 30 --out out/compare --plots --force
	@echo ""
	@echo "demo outputs:"
	@echo "  out/demo/climb.mp4        video of the climb (H.264, 640x480, 30 fps)"
	@echo "  out/demo/climb.png        COM height over the effectors' state timeline"
	@echo "  out/demo/trajectory.npz   the run, sample by sample (docs/trajectory-format.md)"
	@echo "  out/demo/summary.json     the run's numbers"
	@echo "  out/compare/compare.md    table of the five paper strategies (also compare.csv)"
	@echo "  out/compare/compare.png   their COM heights over time"
	@echo "  out/compare/<strategy>/   each strategy's summary, trajectory and plot"

# `make studio`: the live studio in the browser (http://127.0.0.1:8080), until Ctrl-C.
studio: $(STAMP)
	$(VENV)/bin/wallclimb studio

# `make images`: regenerate the README's images in docs/images/ (a video frame and the plots).
images: $(STAMP)
	$(PY) scripts/make_readme_images.py --duration 30

# System packages the real-client tests drive (chromium, xvfb, blender, node): installed with apt when
# missing and running as root; otherwise those tests skip and say why.
system-deps:
	@sh scripts/install-system-deps.sh

test: $(TEST_STAMP) system-deps lint
	$(PY) -m pytest -n 2 tests

$(MUT_STAMP): $(INSTALL_DEPS) | $(UV)
	@$(LOCK_CHECK)
	$(UV) sync --locked --extra test --extra mutation --quiet --python $(PYTHON)
	touch $@ $(TEST_STAMP) $(STAMP)

# `make mutation`: mutmut over climbing/, control/ and simulation/metrics.py, module group by module
# group with the fast tests that pin each (scripts/mutation.py; copies in out/mutation/, incremental).
# Not part of `make test` or CI (slow); run it before a release. GROUPS="--group metrics" restricts it.
GROUPS ?=
mutation: $(MUT_STAMP)
	nice -n 10 $(PY) scripts/mutation.py $(GROUPS)

lint: $(TEST_STAMP)
	$(VENV)/bin/ruff check src tests benchmarks scripts
	$(VENV)/bin/ruff format --check src tests benchmarks scripts
	$(VENV)/bin/mypy

format: $(TEST_STAMP)
	$(VENV)/bin/ruff format src tests benchmarks scripts
	$(VENV)/bin/ruff check --fix src tests benchmarks scripts

bench: $(STAMP)
	$(VENV)/bin/wallclimb bench --timestep 1e-4
	$(VENV)/bin/wallclimb bench

clean:
	rm -rf out build *.egg-info
