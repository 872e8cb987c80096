# bcaco — set-up and everyday commands. Only Python 3.11, pip and make are needed; each target creates
# .venv when it is missing and installs what it needs into it.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
DEVSTAMP := $(VENV)/.installed-dev
BENCHSTAMP := $(VENV)/.installed-bench

.PHONY: demo test bench lint format clean

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

$(STAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e .
	touch $@

$(DEVSTAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e '.[dev]'
	touch $(STAMP) $@

$(BENCHSTAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e '.[dev,bench]'
	touch $(STAMP) $(DEVSTAMP) $@

## demo: plan with BC-ACO on the bundled classic 20x20 map, print the comparison, write out/demo/
demo: $(STAMP)
	$(PY) -m bcaco demo --out out/demo

## test: the whole test suite (unit, property, golden, contract)
test: $(DEVSTAMP)
	$(PY) -m pytest -q

## bench: speed benchmarks (planning time, visibility graph, cold CLI, python-pathfinding A*)
bench: $(BENCHSTAMP)
	$(PY) benchmarks/foundation.py
	$(PY) benchmarks/aco_planners.py
	$(PY) benchmarks/aco_planners.py --map g30_pso

lint: $(DEVSTAMP)
	$(VENV)/bin/ruff check src tests benchmarks
	$(VENV)/bin/ruff format --check src tests benchmarks

format: $(DEVSTAMP)
	$(VENV)/bin/ruff format src tests benchmarks

clean:
	rm -rf $(VENV) out build dist src/*.egg-info .pytest_cache .hypothesis
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
