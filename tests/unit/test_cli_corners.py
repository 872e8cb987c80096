"""``bcaco plan`` in corner mode (``--vertices corners``): the options, the summary, and every output.

Each output runs the real command in-process (:func:`tests.helpers.run_cli`) and is compared with the
library's own answer for the same query: the JSON's points are ``bcaco.plan(...).points``, the world
outputs (``--trajectory``, ``--poses``, ``--path-bag``) are those points in metres on a map whose resolution
(0.5 m, origin 0) makes every figure exact, and the smoothed trajectory is ``bcaco.smooth``'s, checked by
the exact validator under the map's rule.
"""

from __future__ import annotations

import csv
import io
import json

import numpy as np
import pytest
import yaml
from PIL import Image

import bcaco
from bcaco.cli.plan import SUMMARY_PATH_MAX, format_summary
from bcaco.cli.run_notes import needs_kernels, reference_planner, warn_if_far_above
from bcaco.geometry.points import Point
from bcaco.planners.base import PLANNERS
from bcaco.results import read_json
from bcaco.smoothing.corner_paths import polyline_free
from tests.helpers import assert_input_error
from tests.helpers import run_cli as run

G20 = bcaco.maps.literature("g20_classic")
CORNERS = "literature:g20_classic --vertices corners"
#: A 6x8 room (x 0..8, y 0..6) with two blocks; at --resolution 0.5 each point is an exact number of metres.
ROOM = (
    "0 0 0 0 0 0 0 0\n0 1 1 0 0 0 0 0\n0 1 1 0 0 1 1 0\n0 0 0 0 0 1 1 0\n0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0\n"
)
RES = 0.5


@pytest.fixture
def room(tmp_path):
    p = tmp_path / "room.txt"
    p.write_text(ROOM)
    return p


def room_grid() -> bcaco.GridMap:
    occ = np.array([[int(v) for v in line.split()] for line in ROOM.splitlines()], dtype=bool)
    return bcaco.GridMap(occ, resolution=RES, origin=(0.0, 0.0, 0.0))


def metres(xy) -> tuple[float, float]:
    """A room point (x, y) in world metres: (0.5 x, 0.5 (6 - y)); exact for these numbers."""
    return (RES * xy[0], RES * (6 - xy[1]))


def plan_json(capsys, *args):
    code, out, err = run(capsys, "plan", *args, "--json -")
    assert code == 0, err
    return json.loads(out)


# -- options ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("rule", ["touch", "gppc"])
def test_json_points_are_the_library_results(capsys, rule):
    d = plan_json(capsys, CORNERS, f"--collision {rule} --planner exact --start-point 0,0 --goal-point 20,20")
    r = bcaco.plan(G20, Point(0, 0), Point(20, 20), planner="exact", vertices="corners", collision=rule)
    assert d["vertices"] == "corners" and d["collision"] == rule and d["path"] == []
    assert d["points"] == [list(p) for p in r.points] and d["length"] == r.length
    assert d["start_point"] == [0.0, 0.0] and d["goal_point"] == [20.0, 20.0]
    assert d["start"] is None and d["goal"] is None  # lattice points, no cell centres


def test_the_default_rule_follows_the_vertices(capsys):
    corners = plan_json(capsys, CORNERS, "--planner exact --start-point 0,0 --goal-point 20,20")
    assert corners["collision"] == "gppc"
    assert corners["points"] == plan_json(capsys, CORNERS, "--collision gppc --planner exact "
                                          "--start-point 0,0 --goal-point 20,20")["points"]  # fmt: skip
    centres = plan_json(capsys, "literature:g20_classic --planner exact --start 0,0 --goal 19,19")
    assert centres["collision"] == "strict"


def test_a_cell_means_its_centre_in_corner_mode(capsys):
    d = plan_json(capsys, CORNERS, "--collision touch --planner exact --start 0,0 --goal 19,19")
    assert d["start_point"] == [0.5, 0.5] and d["goal_point"] == [19.5, 19.5]
    assert d["start"] == [0, 0] and d["goal"] == [19, 19]
    assert d["length"] == pytest.approx(28.5173, abs=1e-4)  # the continuous optimum of the paper's map


