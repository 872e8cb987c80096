"""The report's statistics against what others published (read from a :class:`~.summary.ReportData`).

* :func:`published_groups`: scenario benchmarks whose queries carry a published reference (the
  ``anyangle`` suite: ANYA's any-angle optimum, with Polyanya's length beside it), one
  :class:`PublishedGroup` per ``.scen`` file: per planner config the mean and max ratio of its runs to
  the reference, its median query time (``time_s`` less the one-off preprocessing,
  :func:`~.summary.query_time`), its most preprocessing, how many queries' shortest run equals each
  published length within a relative :data:`~.summary.EQUAL_RTOL`, and how many of its paths pass the
  exact validator (:func:`bcaco.geometry.validate_points`) under the map's rule; and the median of each
  method's published times over the file's queries (their machine, their language).
* :func:`paper_comparisons`: maps (not scenario queries) with published figures that are not a
  reference (the paper suite's corner-mode problems: the paper's BC-ACO and TDI-MSACO lengths), with our
  rows on them and the centre-mode "exact" row of the same map.
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..geometry.points import FP_ONE, MAX_SIDE
from .cases import parse_scen_source
from .summary import EQUAL_RTOL, ReportData, Row, query_time


@dataclass
class PublishedConfig:
    """One planner config's runs on the queries of a :class:`PublishedGroup`."""

    label: str
    planner: str
    queries: int = 0
    runs: int = 0
    solved: int = 0
    ratio_mean: float | None = None
    ratio_max: float | None = None
    query_median_s: float | None = None
    preprocess_max_s: float | None = None
    #: ``{method: queries whose shortest run equals its published length within EQUAL_RTOL}``.
    equal: dict[str, int] = field(default_factory=dict)
    #: Runs with a path, and how many of those paths the exact validator passes.
    checked: int = 0
    valid: int = 0


@dataclass
class PublishedGroup:
    """The queries of one ``.scen`` file scored against a published reference."""

    scen: str
    reference: str
    #: The published methods (reference first) and the median of their published times (seconds).
    methods: list[str]
    published_median_s: dict[str, float | None]
    queries: int
    configs: list[PublishedConfig]


def _valid(occ: np.ndarray, points: Any, rule: str) -> bool:
    """Whether the polyline passes the exact validator under ``rule`` (:func:`bcaco.validate_points`;
    a path of two or more points decided by its kernel on the points in fixed point at once)."""
    # numba kernel modules, loaded with the first check (a report without published references never
    # needs them)
    from ..geometry import corners, validation  # here: numba kernels, see above

    p = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(p) < 2:
        return validation.validate_points(occ, p, rule) is None
    fixed = np.rint(np.clip(p, -1.5, MAX_SIDE + 1.5) * FP_ONE).astype(np.int64)  # = points.to_fixed
    code = corners.GPPC if rule == "gppc" else corners.TOUCH
    return int(corners.path_check(occ, fixed[:, 0].copy(), fixed[:, 1].copy(), code)[0]) < 0


def published_groups(data: ReportData) -> list[PublishedGroup]:
    """One :class:`PublishedGroup` per scenario file whose queries have a published reference (computed
    once per :class:`~.summary.ReportData`)."""
    return data.memo("published_groups", lambda: _published_groups(data))


