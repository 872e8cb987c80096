"""Named, versioned benchmark suites: which problems (map, start, goal, rule) and which planner configs.

A :class:`Case` is one problem; a :class:`Config` is a planner with the parameters set explicitly (all
others at their defaults); a :class:`Suite` is a named, versioned list of both. Every (case, config) pair
is run with seeds ``0..runs-1``.

Suites (bump ``version`` whenever the cases or configs of a suite change, so that stored results say
what they were produced by):

``paper`` (v3; v2 = BC-ACO with walkback and backtracking, v3 = with row relaxation, issue 11)
    The paper's setting (§V, Table II): the classic 20×20 literature map ``g20_classic`` (0,0)→(19,19),
    the 30×30 ``g30_pso`` with its source's start/goal (29,0)→(0,29), and the U-trap of Fig. 2
    (:func:`bcaco.maps.synthetic.u_trap`); all ``collision="touch"``; planners aco, iaco, tdi-msaco
    (step 3 and 2), bc-aco (boost estimate and index), astar, theta-star and exact.
``ablation`` (v3)
    The same three problems; bc-aco with each switch off (adaptive_step, bidirectional, adaptive_ants,
    walkback, relax), bidirectional off also without walkback and relaxation (the one-way ablation of v1),
    the one-way reading itself (walkback and relaxation off, no backtracking), and adaptive vs conventional
    ant count for both boost readings (Fig. 3).
``movingai`` (v2)
    A modest sample of MovingAI queries from ``../shared/data/movingai/`` (the four 32×32 MAPF maps, the
    first ``even-1`` query of buckets 4 and 8 of each), ``collision="strict"`` (the ``.scen`` optima are
    8-neighbour without corner cutting), the paper's planners. 8-neighbour planners are scored against
    the ``.scen`` optimum, the others against "exact". The folder is found through ``$BCACO_MOVINGAI``,
    or as ``shared/data/movingai`` next to the project or the working directory.

``movingai-full`` (v2)
    Whole-scenario sampling (issue 11): ``--per-bucket 2`` queries per bucket (seeded choice) of the
    ``even-1`` scenario of each 32×32 MAPF map, strict rule, the paper's planners.
``paper-costs`` (v1, issue 16)
    The ``paper`` problems with graded costs: each map given 0.1 m cells and Nav2's inflation
    (:func:`bcaco.maps.inflation_costs`: inflation radius 0.55 m, cost scaling 10/m, inscribed radius 0),
    cost weight 3; the paper's planners, scored by cost against "exact"'s cost optimum.
``movingai-large`` (v2)
    5 queries spread over the buckets of each 512×512 any-angle map (``maze512-2-5``,
    ``random512-20-0``), strict rule; bc-aco, astar and theta-star (``exact`` does not fit in memory, so
    any-angle planners are scored against theta-star). ``make bench-movingai`` runs both.

Any other name is taken as a MovingAI ``.scen`` file (:func:`scen_cases`: every query, or ``per_bucket``
sampled ones), a folder of ``.scen`` files, a map file or a folder of map files (:func:`user_cases`).
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal, overload

import numpy as np

from ..api import make_problem
from ..errors import InputError
from ..maps.bundled import literature, literature_info
from ..maps.costs import (
    DEFAULT_COST_WEIGHT,
    NAV2_COST_SCALING_FACTOR,
    NAV2_INFLATION_RADIUS,
    combine_costs,
    inflation_costs,
)
from ..maps.grid import Cell, GridMap
from ..maps.readers import read_movingai_map, read_scen
from ..maps.registry import READERS, load_map
from ..maps.synthetic import u_trap, u_trap_endpoints
from ..planners.base import get_planner

#: Default number of seeded runs per (case, config), as in the paper.
DEFAULT_RUNS = 50


@dataclass(frozen=True)
class Case:
    """One problem: a map with start, goal and collision rule (and, for MovingAI, the known optimum)."""

    name: str
    grid: GridMap = field(repr=False, compare=False)
    start: Cell
    goal: Cell
    collision: str
    #: Where the map came from (``literature:g20_classic``, ``synthetic:u_trap``, a file path, ...).
    source: str = ""
    #: A known 8-neighbour optimum under ``collision`` (MovingAI ``.scen``): scores 8-neighbour planners.
    optimum: float | None = None
    #: The weight ``w`` of the map's cell costs (issue 16): runs minimise ``∫ (1 + w·cost) ds``.
    cost_weight: float = 0.0

    def with_collision(self, collision: str) -> Case:
        return Case(
            self.name, self.grid, self.start, self.goal, collision, self.source, None, self.cost_weight
        )


@dataclass(frozen=True)
class Config:
    """A planner with some parameters set (``params`` holds only those, as sorted ``(name, value)`` pairs)."""

    planner: str
    params: tuple[tuple[str, Any], ...] = ()

    @classmethod
    def make(cls, planner: str, params: Mapping[str, Any] | None = None) -> Config:
        """Validate ``params`` against the planner (unknown names raise) and normalise their values.

        Parameters given at their default value are dropped, so equal configs compare (and label) equal.
        """
        pcls = get_planner(planner)
        given = dict(params or {})
        full = pcls.Params.from_mapping(given).to_dict()
        default = pcls.Params().to_dict()
        return cls(pcls.name, tuple(sorted((k, full[k]) for k in given if full[k] != default[k])))

    @classmethod
    def parse(cls, spec: str) -> Config:
        """``NAME[:KEY=VALUE[:KEY=VALUE...]]``, e.g. ``bc-aco:boost=index`` or ``tdi-msaco:step=2``."""
        text = spec.strip()
        if not text:
            raise InputError("empty planner spec; expected NAME[:KEY=VALUE...], e.g. bc-aco:boost=index")
        name, *items = text.split(":")
        params: dict[str, str] = {}
        for item in items:
            key, sep, value = item.partition("=")
            if not sep or not key.strip():
                raise InputError(f"planner spec {spec!r}: expected KEY=VALUE after ':', got {item!r}")
            params[key.strip()] = value.strip()
        return cls.make(name.strip(), params)

    def full_params(self) -> dict[str, Any]:
        """Every parameter of the planner, defaults filled in (the identity of the config in the store)."""
        return get_planner(self.planner).Params.from_mapping(dict(self.params)).to_dict()

    def with_overrides(self, overrides: Mapping[str, Any]) -> Config:
        """A copy with ``overrides`` applied where the planner has those parameters (others ignored)."""
        names = {s.name for s in get_planner(self.planner).Params.specs()}
        merged = dict(self.params)
        merged.update({k: v for k, v in overrides.items() if k in names})
        return Config.make(self.planner, merged)

    @property
    def label(self) -> str:
        """``planner k=v ...`` with booleans as on/off, e.g. ``bc-aco adaptive_ants=off``."""
        parts = [self.planner]
        for k, v in self.params:
            if isinstance(v, bool):
                v = "on" if v else "off"
            parts.append(f"{k}={v}")
        return " ".join(parts)

    @property
    def spec(self) -> str:
        """The ``--planners`` form of this config (round-trips through :meth:`parse`)."""
        items = [f"{k}={'true' if v is True else 'false' if v is False else v}" for k, v in self.params]
        return ":".join([self.planner, *items])


@dataclass(frozen=True)
class Suite:
    name: str
    version: str
    description: str
    cases: tuple[Case, ...]
    configs: tuple[Config, ...]


# --------------------------------------------------------------------------------------------------
# the planner sets
# --------------------------------------------------------------------------------------------------


def paper_configs() -> tuple[Config, ...]:
    """The paper's comparison (Table II) plus both BC-ACO boost readings and the deterministic references."""
    return (
        Config.make("aco"),
        Config.make("iaco"),
        Config.make("tdi-msaco"),
        Config.make("tdi-msaco", {"step": 2}),
        Config.make("bc-aco"),
        Config.make("bc-aco", {"boost": "index"}),
        Config.make("astar"),
        Config.make("theta-star"),
        Config.make("exact"),
    )


