"""Named, versioned benchmark suites: which problems (map, start, goal, rule) and which planner configs.

A :class:`~bcaco.bench.cases.Case` is one problem; a :class:`Config` is a planner with the parameters
set explicitly (all others at their defaults); a :class:`Suite` is a named, versioned list of both. Every
(case, config) pair is run with seeds ``0..runs-1``.

Suites (bump ``version`` whenever the cases or configs of a suite change, so that stored results say
what they were produced by):

``paper`` (v5; v2 = BC-ACO with walkback and backtracking, v3 = with row relaxation, v4 = corner mode,
v5 = TDI-MSACO with its pointer answer, and a row per reading)
    The paper's setting (§V, Table II): the classic 20×20 literature map ``g20_classic`` (0,0)→(19,19),
    the 30×30 ``g30_pso`` with its source's start/goal (29,0)→(0,29), and the U-trap of Fig. 2
    (:func:`bcaco.maps.synthetic.u_trap`); all ``collision="touch"``; planners aco, iaco, tdi-msaco
    (step 3 and 2, and each of its readings ``weight``, ``update``, ``tabu`` flipped from its default:
    :func:`tdi_reading_configs`), bc-aco (boost estimate and index), astar, theta-star and exact. Beside
    them the 20×20 and 30×30 problems in corner mode (``vertices="corners"``, the same cells' centres as
    endpoints, ``touch``, the paper's rule) with the same planners, carrying the paper's own BC-ACO and
    TDI-MSACO lengths (Table II) for the report to set beside ours: the paper's any-angle paths are only
    comparable in kind with paths that may turn anywhere, not only at cell centres.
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
    Whole-scenario sampling: ``--per-bucket 2`` queries per bucket (seeded choice) of the
    ``even-1`` scenario of each 32×32 MAPF map, strict rule, the paper's planners.
``paper-costs`` (v1)
    The ``paper`` problems with graded costs: each map given 0.1 m cells and Nav2's inflation
    (:func:`bcaco.maps.inflation_costs`: inflation radius 0.55 m, cost scaling 10/m, inscribed radius 0),
    cost weight 3; the paper's planners, scored by cost against "exact"'s cost optimum.
``movingai-large`` (v2)
    5 queries spread over the buckets of each 512×512 any-angle map (``maze512-2-5``,
    ``random512-20-0``), strict rule; bc-aco, astar and theta-star (``exact`` does not fit in memory, so
    any-angle planners are scored against theta-star). ``make bench-movingai`` runs both.
``anyangle`` (v1; default ``--runs 1``)
    Every query (200 a map) of the four MovingAI any-angle maps in ``anyangle/`` (AR0500SR,
    random512-20-0, maze512-2-5, Milan_1_1024) in corner mode under ``gppc``, the scen's ``(x, y)`` taken
    as lattice points (the GPPC convention), planners exact, theta-star, astar and bc-aco (defaults); the
    reference is the any-angle optimum ANYA published for each query (``results/anya_<map>_result.csv``),
    stored beside ANYA's and Polyanya's published lengths and times (:mod:`~bcaco.bench.published`).

The suites' problems come from :mod:`~bcaco.bench.cases` (the bundled maps, MovingAI ``.scen`` files).
Any other name ``bcaco bench`` is given (a ``.scen`` file or a folder of them, a map file or a folder of
map files) is resolved by :func:`~bcaco.bench.selection.select`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..maps.costs import DEFAULT_COST_WEIGHT, NAV2_COST_SCALING_FACTOR, NAV2_INFLATION_RADIUS
from ..maps.readers import read_movingai_map, read_scen
from ..planners.base import get_planner
from .cases import (
    Case,
    corner_case,
    literature_case,
    movingai_root,
    scen_cases,
    u_trap_case,
    with_inflation,
)
from .published import ANYANGLE_MAPS, anyangle_published, paper_published

#: Default number of seeded runs per (case, config), as in the paper.
DEFAULT_RUNS = 50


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
    #: The configs of the corner-mode cases (None: :attr:`configs`); either way only planners with corner
    #: mode run them.
    corner_configs: tuple[Config, ...] | None = None
    #: Seeds per (case, config) when ``bcaco bench`` is given no ``--runs``.
    runs: int = DEFAULT_RUNS

    def pairs(
        self, cases: tuple[Case, ...] | None = None, configs: tuple[Config, ...] | None = None
    ) -> list[tuple[Case, Config]]:
        """Every (case, config) of the suite (or of ``cases`` and ``configs`` given instead): a centre-mode
        case with every config, a corner-mode case with :attr:`corner_configs` (unless ``configs`` are
        given), less the planners without corner mode."""
        out = []
        for c in self.cases if cases is None else cases:
            ks = configs or (self.corner_configs if c.corners and self.corner_configs else self.configs)
            out += [(c, k) for k in ks if not c.corners or has_corners(k)]
        return out


def has_corners(config: Config) -> bool:
    """Whether the config's planner plans in corner mode."""
    return bool(get_planner(config.planner).corners)


# --------------------------------------------------------------------------------------------------
# the planner sets
# --------------------------------------------------------------------------------------------------