def test_a_point_in_centre_mode_must_be_a_centre(capsys):
    d = plan_json(capsys, "literature:g20_classic --planner astar --start-point 0.5,0.5 --goal 19,19")
    cells = plan_json(capsys, "literature:g20_classic --planner astar --start 0,0 --goal 19,19")
    assert d["vertices"] == "centres" and d["path"] == cells["path"] and d["start"] == [0, 0]
    code, _, err = run(capsys, "plan literature:g20_classic --start-point 0,0 --goal 19,19")
    assert_input_error(code, err, "start Point(0, 0) is not a cell centre", "vertices=corners")


@pytest.mark.parametrize(
    ("args", "fragments"),
    [
        (
            "literature:g20_classic --collision gppc --start 0,0 --goal 19,19",
            ["gppc applies to vertices=corners"],
        ),
        (
            f"{CORNERS} --collision strict --start 0,0 --goal 19,19",
            ["collision=strict does not apply to vertices=corners"],
        ),
        (f"{CORNERS} --collision gppc --start-point 1.5,1.5 --goal 19,19", ["start", "inside an obstacle"]),
        (
            f"{CORNERS} --collision gppc --start-point 0,0 --goal-point 21,3",
            ["goal", "outside the 20x20 map"],
        ),
        (f"{CORNERS} --collision gppc --start-point=-1,0 --goal 3,3", ["start", "outside the 20x20 map"]),
        (f"{CORNERS} --collision gppc --start-point -1,0 --goal 3,3", ["needs '='", "--start-point=-1,0"]),
        (f"{CORNERS} --collision gppc --start-point 0,0 --start 1,1 --goal 3,3", ["not allowed with"]),
        (f"{CORNERS} --collision gppc --start-point 0,x --goal 3,3", ["a point X,Y in grid units"]),
    ],
)
def test_bad_corner_input_is_one_line(capsys, args, fragments):
    code, _, err = run(capsys, "plan", args)
    assert_input_error(code, err, *fragments)


def test_world_points_map_to_points_without_snapping(capsys, room):
    args = f"{room} --resolution {RES} --vertices corners --collision gppc --planner exact"
    d = plan_json(capsys, args, "--start-world 0.3,2.75 --goal-world 3.75,0.5")
    assert d["start_point"] == [Point(0.6, 0.5).x, 0.5] and d["goal_point"] == [7.5, 5.0]
    assert d["points"][0] == d["start_point"] and d["points"][-1] == d["goal_point"]
    r = bcaco.plan(room_grid(), Point(0.6, 0.5), Point(7.5, 5), planner="exact", vertices="corners",
                   collision="gppc")  # fmt: skip
    assert d["points"] == [list(p) for p in r.points]
    centres = plan_json(
        capsys, f"{room} --resolution {RES} --planner exact --start-world 0.3,2.75 --goal 5,7"
    )
    assert centres["start"] == [0, 0]  # centre mode: the cell under the world point, as before
    code, out, err = run(capsys, "plan", args, "--start-world 0.3,2.75 --goal-world 3.75,0.5")
    assert code == 0, err  # 0.6 is held as 0.600006103515625 (2^-16 grid units): the summary shows 0.6
    assert out.splitlines()[0].endswith("start (0.6, 0.5), goal (7.5, 5)")
    code, _, err = run(capsys, "plan", args, "--start-world 4.5,1 --goal 0,0")
    assert_input_error(code, err, "--start-world (4.5, 1) m is outside the map", "x in [0, 4]")


def test_the_summary_shows_points(capsys):
    code, out, err = run(
        capsys, "plan", CORNERS, "--collision touch --planner exact --start-point 0,0 --goal 19,19"
    )
    assert code == 0, err
    r = bcaco.plan(G20, Point(0, 0), (19, 19), planner="exact", vertices="corners", collision="touch")
    lines = out.splitlines()
    head = "map               g20_classic 20x20, collision=touch, vertices=corners"
    assert lines[0] == f"{head}, start (0, 0), goal (19.5, 19.5)"
    shown = " ".join(f"({x:g}, {y:g})" for x, y in r.points)  # integers and halves
    assert f"points            {shown}" in lines
    assert not any(line.startswith("path ") for line in lines)


def test_a_long_point_list_is_elided_like_a_path():
    grid = bcaco.GridMap(np.zeros((60, 60), dtype=bool))
    r = bcaco.plan(grid, Point(0, 0), Point(0, 55), planner="astar", vertices="corners", collision="gppc")
    assert len(r.points) > SUMMARY_PATH_MAX
    text = format_summary(r, grid)
    line = next(t for t in text.splitlines() if t.startswith("points"))
    more = len(r.points) - SUMMARY_PATH_MAX
    assert f"... {more} more (all in --json) ..." in line
    assert line.split()[1:3] == ["(0,", "0)"] and line.endswith("(0, 55)")