#: The BC-ACO switches an ablation turns off one at a time (SPEC §2).
ABLATION_SWITCHES = ("adaptive_step", "bidirectional", "adaptive_ants", "walkback", "relax")


def ablation_configs() -> tuple[Config, ...]:
    """BC-ACO with each switch off (bidirectional also without walkback, and the one-way reading of before
    issue 11), and adaptive vs conventional ant count for both boost readings."""
    out = [Config.make("bc-aco")]
    out += [Config.make("bc-aco", {s: False}) for s in ABLATION_SWITCHES]
    out += [
        Config.make("bc-aco", {"bidirectional": False, "walkback": False, "relax": False}),
        Config.make("bc-aco", {"walkback": False, "backtrack": "none", "relax": False}),
    ]
    out += [
        Config.make("bc-aco", {"boost": "index"}),
        Config.make("bc-aco", {"boost": "index", "adaptive_ants": False}),
    ]
    return tuple(out)


def is_ablation_variant(planner: str, params: Mapping[str, Any]) -> bool:
    """True for a bc-aco config with one of the ablation switches off or without backtracking (shown apart
    from Table II)."""
    if planner != "bc-aco":
        return False
    return any(params.get(s) is False for s in ABLATION_SWITCHES) or params.get("backtrack") == "none"


