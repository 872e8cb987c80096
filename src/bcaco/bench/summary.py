"""The report's statistics: one :class:`Row` of Table II per (map, planner config), read from a results
database (:func:`load`; nothing is run). Rendering is :mod:`.render`, figures :mod:`bcaco.viz.report_figures`.

Definitions (SPEC §4; where SPEC is silent the choice is stated here and in the table's notes):

* statistics of lengths (mean, variance, sd) are over the runs that found a path; the variance is the
  sample variance (``n − 1``, MATLAB's ``var``);
* the best run is the successful run with the shortest length, ties going to the lowest seed; its path
  gives "Nodes" and its stable iteration "Iterations (best run)";
* "Iterations (mean)" is the mean stable iteration over the successful runs;
* the stable iteration is the first whose best-so-far is within a relative 1e-9 of the run's final best
  (:func:`bcaco.planners.base.stable_point`; a rounding "improvement" is none);
* run time is the mean ``time_s`` (planning time of a whole run) over all runs; time to stable is the
  mean time to the stable iteration over the successful runs;
* the time limit is the one the runs were given (``bcaco bench --time-limit``, stored in each run's
  stats), with the number of runs it stopped;
* time to target (:data:`TARGETS`): per run, the elapsed time at which the best-so-far first came within
  1.05 / 1.02 / 1.01 × the reference (from the stored progress; a deterministic planner's whole run when
  its length is within); the median over the runs that got there, and how many did;
* Improvement = the mean over (best length, mean stable iteration, nodes, mean time to the stable
  iteration) of the relative reduction ``(aco − x) / aco`` against "aco" on the same map (the
  default-parameter "aco" config if present) — the paper's definition, whose run-time column is the
  "runtime required to reach stable iterations" (§V-B); the whole-run variant (mean ``time_s`` instead)
  is shown beside it; stochastic planners only (the references have no iterations);
* the reference of the ratio is the map's "exact" optimum under its rule and node set (in corner mode
  the Euclidean optimum), except for 8-neighbour planners on maps with a known 8-neighbour optimum
  (MovingAI ``.scen``, centre mode), which are scored against that, and for maps with a published
  reference (the ``anyangle`` suite: ANYA's any-angle optimum), which every planner is scored against;
  where "exact" did not fit in memory, any-angle planners are scored against the map's theta-star run
  (reference "theta-star");
* a run's query time is its ``time_s`` less the one-off map preprocessing it did (corner mode's
  ``stats["preprocess_s"]``: the first query of a map in a process builds its corner graph);
* a scenario file whose queries have a published reference (:func:`published_groups`) gets, per config,
  the mean and max ratio of its runs to that reference, the median query time, how many queries' best run
  equals each published length within a relative :data:`EQUAL_RTOL`, and how many paths pass the exact
  validator under the map's rule; beside them the median published times (another machine, another
  language);
* graded costs (a map with ``cost_weight > 0``): the runs minimised the cost, so the best run is
  the one of least cost, the table adds best and mean cost (shown only when some map has costs), and the
  ratios and the time to target are of costs, against "exact"'s cost optimum (reference "exact (cost)").
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..maps.grid import GridMap
from ..planners.base import PLANNERS
from .cases import parse_scen_source
from .records import grid_from_text
from .store import Store
from .suites import is_ablation_variant

#: The four Table II metrics the improvement averages, as :class:`Row` attributes (SPEC §4: run time is the
#: time to the stable iteration, the paper's "runtime required to reach stable iterations").
IMPROVEMENT_METRICS = ("best_length", "stable_mean", "nodes", "time_to_stable_mean_s")
#: The whole-run variant shown beside it (run time = the mean ``time_s`` of a whole run).
IMPROVEMENT_WHOLE_RUN_METRICS = ("best_length", "stable_mean", "nodes", "time_mean_s")
#: Factors of the reference for the time-to-target metric (SPEC §4).
TARGETS = (1.05, 1.02, 1.01)
#: Slack on "within f × reference": lengths are float sums.
_TARGET_RTOL = 1e-9
#: Relative tolerance of "equal to a published length" (the published lengths are doubles printed by
#: other programs).
EQUAL_RTOL = 1e-6


def improvement(values: Sequence[float], baseline: Sequence[float]) -> float:
    """SPEC §4's improvement: the mean relative reduction of each metric against the baseline (a fraction).

    ``values`` and ``baseline`` are (best length, stable iteration, nodes, run time). With the paper's own
    Table II rows, IACO on 20×20 gives ``improvement((34.3848, 32, 30, 2.94), (35.2132, 35, 30, 7.61))``
    = 0.1807.
    """
    if len(values) != len(baseline) or not values:
        raise ValueError("improvement needs the same metrics for the row and the baseline")
    terms = []
    for v, b in zip(values, baseline, strict=True):
        if b is None or v is None or not math.isfinite(b) or not math.isfinite(v) or b == 0:
            return math.nan
        terms.append((b - v) / b)
    return sum(terms) / len(terms)


@dataclass
class Row:
    """The Table II numbers of one (map, planner config)."""

    map_id: int
    map_name: str
    config_id: int
    label: str
    planner: str
    moves: str
    stochastic: bool
    params: dict
    ablation: bool
    runs: int
    successes: int
    best_length: float | None = None
    mean_length: float | None = None
    #: Graded costs (the map's ``cost_weight`` > 0): the least cost over the runs and the mean cost.
    best_cost: float | None = None
    mean_cost: float | None = None
    cost_weight: float = 0.0
    variance: float | None = None
    sd: float | None = None
    stable_mean: float | None = None
    stable_best: int | None = None
    nodes: int | None = None
    best_seed: int | None = None
    best_run_id: int | None = None
    time_mean_s: float | None = None
    time_sd_s: float | None = None
    time_to_stable_mean_s: float | None = None
    lost_ants_mean: float | None = None
    memory_bytes: int | None = None
    #: The time limits (seconds) the runs were given (``bcaco bench --time-limit``; empty: none), and how
    #: many runs it stopped.
    time_limits: tuple[float, ...] = ()
    stopped_by_limit: int = 0
    reference: float | None = None
    reference_kind: str = ""
    ratio_best: float | None = None
    ratio_mean: float | None = None
    improvement: float | None = None
    improvement_whole_run: float | None = None
    #: ``{factor: (median seconds or None, runs that got within factor × reference)}``.
    time_to_target: dict = field(default_factory=dict)
    stable_iterations: list = field(default_factory=list, repr=False)
    times_s: list = field(default_factory=list, repr=False)
    #: The map's node set: ``"centres"`` or ``"corners"``.
    vertices: str = "centres"
    #: Each run's query time (``time_s`` less its one-off preprocessing) and the most preprocessing a run
    #: did (corner mode's ``stats["preprocess_s"]``; None when none reported it).
    query_times_s: list = field(default_factory=list, repr=False)
    preprocess_max_s: float | None = None

    @property
    def success_rate(self) -> float:
        return self.successes / self.runs if self.runs else 0.0


@dataclass
class ReportData:
    """Everything the report needs, read from the database once."""

    db: Path
    experiments: list[dict]
    maps: list[dict]
    configs: list[dict]
    runs: list[dict]
    progress: dict[int, list]
    rows: list[Row]
    #: ``{map id: [published rows]}`` (:meth:`~bcaco.bench.queries.Queries.published`).
    published: dict[int, list[dict]] = field(default_factory=dict)
    #: ``{hash: (occupancy text, cost bytes)}`` (:meth:`~bcaco.bench.queries.Queries.grids`).
    grids: dict[str, tuple[str, bytes | None]] = field(default_factory=dict, repr=False)
    _grid_cache: dict = field(default_factory=dict, repr=False)
    _by_pair: dict | None = field(default=None, repr=False)
    _memo: dict = field(default_factory=dict, repr=False)

    def memo(self, key: str, compute: Callable[[], Any]) -> Any:
        """``compute()``, computed once per report (the markdown and the page share it)."""
        if key not in self._memo:
            self._memo[key] = compute()
        return self._memo[key]

    def map(self, map_id: int) -> dict:
        return next(m for m in self.maps if m["id"] == map_id)

    def runs_of(self, map_id: int, config_id: int) -> list[dict]:
        if self._by_pair is None:
            self._by_pair = {}
            for r in self.runs:
                self._by_pair.setdefault((r["map_id"], r["config_id"]), []).append(r)
        return self._by_pair.get((map_id, config_id), [])

    def title(self, m: Mapping[str, Any]) -> str:
        """The map's title in tables and figures (:func:`map_title`)."""
        return map_title(m)

    def is_scenario(self, m: Mapping[str, Any]) -> bool:
        """True for a map row that is one query of a MovingAI ``.scen`` benchmark."""
        return parse_scen_source(m["source"]) is not None

    def buckets(self) -> dict[str, dict[str, dict[int, dict]]]:
        """Scenario benchmarks by ``.scen`` file, config label and bucket: ``{"runs", "solved",
        "ratios"}`` (each successful run's length / its row's reference)."""
        out: dict[str, dict[str, dict[int, dict]]] = {}
        maps = {m["id"]: m for m in self.maps}
        for row in self.rows:
            parsed = parse_scen_source(maps[row.map_id]["source"])
            if parsed is None:
                continue
            scen, _index, bucket = parsed
            cell = out.setdefault(Path(scen).name, {}).setdefault(row.label, {})
            b = cell.setdefault(bucket, {"runs": 0, "solved": 0, "ratios": []})
            for r in self.runs_of(row.map_id, row.config_id):
                b["runs"] += 1
                if r["status"] == "ok" and r["length"] is not None:
                    b["solved"] += 1
                    if row.reference:
                        b["ratios"].append(_objective(r, row.cost_weight) / row.reference)
        for by_label in out.values():
            for label in by_label:
                by_label[label] = dict(sorted(by_label[label].items()))
        return out

    def grid(self, m: Mapping[str, Any]) -> GridMap:
        """The map's occupancy grid (with its cell costs), as stored (parsed once per grid and name)."""
        key = (m["hash"], m["name"])
        g = self._grid_cache.get(key)
        if g is None:
            text, cost = (m["occupancy"], m.get("cost")) if "occupancy" in m else self.grids[m["hash"]]
            g = self._grid_cache[key] = grid_from_text(text, m["name"], cost)
        return g

    @property
    def uses_costs(self) -> bool:
        """True when some map was planned with graded costs (the table then shows costs)."""
        return any(m.get("cost_weight") for m in self.maps)


