# Fresh machine: `make run` sets up .venv and runs the main job; `make test` sets up and runs the tests.
# `make setup` installs, then compiles every Numba kernel ahead on all cores (`rotorrub compile`; again only
# when a source file changed), so that the first run of every command starts at once.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
OUT ?= out

SMOKE_VENV ?= .venv-smoke

.PHONY: setup run test test-long bench bench-cli smoke clean

# `make test`: in parallel (pytest-xdist, one worker per core; a test module stays on one worker, so that its
# module fixtures are computed once), the long end-to-end checks (marker `long`) left to `make test-long`;
# both print their 15 slowest tests. TEST_WORKERS=0 runs in one process.
TEST_WORKERS ?= auto
PYTEST_PARALLEL = $(if $(filter 0,$(TEST_WORKERS)),,-n $(TEST_WORKERS) --dist loadfile)

$(BIN)/rotorrub: pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(BIN)/rotorrub

KERNELS := $(VENV)/.kernels-compiled

$(KERNELS): $(BIN)/rotorrub $(shell find src -name '*.py' 2>/dev/null)
	$(BIN)/rotorrub compile
	touch $(KERNELS)

setup: $(BIN)/rotorrub $(KERNELS)

run: setup
	$(BIN)/rotorrub reproduce --out $(OUT)

test: setup
	$(BIN)/python -m pytest -q $(PYTEST_PARALLEL) -m "not long" --durations=15

test-long: setup
	$(BIN)/python -m pytest -q $(PYTEST_PARALLEL) -m long --durations=15 || test $$? -eq 5  # 5: none marked

# install with the interpreter PY into SMOKE_VENV and run the quick reproduction (CI: the oldest supported Python)
smoke:
	rm -rf $(SMOKE_VENV)
	$(PY) -m venv $(SMOKE_VENV)
	$(SMOKE_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(SMOKE_VENV)/bin/python -m pip install --quiet .
	$(SMOKE_VENV)/bin/rotorrub --version
	$(SMOKE_VENV)/bin/rotorrub reproduce --quick --quiet --out $(SMOKE_VENV)/out

bench-cli: setup
	$(BIN)/python benchmarks/bench_cli.py

# every benchmark; each rewrites its own table in benchmarks/RESULTS.md (machine, date, command)
bench: setup
	$(BIN)/python benchmarks/bench_integrator.py
	$(BIN)/python benchmarks/bench_lyapunov.py
	$(BIN)/python benchmarks/bench_sweep.py
	$(BIN)/python benchmarks/bench_compile.py
	$(BIN)/python benchmarks/bench_cold.py
	$(BIN)/python benchmarks/bench_reproduce.py --quick --repeats 3
	$(BIN)/python benchmarks/bench_reproduce.py --repeats 2
	$(BIN)/python benchmarks/bench_fresh.py
	$(BIN)/python benchmarks/bench_cli.py

clean:
	rm -rf $(VENV) $(SMOKE_VENV) $(OUT)