def movingai_large_configs() -> tuple[Config, ...]:
    """The planners that fit a 512×512 map: bc-aco (lazy, radius-bounded candidates) and the searches."""
    return (Config.make("bc-aco"), Config.make("astar"), Config.make("theta-star"))


# --------------------------------------------------------------------------------------------------
# the problems
# --------------------------------------------------------------------------------------------------


def literature_case(name: str, collision: str | None = None) -> Case:
    info = literature_info(name)
    return Case(
        info.name,
        literature(info.name),
        info.start,
        info.goal,
        collision or info.collision,
        f"literature:{info.name}",
    )


def u_trap_case(collision: str = "touch") -> Case:
    grid = u_trap()
    start, goal = u_trap_endpoints()
    return Case(grid.name, grid, start, goal, collision, "synthetic:u_trap")


def paper_cases() -> tuple[Case, ...]:
    return (
        literature_case("g20_classic", "touch"),
        literature_case("g30_pso", "touch"),
        u_trap_case("touch"),
    )


#: The nominal cell size (m) and the Nav2 inflation ``(inscribed, radius, scaling)`` of ``paper-costs``.
PAPER_COSTS_CELL_M = 0.1
PAPER_COSTS_INFLATION = (0.0, NAV2_INFLATION_RADIUS, NAV2_COST_SCALING_FACTOR)


def with_inflation(case: Case, inflation: tuple[float, float, float], cost_weight: float) -> Case:
    """``case`` with Nav2 inflation costs ``(inscribed radius, inflation radius, scaling factor)`` added to
    its map (cell-wise maximum with costs it has) and the cost weight ``cost_weight``; the map needs a
    resolution (an :class:`InputError` otherwise)."""
    grid = case.grid
    if grid.resolution is None:
        raise InputError(
            f"map {case.name} ({case.source or 'given'}): inflation radii are in metres, but it has no "
            "resolution"
        )
    cost = combine_costs(grid.cost, inflation_costs(grid, *inflation))
    return replace(case, grid=grid.with_cost(cost), cost_weight=float(cost_weight))


def paper_costs_cases() -> tuple[Case, ...]:
    """The paper's problems on 0.1 m cells with Nav2's inflation costs, cost weight 3 (``paper-costs``)."""
    out = []
    for c in paper_cases():
        metric = replace(c, grid=c.grid.with_(resolution=PAPER_COSTS_CELL_M, origin=(0.0, 0.0, 0.0)))
        out.append(with_inflation(metric, PAPER_COSTS_INFLATION, DEFAULT_COST_WEIGHT))
    return tuple(out)


#: The MovingAI sample of the ``movingai`` suite: (map folder, scen buckets whose first query is taken).
MOVINGAI_SAMPLE: tuple[tuple[str, tuple[int, ...]], ...] = (
    ("random-32-32-10", (4, 8)),
    ("random-32-32-20", (4, 8)),
    ("room-32-32-4", (4, 8)),
    ("maze-32-32-2", (4, 8)),
)


@overload
def movingai_root(required: Literal[True] = True) -> Path: ...
@overload
def movingai_root(required: bool) -> Path | None: ...
def movingai_root(required: bool = True) -> Path | None:
    """The MovingAI data folder: ``$BCACO_MOVINGAI``, else ``shared/data/movingai`` beside the project/cwd."""
    env = os.environ.get("BCACO_MOVINGAI")
    if env:  # the user named a folder: use it or say why not, never fall back silently
        if not (Path(env) / "mapf").is_dir():
            raise InputError(f"BCACO_MOVINGAI={env}: no mapf/ folder there (the MovingAI data folder)")
        return Path(env).resolve()
    candidates: list[Path] = []
    here = Path(__file__).resolve()
    for base in (Path.cwd(), *Path.cwd().parents[:2], *here.parents[:5]):
        candidates.append(base / "shared" / "data" / "movingai")
        candidates.append(base / ".." / "shared" / "data" / "movingai")
    for c in candidates:
        if (c / "mapf").is_dir():
            return c.resolve()
    if required:
        raise InputError(
            "movingai suite: data folder not found; set BCACO_MOVINGAI to the folder holding mapf/ "
            "(e.g. ../shared/data/movingai)"
        )
    return None