def test_the_reference_plans_with_the_same_vertices_rule_and_points():
    r = bcaco.plan(G20, Point(0, 0), Point(20, 20), planner="bc-aco", vertices="corners", collision="gppc",
                   seed=0, iterations=5)  # fmt: skip
    assert reference_planner(PLANNERS["bc-aco"], corners=True) == "theta-star"
    ref = bcaco.plan(
        G20, Point(0, 0), Point(20, 20), planner="theta-star", vertices="corners", collision="gppc"
    )
    assert warn_if_far_above(r, G20, "theta-star", None) == r.length / ref.length


def test_no_kernels_for_the_same_point():
    same = bcaco.make_problem(G20, Point(0.25, 0.5), Point(0.25, 0.5), "gppc", vertices="corners")
    other = bcaco.make_problem(G20, Point(0.25, 0.5), Point(0.5, 0.5), "gppc", vertices="corners")
    assert same.start == same.goal and not needs_kernels(same, PLANNERS["exact"], {})
    assert other.start == other.goal and needs_kernels(other, PLANNERS["exact"], {})


# -- outputs ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("planner", ["astar", "bc-aco"])
def test_animate_writes_the_run_at_the_points(capsys, tmp_path, planner):
    out, js = tmp_path / "run.html", tmp_path / "r.json"
    params = "--param iterations=6" if planner == "bc-aco" else ""
    code, stdout, err = run(
        capsys, "plan", CORNERS,
        f"--planner {planner} --start-point 0,0 --goal 19,19 --seed 3 {params} --animate {out} --json {js}",
    )  # fmt: skip
    assert code == 0, err
    frames = out.read_text().count("data:image/png;base64")
    assert frames > 1 and (planner != "bc-aco" or frames == 6)  # a colony: one frame an iteration
    assert f"animation         {out} ({frames} frames)" in stdout
    kw = {"iterations": 6} if planner == "bc-aco" else {}
    want = bcaco.plan(G20, Point(0, 0), (19, 19), planner=planner, vertices="corners", seed=3, **kw)
    assert [tuple(p) for p in json.loads(js.read_text())["points"]] == list(want.points)


def test_plot_draws_the_points(capsys, tmp_path):
    png = tmp_path / "corners.png"
    code, out, err = run(
        capsys,
        "plan",
        CORNERS,
        f"--collision gppc --planner exact --start-point 0,0 --goal 19,19 --plot {png}",
    )
    assert code == 0, err
    assert f"plot              {png}" in out
    assert Image.open(png).size[0] > 500
    from bcaco.viz.plotting import plot_result

    r = bcaco.plan(G20, Point(0, 0), (19, 19), planner="exact", vertices="corners", collision="gppc")
    ax = plot_result(G20, r)
    lines = {line.get_gid(): line for line in ax.get_lines()}
    assert np.array_equal(lines["path0"].get_xydata(), r.points_array())
    assert tuple(lines["start"].get_xydata()[0]) == (0.0, 0.0) and tuple(lines["goal"].get_xydata()[0]) == (
        19.5,
        19.5,
    )
    grid_lines = next(c for c in ax.collections if c.get_gid() == "grid")
    assert grid_lines.get_colors()[0][0] == pytest.approx(0.45)  # darker than centre mode's 0.6
    d = json.loads(json.dumps(bcaco.results.result_to_dict(r)))  # a JSON result draws the same
    assert np.array_equal(plot_result(G20, d).get_lines()[0].get_xydata(), r.points_array())


def test_repr_png_of_a_corner_result(tmp_path):
    r = bcaco.plan(G20, Point(0, 0), Point(20, 20), planner="exact", vertices="corners", collision="touch")
    assert Image.open(io.BytesIO(r._repr_png_())).size[0] > 100
    bcaco.results.write_json(tmp_path / "r.json", bcaco.results.result_to_dict(r))
    back = read_json(tmp_path / "r.json")  # no map: the points' bounding box, x and y up to 20
    assert back.points == r.points and Image.open(io.BytesIO(back._repr_png_())).size[0] > 100
    t = bcaco.smooth(r, G20, "lqs")
    assert np.array_equal(t.path_xy, r.points_array())
    assert Image.open(io.BytesIO(t._repr_png_())).size[0] > 100