#: TDI-MSACO's readings (SPEC §2) the paper suite flips one at a time: each parameter's other value.
TDI_READINGS = {"weight": ("sum", "product"), "update": ("iteration", "ant"), "tabu": (False, True)}


def tdi_reading_configs() -> tuple[Config, ...]:
    """tdi-msaco with each reading (weight, update, tabu) flipped from its default, one at a time."""
    default = get_planner("tdi-msaco").Params().to_dict()
    out = []
    for name, values in TDI_READINGS.items():
        other = next(v for v in values if v != default[name])
        out.append(Config.make("tdi-msaco", {name: other}))
    return tuple(out)


def paper_configs() -> tuple[Config, ...]:
    """The paper's comparison (Table II) plus TDI-MSACO's step 2 and its other readings, both BC-ACO boost
    readings and the deterministic references."""
    return (
        Config.make("aco"),
        Config.make("iaco"),
        Config.make("tdi-msaco"),
        Config.make("tdi-msaco", {"step": 2}),
        *tdi_reading_configs(),
        Config.make("bc-aco"),
        Config.make("bc-aco", {"boost": "index"}),
        Config.make("astar"),
        Config.make("theta-star"),
        Config.make("exact"),
    )


#: The BC-ACO switches an ablation turns off one at a time (SPEC §2).
ABLATION_SWITCHES = ("adaptive_step", "bidirectional", "adaptive_ants", "walkback", "relax")


def ablation_configs() -> tuple[Config, ...]:
    """BC-ACO with each switch off (bidirectional also without walkback and relaxation, and the one-way
    reading: walkback and relaxation off, no backtracking), and adaptive vs conventional ant count for both
    boost readings."""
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


def paper_cases() -> tuple[Case, ...]:
    return (
        literature_case("g20_classic", "touch"),
        literature_case("g30_pso", "touch"),
        u_trap_case("touch"),
    )


def paper_corner_cases() -> tuple[Case, ...]:
    """The 20×20 and 30×30 paper problems in corner mode (``touch``), with the paper's BC-ACO and
    TDI-MSACO lengths (Table II) as published figures."""
    out = []
    for name in ("g20_classic", "g30_pso"):
        c = corner_case(literature_case(name, "touch"), "touch")
        out.append(replace(c, published=paper_published(name)))
    return tuple(out)


def paper_corner_configs() -> tuple[Config, ...]:
    """The planners of the paper suite's corner-mode problems: the whole comparison, as between centres
    (every one of them plans with corners)."""
    return paper_configs()


def anyangle_configs() -> tuple[Config, ...]:
    """The planners of the ``anyangle`` suite: exact (the Euclidean optimum), the lattice searches, bc-aco."""
    return (Config.make("exact"), Config.make("theta-star"), Config.make("astar"), Config.make("bc-aco"))


def anyangle_cases(root: Path | None = None) -> tuple[Case, ...]:
    """Every query of the four MovingAI any-angle maps in corner mode (``gppc``), each with ANYA's and
    Polyanya's published length and time (ANYA's length the reference)."""
    folder = (Path(root) if root is not None else movingai_root()) / "anyangle"
    if not (folder / "scen").is_dir():
        raise InputError(f"anyangle suite: {folder / 'scen'} not found (the any-angle maps of MovingAI)")
    out: list[Case] = []
    for name in ANYANGLE_MAPS:
        cases = scen_cases(folder / "scen" / f"{name}.map.scen", collision="gppc", vertices="corners")
        ends = [(c.start_point, c.goal_point) for c in cases]
        published = anyangle_published(folder / "results", name, ends)
        out += [replace(c, published=p) for c, p in zip(cases, published, strict=True)]
    return tuple(out)


#: The nominal cell size (m) and the Nav2 inflation ``(inscribed, radius, scaling)`` of ``paper-costs``.
PAPER_COSTS_CELL_M = 0.1
PAPER_COSTS_INFLATION = (0.0, NAV2_INFLATION_RADIUS, NAV2_COST_SCALING_FACTOR)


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


# --------------------------------------------------------------------------------------------------
# the registry
# --------------------------------------------------------------------------------------------------


def _paper() -> Suite:
    return Suite(
        "paper",
        "5",
        "the paper's Table II setting: g20_classic, g30_pso and the U-trap, touch rule, ACO family and "
        "references; g20_classic and g30_pso also in corner mode (the same planners) beside the paper's own "
        "lengths",
        paper_cases() + paper_corner_cases(),
        paper_configs(),
        paper_corner_configs(),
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


def _anyangle() -> Suite:
    return Suite(
        "anyangle",
        "1",
        "every query of the four MovingAI any-angle maps, corner mode, gppc rule, vs ANYA's published "
        "any-angle optimum",
        anyangle_cases(),
        anyangle_configs(),
        runs=1,
    )


SUITES = {
    "paper": _paper,
    "ablation": _ablation,
    "paper-costs": _paper_costs,
    "movingai": _movingai,
    "movingai-full": _movingai_full,
    "movingai-large": _movingai_large,
    "anyangle": _anyangle,
}


def get_suite(name: str) -> Suite:
    try:
        factory = SUITES[name]
    except KeyError:
        raise InputError(f"unknown suite {name!r}; suites: {', '.join(SUITES)}") from None
    return factory()