def movingai_cases(root: Path | None = None) -> tuple[Case, ...]:
    root = Path(root) if root is not None else movingai_root()
    out = []
    for folder, buckets in MOVINGAI_SAMPLE:
        d = root / "mapf" / folder
        grid = read_movingai_map(d / f"{folder}.map")
        queries = read_scen(d / f"{folder}-even-1.scen", grid)
        for b in buckets:
            index, q = next(((i, q) for i, q in enumerate(queries) if q.bucket == b), (None, None))
            if q is None:
                raise InputError(f"{d / f'{folder}-even-1.scen'}: no query in bucket {b}")
            out.append(
                Case(
                    f"{folder}#{index}",
                    grid.with_(name=folder),
                    q.start,
                    q.goal,
                    "strict",
                    f"movingai:mapf/{folder}/{folder}-even-1.scen:{index}",
                    q.optimal_length,
                )
            )
    return tuple(out)


#: The 32×32 maps of ``movingai-full`` and the 512×512 any-angle maps of ``movingai-large``.
MOVINGAI_FULL_MAPS = ("random-32-32-10", "random-32-32-20", "room-32-32-4", "maze-32-32-2")
MOVINGAI_LARGE_MAPS = ("maze512-2-5", "random512-20-0")
_SCEN_SOURCE = re.compile(r"^scen:(?P<path>.+):(?P<index>\d+):bucket=(?P<bucket>\d+)$")


def scen_source(path: str | os.PathLike, index: int, bucket: int) -> str:
    """The ``source`` of a scenario query's case: ``scen:PATH:INDEX:bucket=B`` (:func:`parse_scen_source`)."""
    return f"scen:{path}:{index}:bucket={bucket}"


def parse_scen_source(source: str) -> tuple[str, int, int] | None:
    """``(scen path, query index, bucket)`` of a scenario case's ``source``; None for other cases."""
    m = _SCEN_SOURCE.match(source or "")
    return (m["path"], int(m["index"]), int(m["bucket"])) if m else None


def _scen_map(scen: Path, map_name: str) -> Path:
    """The map file a ``.scen`` names: beside it, or in a sibling ``maps/`` folder (MovingAI's layouts)."""
    base = Path(map_name).name
    for cand in (scen.parent / base, scen.parent.parent / "maps" / base, scen.parent / "maps" / base):
        if cand.is_file():
            return cand
    raise InputError(f"{scen}: the map {map_name!r} it names is neither beside it nor in ../maps/")


