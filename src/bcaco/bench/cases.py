"""The problems a bench runs (:class:`Case`) and the sources suites take them from.

A :class:`Case` is one problem: a map with start, goal and collision rule, the node set (``vertices``:
centres, or corners with the endpoints as :class:`~bcaco.Point`), where it came from (its ``source``),
the known 8-neighbour optimum of a MovingAI query, the weight of the map's cell costs and the lengths and
times others published for it (:class:`Published`). Cases come from

* the bundled maps: :func:`literature_case` (a literature map with its source's start and goal) and
  :func:`u_trap_case` (the U-trap of Fig. 2);
* MovingAI scenario files: :func:`scen_cases` (every query of a ``.scen``, ``per_bucket`` seeded ones per
  bucket, or ``total`` spread over the buckets with :func:`spread`), each case's ``source`` written by
  :func:`scen_source` and read back by :func:`parse_scen_source`; in corner mode the scen's ``(x, y)`` are
  lattice points (the GPPC convention); the data folder is :func:`movingai_root`.

:func:`with_inflation` gives a case's map Nav2 inflation costs. Maps named on the command line are
resolved in :mod:`~bcaco.bench.selection`; the suites are in :mod:`~bcaco.bench.suites`.
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Literal, overload

import numpy as np

from ..errors import InputError
from ..geometry.base import check_vertices
from ..geometry.points import Point, home_cell
from ..maps.bundled import literature, literature_info
from ..maps.costs import combine_costs, inflation_costs
from ..maps.grid import Cell, GridMap
from ..maps.readers import read_movingai_map, read_scen
from ..maps.synthetic import u_trap, u_trap_endpoints


@dataclass(frozen=True)
class Published:
    """A length and a run time someone published for a case's query (e.g. ANYA's any-angle optimum)."""

    #: Who: the method's name, e.g. ``ANYA``, ``Polyanya``.
    method: str
    length: float | None
    #: Seconds, as published (their machine, their language); None when not published.
    time_s: float | None = None
    #: True for the length the report scores the planners against instead of "exact".
    reference: bool = False


@dataclass(frozen=True)
class Case:
    """One problem: a map with start, goal and collision rule (and, for MovingAI, the known optimum).

    ``vertices="centres"``: ``start`` and ``goal`` are cells ``(row, col)``. ``vertices="corners"``: they
    are :class:`~bcaco.Point` (or cells, meaning their centres), and every planner plans through the
    cells' corners.
    """

    name: str
    grid: GridMap = field(repr=False, compare=False)
    start: Cell | Point
    goal: Cell | Point
    collision: str
    #: Where the map came from (``literature:g20_classic``, ``synthetic:u_trap``, a file path, ...).
    source: str = ""
    #: A known 8-neighbour optimum under ``collision`` (MovingAI ``.scen``, centre mode): scores
    #: 8-neighbour planners.
    optimum: float | None = None
    #: The weight ``w`` of the map's cell costs: runs minimise ``∫ (1 + w·cost) ds``.
    cost_weight: float = 0.0
    #: The node set: ``"centres"`` or ``"corners"``.
    vertices: str = "centres"
    #: What others published for this query (at most one of them the reference).
    published: tuple[Published, ...] = ()

    def with_collision(self, collision: str) -> Case:
        """The case under ``collision``, without its 8-neighbour optimum (and, when the rule changes, the
        published results, which hold under the case's own rule)."""
        published = self.published if collision == self.collision else ()
        return replace(self, collision=collision, optimum=None, published=published)

    @property
    def corners(self) -> bool:
        """True in corner mode."""
        return self.vertices == "corners"

    @property
    def start_point(self) -> Point:
        """The start as a point (a cell's centre unless given as a point)."""
        return _as_point(self.start)

    @property
    def goal_point(self) -> Point:
        """The goal as a point (see :attr:`start_point`)."""
        return _as_point(self.goal)

    @property
    def start_cell(self) -> Cell:
        """The cell the start lies in (in corner mode its home cell, as a :class:`~bcaco.planners.problem.
        Problem` takes it)."""
        return self._cell(self.start, "start")

    @property
    def goal_cell(self) -> Cell:
        """The cell the goal lies in (see :attr:`start_cell`)."""
        return self._cell(self.goal, "goal")

    def _cell(self, end: Cell | Point, label: str) -> Cell:
        if not isinstance(end, Point):
            return (int(end[0]), int(end[1]))
        occ = np.asarray(self.grid.occupancy, dtype=bool)
        return home_cell(occ, end, self.collision, label, self.grid.size_text)

    @property
    def reference(self) -> Published | None:
        """The published result the report scores the planners against (None: "exact")."""
        return next((p for p in self.published if p.reference), None)


def _as_point(end: Cell | Point) -> Point:
    return end if isinstance(end, Point) else Point.centre((int(end[0]), int(end[1])))


def corner_case(case: Case, collision: str | None = None) -> Case:
    """``case`` in corner mode (its cells meaning their centres), under ``collision`` (default: its own
    rule, ``gppc`` for ``strict``, which corner mode refuses); the 8-neighbour optimum is dropped (it is
    centre mode's)."""
    rule = collision or ("gppc" if case.collision == "strict" else case.collision)
    check_vertices("corners", rule)
    return replace(case, vertices="corners", collision=rule, optimum=None)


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
    collision: str | None = None,
    seed: int = 0,
    total: int | None = None,
    vertices: str = "centres",
    indices: Sequence[int] | None = None,
) -> tuple[Case, ...]:
    """One case per query of a MovingAI ``.scen`` (with its ``.scen`` optimum, in centre mode).

    ``per_bucket=K``: ``K`` queries of each bucket, chosen with ``numpy.random.default_rng(seed)`` (the same
    choice every time); ``total=N``: ``N`` queries spread over the buckets (one each from buckets spread
    evenly); ``indices``: those queries (0-based, in file order). In centre mode the scen's ``(x, y)`` is
    cell ``(row, col) = (y, x)`` and the optimum is 8-neighbour without corner cutting, so ``collision``
    (default) is ``strict``. ``vertices="corners"`` reads the scen's ``(x, y)`` as the lattice point
    ``Point(x, y)``, the top-left corner of cell ``(y, x)`` (the GPPC any-angle convention, under which
    ANYA and Polyanya published their optima), with ``collision`` ``gppc`` by default; the octile optimum is
    then not kept (it is not a corner-mode length).
    """
    check_vertices(vertices, collision or ("gppc" if vertices == "corners" else "strict"))
    rule = collision or ("gppc" if vertices == "corners" else "strict")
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
    if indices is not None:
        chosen = [int(i) for i in indices]
        bad = [i for i in chosen if not 0 <= i < len(queries)]
        if bad:
            raise InputError(f"{p}: no query {bad[0]} (it has {len(queries)}, numbered from 0)")
    elif total is not None:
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
        source = scen_source(p, i, q.bucket)
        if vertices == "corners":
            (sr, sc), (gr, gc) = q.start, q.goal  # (row, col) = (y, x): the lattice points (x, y)
            start, goal = Point(sc, sr), Point(gc, gr)
            out.append(Case(f"{stem}#{i}", grid, start, goal, rule, source, vertices="corners"))
        else:
            out.append(Case(f"{stem}#{i}", grid, q.start, q.goal, rule, source, q.optimal_length))
    return tuple(out)


def scen_files(folder: Path) -> list[Path]:
    """The ``.scen`` files of ``folder``, sorted by name."""
    return sorted(p for p in folder.iterdir() if p.is_file() and p.suffix.lower() == ".scen")


def with_vertices(case: Case, vertices: str, collision: str | None = None) -> Case:
    """``case`` on the node set ``vertices`` (``bcaco bench --vertices``): to corner mode by
    :func:`corner_case`; back to centre mode only when its endpoints are cells (a ``gppc`` case under
    ``strict``), else an :class:`InputError`."""
    if vertices == case.vertices:
        return case
    if vertices == "corners":
        return corner_case(case, collision)
    check_vertices(vertices, collision or "strict")
    for label, end in (("start", case.start), ("goal", case.goal)):
        if isinstance(end, Point):
            raise InputError(
                f"map {case.name}: its {label} is the point {end}, not a cell: the case has no centre-mode "
                "form (drop --vertices centres)"
            )
    rule = collision or ("strict" if case.collision == "gppc" else case.collision)
    return replace(case, vertices="centres", collision=rule, published=())
