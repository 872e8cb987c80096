"""Recordings and animations in corner mode (``vertices="corners"``): every corner planner records its run
(``record="best"`` and ``"walks"``) on its graph's points — lattice points for astar, theta-star, aco, iaco
and tdi-msaco, the obstacles' convex corners for exact and bc-aco, and the two end points — and
``bcaco.viz.animate`` draws it as .gif and .html. ``bcaco plan --vertices corners --animate`` is in
``test_cli_corners.py``."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

import bcaco
from bcaco.geometry.corners import GPPC, convex_corners
from bcaco.geometry.paths import polyline_length
from bcaco.geometry.points import Point
from bcaco.geometry.validation import validate_points
from bcaco.viz import animate
from bcaco.viz.animate import BEST_COLOR, frame_data

G20 = bcaco.maps.literature("g20_classic")
#: The goal is no lattice point: an end point of its own in every graph.
START, GOAL = Point(0, 0), Point(19.5, 19.25)
SEARCHES = ("exact", "astar", "theta-star")
COLONIES = ("aco", "iaco", "tdi-msaco", "bc-aco")
#: Planners whose nodes are the convex corners (the others': the lattice points).
ON_CORNERS = ("exact", "bc-aco")
ITERATIONS = 6
FIELDS = {"aco": ("pheromone",), "iaco": ("pheromone",), "tdi-msaco": ("TDI",), "bc-aco": ("SE", "ES")}


def plan(planner, record=None, **kw):
    if planner in COLONIES:
        kw.setdefault("iterations", ITERATIONS)
        kw.setdefault("seed", 2)
    return bcaco.plan(G20, START, GOAL, planner=planner, vertices="corners", record=record, **kw)


def graph_points(planner) -> set[tuple[float, float]]:
    """Every point a node of ``planner``'s graph on G20 can have (the end points included)."""
    ends = {(START.x, START.y), (GOAL.x, GOAL.y)}
    if planner in ON_CORNERS:
        xs, ys = convex_corners(G20.occupancy, GPPC)
        return ends | {(float(x), float(y)) for x, y in zip(xs.tolist(), ys.tolist(), strict=True)}
    h, w = G20.shape
    return ends | {(float(x), float(y)) for x in range(w + 1) for y in range(h + 1)}


def as_set(points) -> set[tuple[float, float]]:
    return {(float(x), float(y)) for x, y in np.asarray(points, dtype=float).tolist()}


@pytest.mark.parametrize("mode", ["best", "walks"])
@pytest.mark.parametrize("planner", SEARCHES + COLONIES)
def test_recording_changes_nothing_and_ends_on_the_result_points(planner, mode):
    plain = plan(planner)
    r = plan(planner, mode)
    assert plain.recording is None and r.status is bcaco.Status.OK
    assert (r.points, r.history, r.length) == (plain.points, plain.history, plain.length)
    rec = r.recording
    assert rec.corners and rec.rows is None and rec.cols is None and rec.mode == mode
    assert rec.kind == ("search" if planner in SEARCHES else "colony")
    assert rec.best_path(-1) == r.points  # the final frame's path is the result's (unpruned) polyline
    nodes = graph_points(planner)
    assert as_set(rec.points(np.arange(rec.n_nodes))) <= nodes | as_set(_padding(rec))
    for f in rec.frames:  # each frame's best-so-far path is a real path of that length on the graph
        if planner in COLONIES:
            assert f.best_length == r.history[f.iteration - 1]
        if f.best < 0:
            continue
        path = rec.best_path(f)
        assert path[0] == (START.x, START.y) and path[-1] == (GOAL.x, GOAL.y) and set(path) <= nodes
        assert polyline_length(path) == pytest.approx(f.best_length, rel=1e-12)
        assert validate_points(G20.occupancy, path, r.collision) is None
    if planner in COLONIES:
        assert [f.iteration for f in rec.frames] == list(range(1, ITERATIONS + 1))
    walks = [(pop, rec.points(w)) for f in rec.frames for pop, w in f.walks]
    assert bool(walks) == (mode == "walks" and planner in COLONIES)
    for pop, xy in walks:  # a walk: graph points along valid moves, from its population's end point
        first = (START.x, START.y) if pop == 0 else (GOAL.x, GOAL.y)
        assert tuple(xy[0]) == first and as_set(xy) <= nodes
        assert validate_points(G20.occupancy, xy, r.collision) is None
    # the recording (its frames, order and the nodes' points) is within what the memory estimate adds
    params = {"iterations": ITERATIONS} if planner in COLONIES else {}
    problem = bcaco.make_problem(G20, START, GOAL, vertices="corners")
    bound = bcaco.PLANNERS[planner](**params).record_memory(problem, mode)
    assert 0 < rec.nbytes + rec.xs.nbytes + rec.ys.nbytes <= bound


