"""The CLI's smoothing: ``--smooth``, ``--x-safe``, ``--trajectory``, the plot overlay, ``smooth-figure``."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import bcaco
from bcaco.cli.plan import SMOOTH_METHODS
from bcaco.maps import readers, registry
from bcaco.results import SMOOTHED_KEYS
from tests.helpers import assert_input_error
from tests.helpers import run_cli as run

MAP20 = "literature:g20_classic --start 0,0 --goal 19,19 --collision touch"
ROOM = "0 0 0 0 0\n0 1 1 1 0\n0 0 0 1 0\n1 1 0 1 0\n0 0 0 0 0\n"
WALL = "0 1 0\n0 1 0\n0 1 0\n"


def read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array([[float(v) for v in r] for r in rows[1:]]).reshape(-1, len(rows[0]))


@pytest.fixture
def room(tmp_path):
    p = tmp_path / "room.txt"
    p.write_text(ROOM)
    return p


def test_smooth_methods_are_listed():
    assert SMOOTH_METHODS == ("none", "lqs", "bspline")


@pytest.mark.parametrize("method", ["lqs", "bspline"])
def test_json_smoothed_field(capsys, method):
    code, out, err = run(capsys, "plan", MAP20, "--planner exact --json -", f"--smooth {method}")
    assert code == 0, err
    d = json.loads(out)
    sm = d["smoothed"]
    assert tuple(sm) == SMOOTHED_KEYS
    assert sm["method"] == method
    assert sm["points"][0] == [0.5, 0.5] and sm["points"][-1] == [19.5, 19.5]
    assert all(len(p) == 2 for p in sm["points"])
    assert sm["length"] < d["length"]
    assert isinstance(sm["collision_free"], bool) and sm["max_deviation"] > 0 and sm["max_curvature"] > 0
    # the JSON equals the Python API's answer
    grid = bcaco.maps.literature("g20_classic")
    res = bcaco.plan(grid, (0, 0), (19, 19), planner="exact", collision="touch")
    t = bcaco.smooth(res, grid, method)
    assert sm["length"] == pytest.approx(t.length) and sm["collision_free"] == t.collision_free
    assert np.allclose(sm["points"], t.points)
    if method == "lqs":
        assert sm["collision_free"] is True and sm["max_deviation"] <= 0.25


def test_smooth_none_is_null_and_summary_line(capsys, room):
    code, out, _ = run(capsys, "plan", room, "--start 0,0 --goal 4,4 --planner astar --json -")
    assert code == 0 and json.loads(out)["smoothed"] is None
    code, out, _ = run(capsys, "plan", room, "--start 0,0 --goal 4,4 --planner astar --smooth lqs")
    assert code == 0
    line = [ln for ln in out.splitlines() if ln.startswith("smoothed")]
    assert len(line) == 1 and "lqs: length" in line[0] and "collision-free yes" in line[0]
    code, out, _ = run(capsys, "plan", room, "--start 0,0 --goal 4,4 --planner astar")
    assert "smoothed" not in out


def test_x_safe_changes_the_curve(capsys, room):
    base = "--start 0,0 --goal 4,4 --planner astar --smooth lqs --json -"
    a = json.loads(run(capsys, "plan", room, base, "--x-safe 0.2")[1])["smoothed"]
    b = json.loads(run(capsys, "plan", room, base, "--x-safe 0.5")[1])["smoothed"]
    assert a["max_deviation"] < b["max_deviation"] <= 0.25
    assert a["length"] > b["length"]


@pytest.mark.parametrize("value", ["0", "-1", "abc", "nan", "inf", "''"])
def test_bad_x_safe_is_exit_2(capsys, room, value):
    code, out, err = run(
        capsys, "plan", room, "--start 0,0 --goal 4,4 --planner astar --smooth lqs", f"--x-safe {value}"
    )
    assert_input_error(code, err, "--x-safe", "positive number")
    assert out == ""


def test_bad_smooth_method_is_exit_2(capsys, room):
    code, _, err = run(capsys, "plan", room, "--start 0,0 --goal 4,4 --smooth spline")
    assert_input_error(code, err, "--smooth", "lqs")


def test_trajectory_without_smoothing_is_the_centre_polyline(capsys, room, tmp_path):
    out_csv = tmp_path / "traj.csv"
    code, _, err = run(capsys, "plan", room, "--start 0,0 --goal 4,4 --planner astar --trajectory", out_csv)
    assert code == 0, err
    header, table = read_csv(out_csv)
    assert header == ["x", "y", "heading_rad", "curvature"]
    res = bcaco.plan(bcaco.load_map(room), (0, 0), (4, 4), planner="astar")
    assert np.array_equal(table[:, :2], res.points_array())
    turning = np.isinf(table[:, 3])
    assert turning.any() and (table[~turning, 3] == 0).all()
    d = np.diff(res.points_array(), axis=0)
    assert np.allclose(table[:-1, 2], np.arctan2(d[:, 1], d[:, 0]))


def test_trajectory_with_smoothing_and_world_frame(capsys, monkeypatch, tmp_path):
    """A map with a resolution (registered reader for a test-only extension): world columns are written."""
    src = tmp_path / "lab.resmap"
    src.write_text(ROOM)

    def reader(path, **_):
        g = readers.read_txt(path.with_suffix(".txt") if path.suffix != ".txt" else path)
        return g.with_(resolution=0.05, origin=(1.0, -2.0, 0.0), name="lab")

    (tmp_path / "lab.txt").write_text(ROOM)
    monkeypatch.setitem(registry.READERS, ".resmap", reader)
    out_csv = tmp_path / "t.csv"
    code, out, err = run(
        capsys,
        "plan",
        src,
        "--start 0,0 --goal 4,4 --planner theta-star --smooth lqs --json - --trajectory",
        out_csv,
    )
    assert code == 0, err
    sm = json.loads(out)["smoothed"]
    header, table = read_csv(out_csv)
    assert header == ["x", "y", "heading_rad", "curvature", "x_m", "y_m", "yaw_rad"]
    assert np.allclose(table[:, :2], sm["points"])
    assert np.allclose(table[:, 4], 1.0 + 0.05 * table[:, 0])
    assert np.allclose(table[:, 5], -2.0 + 0.05 * (5 - table[:, 1]))
    assert np.allclose(np.exp(1j * table[:, 6]), np.exp(-1j * table[:, 2]))  # yaw = -heading
    assert np.isfinite(table[:, 3]).all()  # every corner smoothed: no sharp point


def test_trajectory_errors_and_no_path(capsys, tmp_path, room):
    code, _, err = run(
        capsys, "plan", room, "--start 0,0 --goal 4,4 --trajectory", tmp_path / "nope" / "t.csv"
    )
    assert_input_error(code, err, "trajectory file", "does not exist")
    wall = tmp_path / "wall.txt"
    wall.write_text(WALL)
    out_csv = tmp_path / "t.csv"
    code, out, _ = run(
        capsys, "plan", wall, "--start 0,0 --goal 0,2 --smooth lqs --json - --trajectory", out_csv
    )
    assert code == 3
    assert json.loads(out)["smoothed"] is None
    header, table = read_csv(out_csv)
    assert header == ["x", "y", "heading_rad", "curvature"] and len(table) == 0


def test_start_equals_goal(capsys, room, tmp_path):
    out_csv = tmp_path / "t.csv"
    code, out, _ = run(
        capsys, "plan", room, "--start 2,2 --goal 2,2 --smooth lqs --json - --trajectory", out_csv
    )
    assert code == 0
    sm = json.loads(out)["smoothed"]
    assert sm["points"] == [[2.5, 2.5]] and sm["length"] == 0.0 and sm["collision_free"] is True
    assert read_csv(out_csv)[1].tolist() == [[2.5, 2.5, 0.0, 0.0]]


def test_plot_draws_the_smoothed_curve(capsys, monkeypatch, room, tmp_path):
    from bcaco.viz import plotting

    seen = {}
    real = plotting.save_plot

    def spy(path, grid, result=None, **kw):
        seen.update(kw)
        return real(path, grid, result, **kw)

    monkeypatch.setattr(plotting, "save_plot", spy)
    png = tmp_path / "p.png"
    code, out, _ = run(
        capsys, "plan", room, "--start 0,0 --goal 4,4 --planner astar --smooth lqs --json - --plot", png
    )
    assert code == 0 and png.stat().st_size > 0
    assert np.allclose(seen["smoothed"], json.loads(out)["smoothed"]["points"])
    assert seen["smoothed_label"] == "LQ-S B-spline"
    seen.clear()
    code, _, _ = run(capsys, "plan", room, "--start 0,0 --goal 4,4 --planner astar --plot", png)
    assert code == 0 and "smoothed" not in seen


def test_smooth_figure_command(capsys, tmp_path):
    fig, js = tmp_path / "fig5.png", tmp_path / "fig5.json"
    code, out, err = run(capsys, "smooth-figure --out", fig, "--json", js)
    assert code == 0, err
    assert fig.stat().st_size > 10_000
    rows = {r["method"]: r for r in json.loads(js.read_text())["rows"]}
    assert rows["bspline"]["max_deviation"] > 5 * rows["lqs"]["max_deviation"]
    assert rows["lqs"]["collision_free"] and not rows["bspline"]["collision_free"]
    assert "lqs" in out and "bspline" in out and str(fig) in out
    assert rows["lqs"]["max_deviation"] == pytest.approx(0.1278, abs=5e-4)


def test_smooth_figure_bad_input(capsys, tmp_path, room):
    code, _, err = run(capsys, "smooth-figure", room, "--out", tmp_path / "f.png")
    assert_input_error(code, err, "--start and --goal")
    code, _, err = run(capsys, "smooth-figure --out", tmp_path / "f.xyz")
    assert_input_error(code, err, "unknown image format")
    code, _, err = run(capsys, "smooth-figure --x-safe 0 --out", tmp_path / "f.png")
    assert_input_error(code, err, "--x-safe")
    code, out, err = run(
        capsys, "smooth-figure", room, "--start 0,0 --goal 4,4 --planner astar --out", tmp_path / "g.png"
    )
    assert code == 0, err
    assert "collision=strict" in out  # not a literature map: the plan command's default rule
    lqs_row = next(ln for ln in out.splitlines() if ln.startswith("lqs"))
    assert float(lqs_row.split()[3]) <= 0.25  # max deviation <= x_safe / 2