@pytest.mark.parametrize("rule", ["touch", "gppc"])
@pytest.mark.parametrize("method", ["lqs", "bspline"])
def test_smooth_takes_the_points_under_the_maps_rule(capsys, rule, method):
    args = (
        f"{CORNERS} --collision {rule} --planner astar --start-point 0,0 --goal-point 20,20 --smooth {method}"
    )
    d = plan_json(capsys, args)
    r = bcaco.plan(G20, Point(0, 0), Point(20, 20), planner="astar", vertices="corners", collision=rule)
    t = bcaco.smooth(r, G20, method)
    sm = d["smoothed"]
    assert sm["points"] == t.points.tolist() and sm["collision_free"] is t.collision_free
    assert sm["points"][0] == [0.0, 0.0] and sm["points"][-1] == [20.0, 20.0]
    # the verdict is the exact validator's on the points written (they are held to 2^-16 grid units)
    v = bcaco.validate_points(G20.occupancy, sm["points"], rule)
    assert t.collision_free is (v is None or v.kind == "too_close")
    if method == "lqs":
        assert t.collision_free and t.length <= r.length
        assert {c.status for c in t.corners} >= {
            "sharp",
            "smoothed",
        }  # obstacle corners sharp, free bends not
        assert all("collides" in c.reasons for c in t.corners if c.status == "sharp")


def test_an_lqs_corner_at_an_obstacle_corner_stays_sharp():
    r = bcaco.plan(G20, Point(0, 0), Point(20, 20), planner="exact", vertices="corners", collision="gppc")
    t = bcaco.smooth(r, G20, "lqs")
    assert t.collision_free and len(t.corners) == len(r.points) - 2
    assert all(c.status == "sharp" and c.x_safe == 0.0 for c in t.corners)  # every bend wraps an obstacle
    assert t.points.tolist() == [list(p) for p in r.points] and t.length == pytest.approx(r.length)


def test_the_check_is_the_corner_rule():
    occ = np.array([[0, 1, 0], [0, 1, 0], [0, 0, 0]], dtype=bool)
    wall = [(1.0, 0.0), (1.0, 2.0)]  # along a wall's side: one blocked cell and one free beside each edge
    assert polyline_free(occ, wall, "touch") and polyline_free(occ, wall, "gppc")
    between = np.array([[0, 1, 1], [0, 0, 0]], dtype=bool)
    edge = [(1.0, 0.0), (3.0, 0.0)]  # the map's border above two blocked cells
    assert polyline_free(between, edge, "touch") and not polyline_free(between, edge, "gppc")
    double = np.array([[1, 0], [0, 1]], dtype=bool)
    through = [(0.0, 2.0), (2.0, 0.0)]  # through the double corner (1, 1)
    assert polyline_free(double, through, "touch") and not polyline_free(double, through, "gppc")
    inside = [(0.5, 0.5), (1.5, 1.5)]
    assert not polyline_free(double, inside, "touch")
    # samples closer than GPPC's 0.01 are no collision; each short segment is checked on its own
    free = np.zeros((3, 3), dtype=bool)
    dense = [(0.5, 0.5), (0.504, 0.5), (0.508, 0.503), (2.5, 2.5)]
    assert bcaco.validate_points(free, dense, "gppc").kind == "too_close"
    assert polyline_free(free, dense, "gppc") and polyline_free(free, dense, "touch")
    bad = [(0.5, 0.5), (0.504, 0.5), (1.5, 1.5)]
    assert not polyline_free(np.array([[0, 0], [0, 1]], dtype=bool), bad, "gppc")