def spread(n: int, k: int) -> list[int]:
    """``k`` indices spread evenly over ``range(n)`` (first and last included; all of them when k >= n)."""
    if k >= n:
        return list(range(n))
    if k == 1:
        return [n // 2]
    return sorted({round(i * (n - 1) / (k - 1)) for i in range(k)})


def scen_cases(
    path: str | os.PathLike,
    per_bucket: int | None = None,
    collision: str = "strict",
    seed: int = 0,
    total: int | None = None,
) -> tuple[Case, ...]:
    """One case per query of a MovingAI ``.scen`` (with its ``.scen`` optimum).

    ``per_bucket=K``: ``K`` queries of each bucket, chosen with ``numpy.random.default_rng(seed)`` (the same
    choice every time); ``total=N``: ``N`` queries spread over the buckets (one each from buckets spread
    evenly). The optimum is 8-neighbour without corner cutting, so ``collision`` should stay ``strict``.
    """
    p = Path(path)
    queries = read_scen(p)
    if not queries:
        raise InputError(f"{p}: no queries")
    grid = read_movingai_map(_scen_map(p, queries[0].map_name))
    stem = Path(queries[0].map_name).stem
    grid = grid.with_(name=stem)
    by_bucket: dict[int, list[int]] = {}
    for i, q in enumerate(queries):
        by_bucket.setdefault(q.bucket, []).append(i)
    buckets = sorted(by_bucket)
    if total is not None:
        chosen = [by_bucket[buckets[b]][0] for b in spread(len(buckets), total)]
    elif per_bucket is not None:
        rng = np.random.default_rng(seed)
        chosen = []
        for b in buckets:
            idx = by_bucket[b]
            take = min(per_bucket, len(idx))
            chosen += sorted(int(i) for i in rng.choice(idx, size=take, replace=False))
    else:
        chosen = list(range(len(queries)))
    out = []
    for i in chosen:
        q = queries[i]
        if not grid.in_bounds(q.start) or not grid.in_bounds(q.goal):
            raise InputError(f"{p}, query {i}: start or goal outside the {grid.size_text} map")
        out.append(
            Case(
                f"{stem}#{i}", grid, q.start, q.goal, collision, scen_source(p, i, q.bucket), q.optimal_length
            )
        )
    return tuple(out)


def _scen_files(folder: Path) -> list[Path]:
    return sorted(p for p in folder.iterdir() if p.is_file() and p.suffix.lower() == ".scen")


def corner_cells(grid: GridMap) -> tuple[Cell, Cell]:
    """The free cells nearest the top-left and the bottom-right corner (ties: first in row-major order)."""
    free = grid.free_cells()
    if len(free) < 2:
        raise InputError(f"map {grid.name or '<array>'}: needs at least two free cells")
    h, w = grid.shape
    d_tl = free[:, 0] ** 2 + free[:, 1] ** 2
    d_br = (h - 1 - free[:, 0]) ** 2 + (w - 1 - free[:, 1]) ** 2
    a = free[int(np.argmin(d_tl))]
    b = free[int(np.argmin(d_br))]
    return (int(a[0]), int(a[1])), (int(b[0]), int(b[1]))


def _map_files(folder: Path) -> list[Path]:
    files = sorted(p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in READERS)
    if not files:
        raise InputError(f"{folder}: no map files (known extensions: {', '.join(sorted(READERS))})")
    return files


def user_cases(
    items: Iterable[str],
    start: Cell | None = None,
    goal: Cell | None = None,
    collision: str | None = None,
    skipped: list[tuple[str, str]] | None = None,
) -> tuple[Case, ...]:
    """Cases for map files, folders of map files and ``literature:NAME`` maps named by the user.

    ``start``/``goal`` apply to every map; missing ones default to the free cells nearest the top-left and
    bottom-right corners (the literature's convention), except for bundled literature maps, which use
    their source's start/goal. ``collision`` defaults to ``strict`` (``touch`` for literature maps).

    With a ``skipped`` list, a file of a folder that is no readable map, and a map the start/goal do not
    fit (outside it, on an obstacle, or a map with fewer than two free cells), is left out and
    ``(map, reason)`` appended instead of raising :class:`InputError`; a map file named on its own that
    cannot be read still raises.
    """
    out: list[Case] = []
    for item in items:
        if item.startswith("literature:"):
            lit = literature_case(item.split(":", 1)[1], collision)
            s, g = start or lit.start, goal or lit.goal
            out.append(Case(lit.name, lit.grid, s, g, lit.collision, lit.source))
            continue
        p = Path(item)
        if p.is_dir():
            paths = _map_files(p)
        elif p.exists():
            paths = [p]
        else:
            raise InputError(f"{item}: not a suite ({', '.join(SUITES)}), a map file or a folder")
        for path in paths:
            try:
                grid = load_map(path)
            except InputError as exc:
                if skipped is None or not p.is_dir():
                    raise
                skipped.append((str(path), str(exc)))
                continue
            if not grid.name:
                grid = grid.with_(name=path.stem)
            try:
                s0, g0 = corner_cells(grid) if start is None or goal is None else (start, goal)
                case = Case(path.stem, grid, start or s0, goal or g0, collision or "strict", str(path))
                if skipped is not None:
                    make_problem(case.grid, case.start, case.goal, case.collision)
            except InputError as exc:
                if skipped is None:
                    raise
                skipped.append((str(path), str(exc)))
                continue
            out.append(case)
    return tuple(out)


# --------------------------------------------------------------------------------------------------
# the registry
# --------------------------------------------------------------------------------------------------


def _paper() -> Suite:
    return Suite(
        "paper",
        "3",
        "the paper's Table II setting: g20_classic, g30_pso and the U-trap, touch rule, ACO family and "
        "references",
        paper_cases(),
        paper_configs(),
    )


def _ablation() -> Suite:
    return Suite(
        "ablation",
        "3",
        "BC-ACO with each switch off (walkback and relax too), the one-way reading, adaptive vs conventional "
        "ant count (Fig. 3), on the paper's problems",
        paper_cases(),
        ablation_configs(),
    )


def _paper_costs() -> Suite:
    return Suite(
        "paper-costs",
        "1",
        "the paper's problems on 0.1 m cells with Nav2 inflation costs (0.55 m, scaling 10), cost weight 3, "
        "scored by cost",
        paper_costs_cases(),
        paper_configs(),
    )


def _movingai() -> Suite:
    return Suite(
        "movingai",
        "2",
        "MovingAI 32x32 MAPF maps, first even-1 query of buckets 4 and 8, strict rule, vs .scen optimum",
        movingai_cases(),
        paper_configs(),
    )


def _movingai_full() -> Suite:
    root = movingai_root()
    cases = tuple(
        c
        for name in MOVINGAI_FULL_MAPS
        for c in scen_cases(root / "mapf" / name / f"{name}-even-1.scen", per_bucket=2)
    )
    return Suite(
        "movingai-full",
        "2",
        "2 seeded queries per bucket of the even-1 scenarios of the 32x32 MAPF maps, strict rule",
        cases,
        paper_configs(),
    )


def _movingai_large() -> Suite:
    root = movingai_root()
    scen = root / "anyangle" / "scen"
    if not scen.is_dir():
        raise InputError(f"movingai-large suite: {scen} not found (the any-angle maps of MovingAI)")
    cases = tuple(c for name in MOVINGAI_LARGE_MAPS for c in scen_cases(scen / f"{name}.map.scen", total=5))
    return Suite(
        "movingai-large",
        "2",
        "5 queries spread over the buckets of each 512x512 any-angle map, strict rule, bc-aco vs searches",
        cases,
        movingai_large_configs(),
    )


SUITES = {
    "paper": _paper,
    "ablation": _ablation,
    "paper-costs": _paper_costs,
    "movingai": _movingai,
    "movingai-full": _movingai_full,
    "movingai-large": _movingai_large,
}


def get_suite(name: str) -> Suite:
    try:
        factory = SUITES[name]
    except KeyError:
        raise InputError(f"unknown suite {name!r}; suites: {', '.join(SUITES)}") from None
    return factory()


@dataclass(frozen=True)
class Selection:
    """What a ``bcaco bench`` command asked for: suites and user cases resolved into (case, config) pairs."""

    pairs: tuple[tuple[Case, Config], ...]
    suites: tuple[tuple[str, str], ...]  # (name, version)
    #: User maps left out, with the reason: ``(map path, why)`` (a file of a folder that is no map, or a
    #: map the ``--start``/``--goal`` do not fit).
    skipped: tuple[tuple[str, str], ...] = ()


def select(
    items: Sequence[str],
    planners: Sequence[Config] | None = None,
    start: Cell | None = None,
    goal: Cell | None = None,
    collision: str | None = None,
    overrides: Mapping[str, Any] | None = None,
    per_bucket: int | None = None,
    cost_weight: float | None = None,
    inflation: tuple[float, float, float] | None = None,
) -> Selection:
    """Resolve suite names, ``.scen`` files and map paths into unique (case, config) pairs, in order.

    ``planners`` replaces each suite's config list (and is the list for user maps; default: the paper's
    set). ``collision`` overrides the suites' rule too. ``overrides`` (``--param``) are applied to every
    config whose planner has that parameter. ``per_bucket`` samples that many queries per bucket of each
    ``.scen`` named (a folder with ``.scen`` files in it stands for all of them); without it every query.

    Graded costs (issue 16): ``inflation`` ``(inscribed radius, inflation radius, scaling factor)`` adds
    Nav2 inflation costs to every selected map (each needs a resolution); ``cost_weight`` replaces the
    weight of every case whose map has costs (default: the suite's, or :data:`DEFAULT_COST_WEIGHT` for
    maps given costs by ``inflation``); a weight > 0 when no selected map has costs is an error.
    """
    if not items:
        raise InputError(f"nothing to run: name a suite ({', '.join(SUITES)}) or a map file/folder")
    pairs: list[tuple[Case, Config]] = []
    suites: list[tuple[str, str]] = []
    user: list[str] = []
    for item in items:
        if item in SUITES:
            if start is not None or goal is not None:
                raise InputError(f"--start/--goal apply to map files, not to the suite {item!r}")
            s = get_suite(item)
            suites.append((s.name, s.version))
            cases = s.cases if collision is None else tuple(c.with_collision(collision) for c in s.cases)
            configs = tuple(planners) if planners else s.configs
            pairs += [(c, k) for c in cases for k in configs]
        elif item.lower().endswith(".scen") or (Path(item).is_dir() and _scen_files(Path(item))):
            if start is not None or goal is not None:
                raise InputError(f"--start/--goal apply to map files, not to the scenario {item!r}")
            files = [Path(item)] if item.lower().endswith(".scen") else _scen_files(Path(item))
            for f in files:
                if not f.is_file():
                    raise InputError(f"{f}: scenario file not found")
                cases = scen_cases(f, per_bucket, collision or "strict")
                configs = tuple(planners) if planners else paper_configs()
                pairs += [(c, k) for c in cases for k in configs]
        else:
            user.append(item)
    if per_bucket is not None and not any(
        i.lower().endswith(".scen") or (Path(i).is_dir() and _scen_files(Path(i))) for i in items
    ):
        raise InputError("--per-bucket applies to .scen files (or folders of them); none was named")
    skipped: list[tuple[str, str]] = []
    if user:
        cases = user_cases(user, start, goal, collision, skipped)
        if not cases and not pairs:
            path, why = skipped[0]
            more = f" (and {len(skipped) - 1} more maps left out)" if len(skipped) > 1 else ""
            raise InputError(f"no map to run: {path}: {why}{more}")
        configs = tuple(planners) if planners else paper_configs()
        pairs += [(c, k) for c in cases for k in configs]
    if overrides:
        known = {s.name for _, k in pairs for s in get_planner(k.planner).Params.specs()}
        unknown = [key for key in overrides if key not in known]
        if unknown:
            names = sorted({k.planner for _, k in pairs})
            raise InputError(
                f"--param {unknown[0]}: no selected planner ({', '.join(names)}) has that parameter; "
                f"valid: {', '.join(sorted(known)) or 'none'}"
            )
        pairs = [(c, k.with_overrides(overrides)) for c, k in pairs]

    if inflation is not None or cost_weight is not None:
        pairs = _with_costs(pairs, cost_weight, inflation)
    for c in dict.fromkeys(c for c, _ in pairs):  # bad start/goal/rule: one clear error before any run
        try:
            make_problem(c.grid, c.start, c.goal, c.collision, cost_weight=c.cost_weight)
        except InputError as exc:
            raise InputError(f"map {c.name} ({c.source or 'given'}): {exc}") from None
    seen: set = set()
    unique = []
    for c, k in pairs:
        key = (c.name, c.grid.key, c.start, c.goal, c.collision, c.cost_weight, k)
        if key not in seen:
            seen.add(key)
            unique.append((c, k))
    return Selection(tuple(unique), tuple(suites), tuple(skipped))


def _with_costs(
    pairs: list[tuple[Case, Config]], cost_weight: float | None, inflation: tuple[float, float, float] | None
) -> list[tuple[Case, Config]]:
    """:func:`select`'s cost options applied to every pair (each case's map is inflated once)."""
    done: dict[int, Case] = {}  # by the case object: one map is inflated once for all its configs
    out = []
    for c, k in pairs:
        if id(c) not in done:
            new = c
            if inflation is not None:
                w = c.cost_weight or (DEFAULT_COST_WEIGHT if cost_weight is None else cost_weight)
                new = with_inflation(c, inflation, w)
            if cost_weight is not None and new.grid.cost is not None:
                new = replace(new, cost_weight=float(cost_weight))
            done[id(c)] = new
        out.append((done[id(c)], k))
    if cost_weight and not any(c.grid.cost is not None for c, _ in out):
        raise InputError(
            f"--cost-weight {cost_weight:g}: no selected map has costs; give them with --inflation-radius "
            "(or run the paper-costs suite)"
        )
    return out
