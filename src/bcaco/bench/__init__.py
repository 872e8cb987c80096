"""Benchmarks that reproduce the paper: suites, a SQLite results store, a runner and a report.

After OMPL's benchmarking. What to run: :mod:`~bcaco.bench.suites` (the named suites and planner
configs), :mod:`~bcaco.bench.cases` (the problems and their sources: bundled maps, MovingAI ``.scen``
files; centre or corner mode), :mod:`~bcaco.bench.published` (what others published for them: the
paper's Table II, ANYA's and Polyanya's any-angle results) and :mod:`~bcaco.bench.selection` (what a
``bcaco bench`` command names, resolved into (case, config) pairs). :mod:`~bcaco.bench.runner` runs
(case, planner config, seed) triples and writes every run into the SQLite store
(:mod:`~bcaco.bench.store`: experiments, grids, maps, published, plannerConfigs, runs, progress, and the
claim queue concurrent benches share); :mod:`~bcaco.bench.report` only reads that database and writes
Table II, the figures and an HTML page (statistics in :mod:`~bcaco.bench.summary` and, against published
results, :mod:`~bcaco.bench.published_stats`; markdown and HTML in :mod:`~bcaco.bench.render`, figures in
:mod:`bcaco.viz.report_figures`); :mod:`~bcaco.bench.plannerarena` exports it for Planner Arena.

>>> from bcaco.bench import select, run_bench, write_report          # doctest: +SKIP
>>> run_bench(select(["paper"]), "results.sqlite", runs=50, jobs=2)  # doctest: +SKIP
>>> write_report("results.sqlite", "reports/paper")                  # doctest: +SKIP

Command line: ``bcaco bench SUITE|MAP... --db results.sqlite`` and ``bcaco report results.sqlite``.
"""

from .cases import Case
from .records import RunRecord
from .report import write_report
from .runner import ProgressBar, Task, run_bench, run_task
from .selection import select
from .store import Store
from .suites import SUITES, Config, Suite, get_suite
from .summary import improvement, load, summarize

__all__ = [
    "SUITES",
    "Case",
    "Config",
    "ProgressBar",
    "RunRecord",
    "Store",
    "Suite",
    "Task",
    "get_suite",
    "improvement",
    "load",
    "run_bench",
    "run_task",
    "select",
    "summarize",
    "write_report",
]