def map_title(m: Mapping[str, Any]) -> str:
    w = m.get("cost_weight") or 0.0
    marks = (["corners"] if m.get("vertices") == "corners" else []) + ([f"costs, w = {w:g}"] if w else [])
    extra = f" ({', '.join(marks)})" if marks else ""
    return f"{m['name']} {m['width']}×{m['height']}{extra}"  # W×H, as every size bcaco prints


def _objective(run: Mapping[str, Any], cost_weight: float) -> float:
    """What a run minimised: its cost with graded costs, else its length."""
    if cost_weight and run.get("cost") is not None:
        return float(run["cost"])
    return float(run["length"])


def _mean(xs: Sequence[float]) -> float | None:
    return sum(xs) / len(xs) if xs else None


def _sample_var(xs: Sequence[float]) -> float | None:
    n = len(xs)
    if n == 0:
        return None
    if n == 1:
        return 0.0
    m = sum(xs) / n
    return sum((x - m) ** 2 for x in xs) / (n - 1)


def _baseline(rows: list[Row], defaults: Mapping[str, Any]) -> Row | None:
    acos = [r for r in rows if r.planner == "aco"]
    if not acos:
        return None
    for r in acos:
        if r.params == defaults:
            return r
    return min(acos, key=lambda r: r.config_id)