def _published_groups(data: ReportData) -> list[PublishedGroup]:
    rows_of: dict[int, list[Row]] = {}
    for row in data.rows:
        rows_of.setdefault(row.map_id, []).append(row)
    by_scen: dict[str, list[dict]] = {}
    for m in data.maps:
        parsed = parse_scen_source(m["source"])
        if parsed is not None and any(p["reference"] for p in data.published.get(m["id"], ())):
            by_scen.setdefault(Path(parsed[0]).name, []).append(m)
    out = []
    for scen, maps in by_scen.items():
        methods = list(dict.fromkeys(p["method"] for m in maps for p in data.published.get(m["id"], ())))
        reference = next(p["method"] for p in data.published[maps[0]["id"]] if p["reference"])
        times: dict[str, float | None] = {}
        for method in methods:
            ts = [p["time_s"] for m in maps for p in data.published.get(m["id"], ()) if p["method"] == method]
            ts = [t for t in ts if t is not None]
            times[method] = statistics.median(ts) if ts else None
        configs: dict[int, PublishedConfig] = {}
        samples: dict[int, tuple[list[float], list[float], list[float]]] = {}
        for m in maps:
            pub = {p["method"]: p["length"] for p in data.published.get(m["id"], ())}
            occ = np.asarray(data.grid(m).occupancy, dtype=bool)
            for row in rows_of.get(m["id"], []):
                _add(data, m, occ, row, pub, reference, configs, samples)
        for cid, pc in configs.items():
            ratios, qtimes, pre = samples[cid]
            pc.ratio_mean = sum(ratios) / len(ratios) if ratios else None
            pc.ratio_max = max(ratios) if ratios else None
            pc.query_median_s = statistics.median(qtimes) if qtimes else None
            pc.preprocess_max_s = max(pre) if pre else None
        ordered = [configs[c] for c in sorted(configs)]
        out.append(PublishedGroup(scen, reference, methods, times, len(maps), ordered))
    return out


def _add(
    data: ReportData,
    m: dict,
    occ: np.ndarray,
    row: Row,
    pub: dict[str, float | None],
    reference: str,
    configs: dict[int, PublishedConfig],
    samples: dict[int, tuple[list[float], list[float], list[float]]],
) -> None:
    """Add the runs of ``row`` (one query) to its config's :class:`PublishedConfig`."""
    pc = configs.setdefault(row.config_id, PublishedConfig(row.label, row.planner))
    ratios, qtimes, pre = samples.setdefault(row.config_id, ([], [], []))
    runs = data.runs_of(m["id"], row.config_id)
    pc.queries += 1
    pc.runs += len(runs)
    ok = [r for r in runs if r["status"] == "ok" and r["length"] is not None]
    pc.solved += bool(ok)
    ref = pub.get(reference)
    for r in runs:
        t = query_time(r)
        if t is not None:
            qtimes.append(t)
        if (r.get("stats") or {}).get("preprocess_s") is not None:
            pre.append(float(r["stats"]["preprocess_s"]))
    for r in ok:
        if ref:
            ratios.append(float(r["length"]) / ref)
        points = r.get("points") or [(c + 0.5, rr + 0.5) for rr, c in r["path"]]
        pc.checked += 1
        pc.valid += _valid(occ, points, m["rule"])
    if ok:
        best = min(float(r["length"]) for r in ok)
        for method, length in pub.items():
            hit = length is not None and abs(best - length) <= EQUAL_RTOL * abs(length)
            pc.equal[method] = pc.equal.get(method, 0) + hit


@dataclass
class PaperComparison:
    """A map with published figures beside ours: its rows, the centre-mode "exact" row of the same map
    (None when not run) and the published figures."""

    map: dict
    rows: list[Row]
    centre_exact: Row | None
    figures: list[dict]


def paper_comparisons(data: ReportData) -> list[PaperComparison]:
    """Every map (not a scenario query) with published figures that are no reference."""
    out = []
    for m in data.maps:
        figures = [p for p in data.published.get(m["id"], ()) if not p["reference"]]
        if not figures or data.is_scenario(m):
            continue
        rows = [r for r in data.rows if r.map_id == m["id"] and not r.ablation]
        same = ("name", "hash", "rule", "start_row", "start_col", "goal_row", "goal_col")
        twins = [
            x["id"]
            for x in data.maps
            if x.get("vertices", "centres") == "centres" and not x.get("cost_weight")
            and all(x[k] == m[k] for k in same)
        ]  # fmt: skip
        exact = next((r for r in data.rows if r.map_id in twins and r.planner == "exact"), None)
        out.append(PaperComparison(m, rows, exact, figures))
    return out
