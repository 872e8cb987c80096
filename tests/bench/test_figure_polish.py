"""Figure polish (issue 14 item 6), each point checked on the drawn figure: the ``plan --plot`` legend keys
the start and goal markers; ``--scene-plot`` panel (b) has a key for occupied / free / unknown; Fig. 5's
legend sits outside the map; the report's path grids have readable tick labels; the convergence curves of
one figure differ in colour and line style."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from matplotlib.colors import to_rgb

import bcaco
from bcaco.bench.store import Store
from bcaco.bench.summary import load
from bcaco.maps.pipeline import prepare
from bcaco.viz import plot_result, plot_scene, report_figures
from bcaco.viz.smoothing_figure import figure as fig5

G20 = bcaco.maps.literature("g20_classic")


def legend_texts(ax):
    leg = ax.get_legend()
    return [] if leg is None else [t.get_text() for t in leg.get_texts()]


def test_plot_of_one_result_keys_start_and_goal():
    res = bcaco.plan(G20, (0, 0), (19, 19), planner="astar", collision="touch")
    texts = legend_texts(plot_result(G20, res))
    assert "start" in texts and "goal" in texts and any(t.startswith("astar:") for t in texts)
    assert plot_result(G20, res, legend=False).get_legend() is None


def test_scene_plot_panel_b_has_a_key():
    scene = prepare("ros:tb3_sandbox", cell_size=0.1)
    fig = plot_scene(scene)
    assert legend_texts(fig.axes[1]) == ["occupied", "free", "unknown"]
    grid_fig = plot_scene(prepare(G20))
    assert legend_texts(grid_fig.axes[1]) == ["obstacle", "free"]


def test_fig5_legend_is_outside_the_map():
    res = bcaco.plan(G20, (0, 0), (19, 19), planner="astar", collision="touch")
    fig = fig5(G20, res)
    fig.canvas.draw()
    ax = fig.axes[0]
    box, leg = ax.get_window_extent(), ax.get_legend().get_window_extent()
    assert leg.y1 <= box.y0 + 1  # entirely below the axes: nothing of the map is hidden
    assert legend_texts(ax)[:1] == ["original path"]


@pytest.fixture
def captured(monkeypatch):
    figs = []
    real = report_figures.new_figure

    def keep(*a, **k):
        figs.append(real(*a, **k))
        return figs[-1]

    monkeypatch.setattr(report_figures, "new_figure", keep)
    return figs


def test_report_path_grids_have_readable_ticks(small_db, tmp_path, captured):
    with Store(small_db, readonly=True) as store:
        data = load(store)
    m = data.maps[0]
    assert report_figures.fig_paths(
        data, m, [r for r in data.rows if r.map_id == m["id"]], tmp_path / "p.png"
    )
    for ax in captured[0].axes:
        if ax.axison:
            assert all(t.get_fontsize() >= 8 for t in ax.get_xticklabels() + ax.get_yticklabels())


def test_convergence_curves_differ_in_colour_and_style(small_db, tmp_path, captured):
    with Store(small_db, readonly=True) as store:
        data = load(store)
    m = data.maps[0]
    rows = [r for r in data.rows if r.map_id == m["id"] and r.stochastic and r.successes]
    assert len(rows) >= 4
    assert report_figures.fig_convergence(data, m, rows, tmp_path / "c.png", "t")
    ax = captured[0].axes[0]
    means = [ln for ln in ax.get_lines() if ln.get_label().endswith("(mean)")]
    assert len(means) == len(rows)
    looks = [(ln.get_color(), ln.get_linestyle()) for ln in means]
    assert len(set(looks)) == len(looks)
    for a, b in itertools.combinations(means[: len(report_figures.CURVE_COLORS)], 2):
        dist = np.abs(np.subtract(to_rgb(a.get_color()), to_rgb(b.get_color()))).sum()
        assert dist > 0.35, (a.get_label(), b.get_label())  # no two near-identical hues (was purple/blue)
