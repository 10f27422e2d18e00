# Fresh machine: `make run` sets up .venv and runs the main job; `make test` sets up and runs the tests.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
OUT ?= out

.PHONY: setup run test bench clean

$(BIN)/rotorrub: pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(BIN)/rotorrub

setup: $(BIN)/rotorrub

run: setup
	$(BIN)/rotorrub reproduce --out $(OUT)

test: setup
	$(BIN)/python -m pytest -q

bench: setup
	$(BIN)/python benchmarks/bench_integrator.py
	$(BIN)/python benchmarks/bench_lyapunov.py
	$(BIN)/python benchmarks/bench_sweep.py
	$(BIN)/python benchmarks/bench_reproduce.py

clean:
	rm -rf $(VENV) $(OUT)