def test_trajectory_csv_is_the_points_in_metres(capsys, tmp_path, room):
    csv_path = tmp_path / "traj.csv"
    args = f"{room} --resolution {RES} --vertices corners --collision gppc --planner exact"
    d = plan_json(capsys, args, f"--start-point 0,0 --goal-point 8,5.5 --trajectory {csv_path}")
    with open(csv_path, newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["x", "y", "heading_rad", "curvature", "x_m", "y_m", "yaw_rad"]
    table = np.array([[float(v) for v in row] for row in rows[1:]])
    assert table[:, :2].tolist() == d["points"]  # without --smooth: the polyline of the points
    assert tuple(table[0, 4:6]) == metres((0, 0)) == (0.0, 3.0)  # the start point in metres, exactly
    assert tuple(table[-1, 4:6]) == metres((8, 5.5)) == (4.0, 0.25)
    assert table[:, 4:6].tolist() == d["path_world"]


def test_poses_yaml_are_the_points_in_metres(capsys, tmp_path, room):
    poses = tmp_path / "path.yaml"
    args = f"{room} --resolution {RES} --vertices corners --collision touch --planner theta-star"
    d = plan_json(capsys, args, f"--start-world 0,3 --goal-world 4,0.25 --poses {poses}")
    msg = yaml.safe_load(poses.read_text())
    xy = [[p["pose"]["position"]["x"], p["pose"]["position"]["y"]] for p in msg["poses"]]
    assert msg["header"]["frame_id"] == "map" and xy == d["path_world"]
    assert xy[0] == list(metres((0, 0))) and xy[-1] == list(metres((8, 5.5)))
    assert [metres(p) for p in d["points"]] == [tuple(p) for p in xy]


def test_path_bag_holds_the_points(capsys, tmp_path, room):
    pytest.importorskip("rosbags", reason="rosbags (the 'bags' extra) is not installed")
    from bcaco.maps.bags import read_path_bag

    bag = tmp_path / "plan.mcap"
    args = f"{room} --resolution {RES} --vertices corners --collision gppc --planner exact --smooth lqs"
    d = plan_json(capsys, args, f"--start-point 0,0 --goal-point 8,5.5 --path-bag {bag}")
    path = read_path_bag(bag, "/plan")
    assert path.frame_id == "map" and path.xy.tolist() == d["path_world"]
    smoothed = read_path_bag(bag, "/plan_smoothed")
    assert smoothed.xy.tolist() == [list(metres(p)) for p in d["smoothed"]["points"]]


def test_prune_prunes_the_points(capsys):
    args = f"{CORNERS} --collision gppc --planner astar --start-point 0,0 --goal-point 20,20"
    d = plan_json(capsys, args, "--prune")
    r = bcaco.plan(
        G20, Point(0, 0), Point(20, 20), planner="astar", vertices="corners", collision="gppc", prune=True
    )
    full = bcaco.plan(G20, Point(0, 0), Point(20, 20), planner="astar", vertices="corners", collision="gppc")
    assert d["points"] == [list(p) for p in r.points] and d["stats"]["pruned"] is True
    assert d["stats"]["unpruned_nodes"] == len(full.points) > len(r.points) and d["length"] < full.length
    assert bcaco.validate_points(G20.occupancy, d["points"], "gppc") is None


def test_scene_plot_draws_the_points_in_metres(capsys, tmp_path, room):
    out = tmp_path / "scene.png"
    args = f"{room} --resolution {RES} --vertices corners --collision gppc --planner exact"
    code, text, err = run(capsys, "plan", args, f"--start-point 0,0 --goal-point 8,5.5 --scene-plot {out}")
    assert code == 0, err
    assert f"scene plot        {out}" in text and Image.open(out).size[0] > 500
    from bcaco.maps.pipeline import prepare
    from bcaco.viz.scene_plot import plot_scene

    scene = prepare(room_grid())
    r = bcaco.plan(
        scene.grid, Point(0, 0), Point(8, 5.5), planner="exact", vertices="corners", collision="gppc"
    )
    panel = plot_scene(scene, r).axes[3]
    drawn = {line.get_label(): line.get_xydata() for line in panel.get_lines()}
    assert np.array_equal(drawn[f"exact {r.length * RES:.2f} m"], [metres(p) for p in r.points])
    assert tuple(drawn["start"][0]) == metres((0, 0)) and tuple(drawn["goal"][0]) == metres((8, 5.5))


def test_smoothing_corner_points_checks_its_input():
    r = bcaco.plan(G20, Point(0, 0), Point(20, 20), planner="exact", vertices="corners", collision="gppc")
    with pytest.raises(bcaco.InputError, match="collision=strict does not apply to vertices=corners"):
        bcaco.smooth(r, G20, collision="strict")
    t = bcaco.smooth(r.points, G20, vertices="corners")  # bare points: gppc, as bcaco validate's default
    assert t.collision == "gppc" and t.points.tolist() == bcaco.smooth(r, G20).points.tolist()
    with pytest.raises(bcaco.InputError, match=r"path point 1 \(21, 3\) is outside the 20x20 map"):
        bcaco.smooth([(0, 0), (21, 3)], G20, vertices="corners")
    with pytest.raises(bcaco.InputError, match="points are all the same"):
        bcaco.smooth([(1, 1), (1, 1)], G20, vertices="corners")
    with pytest.raises(bcaco.InputError, match="vertices must be centres or corners"):
        bcaco.smooth(r, G20, vertices="edges")