def first_time_within(progress: Sequence, target: float) -> float | None:
    """The elapsed seconds of the first progress entry ``(iteration, best, elapsed)`` with best ≤ target."""
    bound = target * (1.0 + _TARGET_RTOL)
    for _it, best, elapsed in progress:
        if best is not None and elapsed is not None and best <= bound:
            return float(elapsed)
    return None


def time_to_target(
    runs: Sequence[Mapping[str, Any]], progress: Mapping[int, Sequence], reference: float, cost_weight=0.0
):
    """:data:`TARGETS` → (median time over the runs that reached ``factor × reference``, how many did);
    progress holds the objective (the cost, with ``cost_weight``)."""
    out = {}
    for f in TARGETS:
        times = []
        for r in runs:
            ok = r["status"] == "ok" and r["length"] is not None
            steps = progress.get(r["id"]) or ([(1, _objective(r, cost_weight), r["time_s"])] if ok else [])
            t = first_time_within(steps, f * reference)
            if t is not None:
                times.append(t)
        out[f] = (statistics.median(times) if times else None, len(times))
    return out


def summarize(store: Store) -> list[Row]:
    """One :class:`Row` per (map, config) present in the runs table, in map order, main configs first."""
    return load(store).rows


def query_time(run: Mapping[str, Any]) -> float | None:
    """A run's ``time_s`` less the one-off map preprocessing it did (``stats["preprocess_s"]``)."""
    if run["time_s"] is None:
        return None
    pre = (run.get("stats") or {}).get("preprocess_s") or 0.0
    return max(0.0, float(run["time_s"]) - float(pre))


