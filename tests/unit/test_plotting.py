"""Grid figures: obstacles image, cell-boundary grid, path through cell centres, markers, overlays."""

from __future__ import annotations

import math

import numpy as np
import pytest

import bcaco
from bcaco.errors import InputError
from bcaco.planners.result import PlanResult, Status
from bcaco.viz.plotting import GRID_LINES_MAX, plot_result, save_plot

pytest.importorskip("matplotlib")

OCC = [
    [0, 0, 0, 0, 0],
    [0, 1, 1, 0, 0],
    [0, 0, 0, 1, 0],
]


def result(path, planner="bc-aco") -> PlanResult:
    p = np.asarray(path, dtype=float)
    length = float(np.hypot(*np.diff(p, axis=0).T).sum()) if len(p) > 1 else 0.0
    return PlanResult(
        status=Status.OK,
        path=tuple(map(tuple, path)),
        length=length,
        nodes=len(path),
        iterations=1,
        stable_iteration=1,
        history=(length,),
        time_s=0.0,
        time_to_stable_s=0.0,
        seed=0,
        params={},
        planner=planner,
        collision="strict",
        start=tuple(path[0]),
        goal=tuple(path[-1]),
    )


PATH = [(0, 0), (0, 3), (2, 4)]


def line(ax, gid):
    found = [ln for ln in ax.get_lines() if ln.get_gid() == gid]
    assert len(found) == 1, [ln.get_gid() for ln in ax.get_lines()]
    return found[0]


def test_map_image_black_obstacles_row0_on_top():
    grid = bcaco.GridMap(OCC)
    ax = plot_result(grid, result(PATH))
    assert len(ax.images) == 1
    img = ax.images[0]
    arr = np.asarray(img.get_array())
    assert arr.shape == (3, 5)
    assert np.array_equal(arr == 0.0, np.array(OCC, dtype=bool))  # 0 = black = obstacle
    assert img.get_cmap().name == "gray"
    assert tuple(img.get_extent()) == (0, 5, 3, 0)
    assert ax.get_ylim() == (3, 0) and ax.get_xlim() == (0, 5)  # row 0 at the top, cell units


def test_path_line_through_cell_centres_with_markers():
    ax = plot_result(bcaco.GridMap(OCC), result(PATH))
    ln = line(ax, "path0")
    assert np.allclose(ln.get_xdata(), [0.5, 3.5, 4.5])  # x = col + 0.5
    assert np.allclose(ln.get_ydata(), [0.5, 0.5, 2.5])  # y = row + 0.5
    assert ln.get_marker() not in (None, "None", "")
    start, goal = line(ax, "start"), line(ax, "goal")
    assert (start.get_xdata()[0], start.get_ydata()[0]) == (0.5, 0.5)
    assert (goal.get_xdata()[0], goal.get_ydata()[0]) == (4.5, 2.5)
    assert start.get_markerfacecolor() != goal.get_markerfacecolor()


def test_title_names_planner_length_and_nodes():
    r = result(PATH)
    ax = plot_result(bcaco.GridMap(OCC, name="tiny"), r)
    title = ax.get_title()
    assert "bc-aco" in title and f"{r.length:.4f}" in title and "3 nodes" in title and "tiny" in title


def test_grid_lines_only_on_small_maps():
    from matplotlib.collections import LineCollection

    small = plot_result(bcaco.GridMap(OCC), result(PATH))
    cols = [c for c in small.collections if isinstance(c, LineCollection)]
    assert len(cols) == 1 and len(cols[0].get_segments()) == (5 + 1) + (3 + 1)
    n = GRID_LINES_MAX + 20
    big = plot_result(bcaco.GridMap(np.zeros((n, n))), result([(0, 0), (n - 1, n - 1)]))
    assert not [c for c in big.collections if isinstance(c, LineCollection)]
    assert not [
        c
        for c in plot_result(bcaco.GridMap(OCC), PATH, show_grid=False).collections
        if isinstance(c, LineCollection)
    ]


def test_plain_path_and_array_inputs():
    grid = bcaco.GridMap(OCC)
    for path in (PATH, np.array(PATH)):
        ax = plot_result(grid, path)
        assert np.allclose(line(ax, "path0").get_xydata(), [[0.5, 0.5], [3.5, 0.5], [4.5, 2.5]])


def test_overlay_with_legend():
    grid = bcaco.GridMap(OCC)
    a, b = result(PATH, "bc-aco"), result([(0, 0), (2, 0), (2, 2), (1, 3), (2, 4)], "astar")
    ax = plot_result(grid, [a, b])
    assert len(line(ax, "path1").get_xdata()) == 5
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("bc-aco" in s for s in labels) and any("astar" in s for s in labels)
    ax = plot_result(grid, [a, b], labels=["mine", "ref"])
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "mine" in labels and "ref" in labels


def test_smoothed_curve_hook():
    curve = np.array([[0.5, 0.5], [2.0, 0.6], [3.2, 0.9], [4.5, 2.5]])
    ax = plot_result(bcaco.GridMap(OCC), result(PATH), smoothed=curve)
    assert np.allclose(line(ax, "smoothed0").get_xydata(), curve)
    assert ax.get_legend() is not None


def test_result_dict_input_draws_its_smoothed_points():
    from bcaco.results import result_to_dict

    d = result_to_dict(result(PATH), smoothed={"method": "lqs", "points": [[0.5, 0.5], [4.5, 2.5]]})
    ax = plot_result(bcaco.GridMap(OCC), d)
    assert np.allclose(line(ax, "path0").get_xdata(), [0.5, 3.5, 4.5])
    assert np.allclose(line(ax, "smoothed0").get_xydata(), [[0.5, 0.5], [4.5, 2.5]])


def test_no_path_result_still_marks_start_and_goal():
    r = PlanResult(
        status=Status.NO_PATH,
        path=(),
        length=math.inf,
        nodes=0,
        iterations=0,
        stable_iteration=0,
        history=(),
        time_s=0.0,
        time_to_stable_s=0.0,
        seed=None,
        params={},
        planner="astar",
        start=(0, 0),
        goal=(2, 4),
    )
    ax = plot_result(bcaco.GridMap(OCC), r)
    assert "no path" in ax.get_title()
    assert line(ax, "goal").get_xdata()[0] == 4.5


def test_existing_axes_is_used():
    ax0 = plot_result(bcaco.GridMap(OCC), None)
    ax1 = plot_result(bcaco.GridMap(OCC), result(PATH), ax=ax0)
    assert ax1 is ax0


def test_save_plot_png(tmp_path):
    out = save_plot(tmp_path / "fig.png", bcaco.GridMap(OCC), result(PATH))
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 1024


def test_save_plot_rejects_unknown_format(tmp_path):
    with pytest.raises(InputError, match="unknown image format"):
        save_plot(tmp_path / "fig.docx", bcaco.GridMap(OCC), result(PATH))
