"""Benchmarks that reproduce the paper (issue 5): suites, a SQLite results store, a runner and a report.

After OMPL's benchmarking: :mod:`~bcaco.bench.runner` runs (case, planner config, seed) triples and
writes every run into the SQLite store (:mod:`~bcaco.bench.store`: experiments, maps, plannerConfigs,
runs, progress); :mod:`~bcaco.bench.report` only reads that database and writes Table II, the figures
and an HTML page (statistics in :mod:`~bcaco.bench.summary`, markdown and HTML in
:mod:`~bcaco.bench.render`, figures in :mod:`bcaco.viz.report_figures`). Suites are in
:mod:`~bcaco.bench.suites`.

>>> from bcaco.bench import select, run_bench, write_report          # doctest: +SKIP
>>> run_bench(select(["paper"]), "results.sqlite", runs=50, jobs=2)  # doctest: +SKIP
>>> write_report("results.sqlite", "reports/paper")                  # doctest: +SKIP

Command line: ``bcaco bench SUITE|MAP... --db results.sqlite`` and ``bcaco report results.sqlite``.
"""

from .records import RunRecord
from .report import write_report
from .runner import ProgressBar, Task, run_bench, run_task
from .store import Store
from .suites import SUITES, Case, Config, Suite, get_suite, select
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
