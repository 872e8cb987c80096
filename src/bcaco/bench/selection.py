"""What a ``bcaco bench`` command names, resolved into (case, config) pairs: a :class:`Selection`.

:func:`select` takes suite names (:mod:`~bcaco.bench.suites`), MovingAI ``.scen`` files or folders of
them (:func:`~bcaco.bench.cases.scen_cases`: every query, or ``per_bucket`` sampled ones), and map files or
folders of map files (:func:`user_cases`: start and goal given, or the free cells nearest two corners,
:func:`corner_cells`); it applies the planner list, the collision rule, the node set (``--vertices``),
``--param`` overrides and the cost options, checks every problem once, and drops duplicate pairs.
Corner-mode cases pair only with planners that have corner mode.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..api import make_problem
from ..errors import InputError
from ..geometry.base import VERTEX_RULES
from ..maps.costs import DEFAULT_COST_WEIGHT
from ..maps.grid import Cell, GridMap
from ..maps.registry import DIRECTORY, READERS, load_map
from ..planners.base import get_planner
from .cases import Case, literature_case, scen_cases, scen_files, with_inflation, with_vertices
from .suites import DEFAULT_RUNS, SUITES, Config, get_suite, has_corners, paper_configs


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
        known = ", ".join(sorted(k for k in READERS if k != DIRECTORY))
        raise InputError(f"{folder}: no map files (known extensions: {known})")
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


@dataclass(frozen=True)
class Selection:
    """What a ``bcaco bench`` command asked for: suites and user cases resolved into (case, config) pairs."""

    pairs: tuple[tuple[Case, Config], ...]
    suites: tuple[tuple[str, str], ...]  # (name, version)
    #: User maps left out, with the reason: ``(map path, why)`` (a file of a folder that is no map, or a
    #: map the ``--start``/``--goal`` do not fit).
    skipped: tuple[tuple[str, str], ...] = ()
    #: Seeds per pair when the command gives no ``--runs``: the most any selected suite asks for
    #: (:attr:`~bcaco.bench.suites.Suite.runs`), the default for maps and scenario files.
    runs: int = DEFAULT_RUNS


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
    vertices: str | None = None,
) -> Selection:
    """Resolve suite names, ``.scen`` files and map paths into unique (case, config) pairs, in order.

    ``planners`` replaces each suite's config list (and is the list for user maps; default: the paper's
    set). ``collision`` overrides the suites' rule too. ``overrides`` (``--param``) are applied to every
    config whose planner has that parameter. ``per_bucket`` samples that many queries per bucket of each
    ``.scen`` named (a folder with ``.scen`` files in it stands for all of them); without it every query.

    ``vertices`` puts every case on that node set (default: the suites' own, centres for maps and
    ``.scen`` files): ``"corners"`` reads a ``.scen``'s ``(x, y)`` as lattice points (the GPPC convention;
    :func:`~bcaco.bench.cases.scen_cases`), takes the cells of maps and suites as their centres, and makes
    ``gppc`` the default rule (``touch`` for literature maps); planners without corner mode are left out of
    corner-mode cases (one named in ``planners`` that is left with no case is an error).

    Graded costs: ``inflation`` ``(inscribed radius, inflation radius, scaling factor)`` adds
    Nav2 inflation costs to every selected map (each needs a resolution); ``cost_weight`` replaces the
    weight of every case whose map has costs (default: the suite's, or :data:`DEFAULT_COST_WEIGHT` for
    maps given costs by ``inflation``); a weight > 0 when no selected map has costs is an error.
    """
    if not items:
        raise InputError(f"nothing to run: name a suite ({', '.join(SUITES)}) or a map file/folder")
    pairs: list[tuple[Case, Config]] = []
    suites: list[tuple[str, str]] = []
    user: list[str] = []
    runs = []
    given = tuple(planners) if planners else None
    for item in items:
        if item in SUITES:
            if start is not None or goal is not None:
                raise InputError(f"--start/--goal apply to map files, not to the suite {item!r}")
            s = get_suite(item)
            suites.append((s.name, s.version))
            runs.append(s.runs)
            cases = s.cases
            if vertices is not None:
                cases = tuple(with_vertices(c, vertices, collision) for c in cases)
            if collision is not None:  # on the cases whose node set takes the rule (strict: centres only)
                fits = [c for c in cases if collision in VERTEX_RULES[c.vertices]]
                if not fits:
                    raise InputError(f"--collision {collision} applies to none of the suite {item!r}'s cases")
                cases = tuple(c.with_collision(collision) for c in fits)
            pairs += s.pairs(cases, given)
        elif item.lower().endswith(".scen") or (Path(item).is_dir() and scen_files(Path(item))):
            if start is not None or goal is not None:
                raise InputError(f"--start/--goal apply to map files, not to the scenario {item!r}")
            files = [Path(item)] if item.lower().endswith(".scen") else scen_files(Path(item))
            for f in files:
                if not f.is_file():
                    raise InputError(f"{f}: scenario file not found")
                cases = scen_cases(f, per_bucket, collision, vertices=vertices or "centres")
                pairs += _pairs(cases, given or paper_configs())
        else:
            user.append(item)
    if per_bucket is not None and not any(
        i.lower().endswith(".scen") or (Path(i).is_dir() and scen_files(Path(i))) for i in items
    ):
        raise InputError("--per-bucket applies to .scen files (or folders of them); none was named")
    skipped: list[tuple[str, str]] = []
    if user:
        cases = user_cases(user, start, goal, None if vertices == "corners" else collision, skipped)
        if vertices == "corners":
            cases = tuple(with_vertices(c, "corners", collision) for c in cases)
        if not cases and not pairs:
            path, why = skipped[0]
            more = f" (and {len(skipped) - 1} more maps left out)" if len(skipped) > 1 else ""
            raise InputError(f"no map to run: {path}: {why}{more}")
        pairs += _pairs(cases, given or paper_configs())
    for k in given or ():
        if not any(kk == k for _, kk in pairs):
            raise InputError(
                f"planner {k.planner} has no case to run: it does not plan with vertices=corners, and every "
                "selected case is in corner mode"
            )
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
            make_problem(c.grid, c.start, c.goal, c.collision, cost_weight=c.cost_weight, vertices=c.vertices)
        except InputError as exc:
            raise InputError(f"map {c.name} ({c.source or 'given'}): {exc}") from None
    seen: set = set()
    unique = []
    for c, k in pairs:
        key = (c.name, c.grid.key, c.start, c.goal, c.collision, c.cost_weight, c.vertices, k)
        if key not in seen:
            seen.add(key)
            unique.append((c, k))
    return Selection(tuple(unique), tuple(suites), tuple(skipped), max(runs, default=DEFAULT_RUNS))


def _pairs(cases: Sequence[Case], configs: Sequence[Config]) -> list[tuple[Case, Config]]:
    """Every case with every config, corner-mode cases only with planners that have corner mode."""
    return [(c, k) for c in cases for k in configs if not c.corners or has_corners(k)]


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
