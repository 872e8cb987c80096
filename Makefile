# bcaco — set-up and everyday commands. Only Python 3.11, pip and make are needed; each target creates
# .venv when it is missing and installs what it needs into it.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
DEVSTAMP := $(VENV)/.installed-dev
BENCHSTAMP := $(VENV)/.installed-bench
ROSSTAMP := $(VENV)/.installed-ros

.PHONY: demo test ros-extras bench bench-anyangle bench-movingai reproduce docs docs-media lint format clean

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

$(STAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e .
	touch $@

$(DEVSTAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e '.[dev]'
	touch $(STAMP) $@

# The ROS 2 extras for the tests, best-effort: bcaco[bags] (rosbags) and bcaco[ros] (rclpy + message wheels)
# install separately; where one cannot be installed or rclpy does not import, a warning says so, the rest
# stays installed, those tests skip with the reason, and the next run tries again (no stamp).
$(ROSSTAMP): pyproject.toml | $(DEVSTAMP)
	@ok=1; \
	$(PY) -m pip install --quiet -e '.[dev,bags]' || { ok=0; \
		echo "warning: could not install bcaco[bags] (rosbags); the bag tests will skip" >&2; }; \
	$(PY) -m pip install --quiet -e '.[dev,ros]' || { ok=0; \
		echo "warning: could not install bcaco[ros] (ros-rclpy wheels); the ROS node tests will skip" >&2; }; \
	$(PY) -c 'import rclpy, nav_msgs.msg, geometry_msgs.msg, std_msgs.msg, visualization_msgs.msg' 2>/dev/null || { ok=0; \
		echo "warning: rclpy or the ROS message packages do not import; the ROS node tests will skip" >&2; }; \
	if [ $$ok = 1 ]; then touch $@; fi

## ros-extras: install the ROS 2 extras (bags, ros) into .venv for the tests, best-effort (make test does it)
ros-extras: $(ROSSTAMP)

# extremitypathfinder pins numpy<2 in every release (it runs on numpy 2): installed without its pins,
# best-effort, so that benchmarks/peers_continuous.py can time it (it skips a library that is absent).
$(BENCHSTAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e '.[dev,bench]'
	$(PY) -m pip install --quiet --no-deps extremitypathfinder 'networkx>=3,<4' || \
		echo "warning: could not install extremitypathfinder; peers_continuous.py will skip it" >&2
	touch $(STAMP) $(DEVSTAMP) $@

## demo: plan with BC-ACO on the bundled classic 20x20 map, print the comparison, write out/demo/
demo: $(STAMP)
	$(PY) -m bcaco demo --out out/demo

## test: lint first, then the whole test suite (unit, property, golden, contract, ROS 2 node and bags) in two
## pytest-xdist workers, after filling numba's kernel cache in two processes (tests/prewarm.py)
test: lint $(DEVSTAMP) $(ROSSTAMP)
	$(PY) -m tests.prewarm
	$(PY) -m pytest -q -n 2 --dist loadgroup

## bench: speed benchmarks (planning time, visibility graph, cold CLI, python-pathfinding A*, OMPL, scaling),
## corner mode (all 800 any-angle queries against the published optima, the lattice searches, the continuous
## peers) and how promptly a run stops
bench: $(BENCHSTAMP)
	$(PY) benchmarks/foundation.py
	$(PY) benchmarks/scanfloor.py
	$(PY) benchmarks/aco_planners.py
	$(PY) benchmarks/aco_planners.py --map g30_pso
	$(PY) benchmarks/peers.py
	$(PY) benchmarks/scaling.py
	$(PY) benchmarks/anyangle.py --growth
	$(PY) benchmarks/corner_searches.py
	$(PY) benchmarks/peers_continuous.py
	$(PY) benchmarks/stopping.py

## reproduce: the paper's Table II and Figs. 3, 6-8, 13 (paper + ablation suites, 50 runs) into reports/paper/
## (resumes: runs already in reports/paper/results.sqlite are kept; delete it to start afresh)
reproduce: $(STAMP)
	mkdir -p reports/paper
	$(PY) -m bcaco bench paper ablation --runs 50 --jobs 2 --db reports/paper/results.sqlite
	$(PY) -m bcaco report reports/paper/results.sqlite --out reports/paper

## bench-anyangle: the anyangle suite (all 800 queries of the MovingAI any-angle maps in corner mode, gppc;
## exact, theta-star, astar and bc-aco against the published ANYA optima), report into reports/anyangle/
bench-anyangle: $(STAMP)
	mkdir -p reports/anyangle
	$(PY) -m bcaco bench anyangle --jobs 2 --db reports/anyangle/results.sqlite
	$(PY) -m bcaco report reports/anyangle/results.sqlite --out reports/anyangle

## bench-movingai: whole-scenario benchmarks: movingai-full (2 queries per bucket of the 32x32
## maps, 5 seeds) and movingai-large (5 queries on each 512x512 any-angle map, 1 seed: bc-aco takes
## seconds to a minute a query there), report into reports/movingai/
bench-movingai: $(STAMP)
	mkdir -p reports/movingai
	$(PY) -m bcaco bench movingai-full --runs 5 --jobs 2 --db reports/movingai/results.sqlite
	$(PY) -m bcaco bench movingai-large --runs 1 --jobs 2 --db reports/movingai/results.sqlite
	$(PY) -m bcaco report reports/movingai/results.sqlite --out reports/movingai

## docs: the documentation site (Sphinx, MyST pages, the API from the docstrings, the notebook run) into
## docs/_build/html, offline; warnings are errors
docs: $(DEVSTAMP)
	rm -rf docs/_build
	$(PY) -m sphinx -b html -W --keep-going -q docs docs/_build/html
	@echo "open docs/_build/html/index.html"

## docs-media: the README's animations (docs/*.gif): BC-ACO's colony and Theta*'s expansions on the 20x20 map
docs-media: $(STAMP)
	mkdir -p docs
	$(PY) -m bcaco plan literature:g20_classic --start 0,0 --goal 19,19 --collision touch --seed 1 \
		--animate docs/bcaco_g20.gif
	$(PY) -m bcaco plan literature:g20_classic --start 0,0 --goal 19,19 --collision touch --planner theta-star \
		--animate docs/theta_star_g20.gif

## lint: ruff check, ruff format --check and mypy (configured in pyproject.toml: src/bcaco, zero errors)
lint: $(DEVSTAMP)
	$(VENV)/bin/ruff check src tests benchmarks
	$(VENV)/bin/ruff format --check src tests benchmarks
	$(VENV)/bin/mypy

format: $(DEVSTAMP)
	$(VENV)/bin/ruff format src tests benchmarks

clean:
	rm -rf $(VENV) out build dist docs/_build src/*.egg-info .pytest_cache .hypothesis .mypy_cache
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