def _padding(rec) -> np.ndarray:
    """The points of a lattice search's padding-column node ids (never expanded; off the map)."""
    xy = rec.points(np.arange(rec.n_nodes))
    h, w = G20.shape
    return xy[(xy[:, 0] > w) | (xy[:, 0] < 0) | (xy[:, 1] > h) | (xy[:, 1] < 0)]


@pytest.mark.parametrize("planner", SEARCHES)
def test_a_search_records_its_expansion_order_at_graph_points(planner):
    r = plan(planner, "best")
    rec = r.recording
    assert len(rec.order) == r.stats["expanded"] and len(np.unique(rec.order)) == len(rec.order)
    order = rec.order_points()
    assert order.shape == (r.stats["expanded"], 2)
    assert tuple(order[0]) == (START.x, START.y) and tuple(order[-1]) == (GOAL.x, GOAL.y)  # goal: last
    assert as_set(order) <= graph_points(planner)
    with pytest.raises(bcaco.InputError, match="points, not cells"):
        rec.order_cells()
    walks = plan(planner, "walks").recording  # a search has no walks: "walks" records what "best" does
    assert walks.kind == "search" and walks.order.tolist() == rec.order.tolist()


@pytest.mark.parametrize("planner", COLONIES)
def test_snapshots_are_per_node_at_the_graph_points(planner):
    r = plan(planner, "walks")
    rec = r.recording
    assert rec.field_names == FIELDS[planner]
    nodes = graph_points(planner)
    for f in rec.frames:
        assert len(f.fields) == len(rec.field_names)
        for name in rec.field_names:
            xy, values = rec.field_points(f, name)
            assert xy.shape == (rec.n_nodes, 2) and values.shape == (rec.n_nodes,) and as_set(xy) <= nodes
            assert np.isfinite(values).any()
    if planner == "bc-aco":  # SE is the known distance from S, ES from E: 0 at their own end point
        for name, end in (("SE", START), ("ES", GOAL)):
            xy, values = rec.field_points(-1, name)
            assert values[(xy[:, 0] == end.x) & (xy[:, 1] == end.y)].tolist() == [0.0]


def test_a_pruned_result_keeps_the_unpruned_path_in_its_recording():
    r = plan("aco", "best", prune=True)
    unpruned = plan("aco").points
    assert r.recording.best_path(-1) == unpruned
    assert polyline_length(unpruned) == pytest.approx(r.stats["unpruned_length"], rel=1e-12)
    assert r.length < r.stats["unpruned_length"] and len(r.points) < len(unpruned)


def _best_pixel(anim, points):
    """A pixel in the middle of the path's longest segment, away from the start and goal markers."""
    xy = np.asarray(points, dtype=float)
    k = int(np.argmax(np.hypot(*np.diff(xy, axis=0).T)))
    return anim.to_pixel(*((xy[k] + xy[k + 1]) / 2))


@pytest.mark.parametrize("planner", SEARCHES + COLONIES)
def test_the_animation_draws_the_points_and_ends_on_the_result(planner):
    r = plan(planner, "walks")
    anim = animate(r, G20, max_frames=4)
    last = anim.frames[-1]
    assert len(anim.frames) <= 4 and last.best_path == r.points
    nodes = graph_points(planner)
    for f in anim.frames:
        assert all(xy.shape[1] == 2 and as_set(xy) <= nodes for _, xy in f.walks)
        assert all(v.shape == (r.recording.n_nodes,) for v in f.fields.values())
    if planner in SEARCHES:
        assert [f.expanded for f in anim.frames][-1] == r.stats["expanded"]
    else:
        assert last.walks and set(last.fields) == set(FIELDS[planner])
    col, row = _best_pixel(anim, r.points)
    want = np.array([int(BEST_COLOR[i : i + 2], 16) for i in (1, 3, 5)])
    img = anim.rgba(-1)
    assert np.abs(img[row, col, :3].astype(int) - want).max() <= 12, img[row, col]


@pytest.mark.parametrize("planner", ["astar", "bc-aco"])
def test_gif_and_html_in_corner_mode(tmp_path, planner):
    r = plan(planner, "walks")
    n = len(frame_data(r, 5))
    gif, html = tmp_path / "run.gif", tmp_path / "run.html"
    animate(r, G20, gif, max_frames=5)
    with Image.open(gif) as image:
        assert image.n_frames == n
    animate(r, G20, html, max_frames=5)
    page = html.read_text()
    assert page.count("data:image/png;base64") == n
    assert "<script src" not in page and "https://" not in page and "http://" not in page