def load(store: Store) -> ReportData:
    maps = store.maps()
    configs = {c["id"]: c for c in store.configs()}
    runs = store.runs()
    progress = store.progress()
    published = store.published()
    by_pair: dict[tuple[int, int], list[dict]] = {}
    for r in runs:
        by_pair.setdefault((r["map_id"], r["config_id"]), []).append(r)
    rows: list[Row] = []
    for m in maps:
        map_rows = []
        for cid in sorted({c for (mid, c) in by_pair if mid == m["id"]}):
            c = configs[cid]
            rs = by_pair[(m["id"], cid)]
            ok = [r for r in rs if r["status"] == "ok" and r["length"] is not None]
            row = Row(
                map_id=m["id"],
                map_name=m["name"],
                config_id=cid,
                label=c["label"],
                planner=c["planner"],
                moves=c["moves"] or "",
                stochastic=bool(c["stochastic"]),
                params=c["params"],
                ablation=is_ablation_variant(c["planner"], c["params"]),
                runs=len(rs),
                successes=len(ok),
                cost_weight=float(m.get("cost_weight") or 0.0),
                vertices=m.get("vertices") or "centres",
            )
            lengths = [r["length"] for r in ok]
            w = row.cost_weight
            if ok:
                best = min(ok, key=lambda r: (_objective(r, w), r["seed"]))
                if w:
                    costs = [_objective(r, w) for r in ok]
                    row.best_cost, row.mean_cost = min(costs), _mean(costs)
                row.best_length = best["length"]
                row.best_seed = best["seed"]
                row.best_run_id = best["id"]
                row.nodes = best["nodes"]
                row.stable_best = best["stable_iteration"]
                row.mean_length = _mean(lengths)
                row.variance = _sample_var(lengths)
                row.sd = math.sqrt(row.variance) if row.variance is not None else None
                row.stable_iterations = [r["stable_iteration"] for r in ok]
                row.stable_mean = _mean(row.stable_iterations)
                row.time_to_stable_mean_s = _mean([r["time_to_stable_s"] for r in ok])
            row.times_s = [r["time_s"] for r in rs if r["time_s"] is not None]
            row.query_times_s = [t for t in map(query_time, rs) if t is not None]
            pre = [
                float(x["preprocess_s"])
                for x in (r.get("stats") or {} for r in rs)
                if x.get("preprocess_s") is not None
            ]
            row.preprocess_max_s = max(pre) if pre else None
            row.time_mean_s = _mean(row.times_s)
            tv = _sample_var(row.times_s)
            row.time_sd_s = math.sqrt(tv) if tv is not None else None
            lost = [r["lost_ants"] for r in rs if r["lost_ants"] is not None]
            row.lost_ants_mean = _mean(lost)
            mem = [r["memory_bytes"] for r in rs if r["memory_bytes"] is not None]
            row.memory_bytes = max(mem) if mem else None
            stats = [r.get("stats") or {} for r in rs]
            row.time_limits = tuple(sorted({float(x["time_limit"]) for x in stats if x.get("time_limit")}))
            row.stopped_by_limit = sum(1 for x in stats if x.get("stopped") == "time_limit")
            ref = next((p for p in published.get(m["id"], ()) if p["reference"]), None)
            if w:
                if m.get("exact_cost") is not None:
                    row.reference, row.reference_kind = m["exact_cost"], "exact (cost)"
            elif ref is not None and ref["length"] is not None:
                row.reference, row.reference_kind = ref["length"], f"{ref['method']} (published)"
            elif m["optimum"] is not None and row.moves == "8-neighbour" and row.vertices == "centres":
                row.reference, row.reference_kind = m["optimum"], "8-neighbour optimum (.scen)"
            elif m["exact_length"] is not None:
                row.reference, row.reference_kind = m["exact_length"], "exact"
            map_rows.append(row)
        theta = next((r for r in map_rows if r.planner == "theta-star" and r.best_length is not None), None)
        for row in map_rows:
            if row.reference is None and theta is not None and row.moves != "8-neighbour":
                theta_best = theta.best_cost if row.cost_weight else theta.best_length
                row.reference, row.reference_kind = theta_best, "theta-star"
            if row.reference:
                pair_runs = by_pair[(m["id"], row.config_id)]
                row.time_to_target = time_to_target(pair_runs, progress, row.reference, row.cost_weight)
                least, mean = (
                    (row.best_cost, row.mean_cost) if row.cost_weight else (row.best_length, row.mean_length)
                )
                if least is not None and mean is not None:
                    row.ratio_best = least / row.reference
                    row.ratio_mean = mean / row.reference
        aco_defaults = PLANNERS["aco"].Params().to_dict() if "aco" in PLANNERS else {}
        base = _baseline(map_rows, aco_defaults)
        for row in map_rows:
            if base is None or not row.stochastic or row is base or row.best_length is None:
                continue
            for attr, metrics in (
                ("improvement", IMPROVEMENT_METRICS),
                ("improvement_whole_run", IMPROVEMENT_WHOLE_RUN_METRICS),
            ):
                imp = improvement([getattr(row, k) for k in metrics], [getattr(base, k) for k in metrics])
                setattr(row, attr, None if math.isnan(imp) else imp)
        map_rows.sort(key=lambda r: (r.ablation, r.config_id))
        rows += map_rows
    return ReportData(
        db=store.path,
        experiments=store.experiments(),
        maps=maps,
        configs=list(configs.values()),
        runs=runs,
        progress=progress,
        rows=rows,
        published=published,
        grids=store.grids(),
    )
