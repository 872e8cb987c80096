"""``bcaco plan`` on real maps (world start/goal, --robot-radius, --poses, --scene-plot, path_world) and
``bcaco convert``; every bad input gives one ``error:`` line and exit code 2. In-process via
``bcaco.cli.main``."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import yaml

from bcaco.maps import GridMap, load_map, read_ros_yaml
from bcaco.maps.map_server import write_ros_map
from bcaco.maps.pipeline import prepare
from bcaco.maps.world import headings, poses_from_points
from tests.helpers import assert_input_error
from tests.helpers import run_cli as run

TB3 = "plan ros:tb3_sandbox --cell-size 0.1 --robot-radius 0.1 --start-world=-2.0,-0.5 --goal-world=2.0,0.5"


def test_plan_tb3_to_poses_and_world_path(tmp_path, capsys):
    poses, js, fig = tmp_path / "path.yaml", tmp_path / "r.json", tmp_path / "scene.png"
    code, out, err = run(capsys, TB3, f"--planner theta-star --poses {poses} --json {js} --scene-plot {fig}")
    assert code == 0, err
    assert "robot radius 0.1 m" in out and "poses" in out and "scene plot" in out
    data = json.loads(js.read_text())
    grid = prepare("ros:tb3_sandbox", cell_size=0.1, robot_radius=0.1).grid
    assert data["start"] == list(grid.world_to_cell((-2.0, -0.5)))
    assert data["goal"] == list(grid.world_to_cell((2.0, 0.5)))
    world = np.asarray(data["path_world"])
    expected = [grid.cell_to_world(tuple(c)) for c in data["path"]]
    assert world == pytest.approx(np.asarray(expected))
    assert data["length_m"] == pytest.approx(data["length"] * 0.1)
    msg = yaml.safe_load(poses.read_text())
    assert msg["header"]["frame_id"] == "map"
    pts = [(p["pose"]["position"]["x"], p["pose"]["position"]["y"]) for p in msg["poses"]]
    assert np.asarray(pts) == pytest.approx(world, abs=1e-8)  # no smoothing: the path's centres
    for i, p in enumerate(msg["poses"]):
        assert p["header"]["frame_id"] == "map" and p["pose"]["position"]["z"] == 0.0
        q = p["pose"]["orientation"]
        assert q["x"] == 0.0 and q["y"] == 0.0
        assert q["z"] ** 2 + q["w"] ** 2 == pytest.approx(1.0)
        yaw = 2 * math.atan2(q["z"], q["w"])
        j = min(i, len(pts) - 2)  # the segment leaving the pose (the last pose: the one arriving)
        seg = math.atan2(pts[j + 1][1] - pts[j][1], pts[j + 1][0] - pts[j][0])
        assert math.cos(yaw - seg) == pytest.approx(1.0)
    assert fig.stat().st_size > 10_000


def test_poses_use_the_smoothed_trajectory(tmp_path, capsys):
    poses, js = tmp_path / "p.yaml", tmp_path / "r.json"
    code, _, err = run(capsys, TB3, f"--planner theta-star --smooth lqs --poses {poses} --json {js}")
    assert code == 0, err
    data = json.loads(js.read_text())
    grid = prepare("ros:tb3_sandbox", cell_size=0.1, robot_radius=0.1).grid
    smoothed = grid.points_to_world(np.asarray(data["smoothed"]["points"]))
    msg = yaml.safe_load(poses.read_text())
    pts = np.array([(p["pose"]["position"]["x"], p["pose"]["position"]["y"]) for p in msg["poses"]])
    assert pts == pytest.approx(smoothed, abs=1e-8)


def test_no_path_writes_empty_poses(tmp_path, capsys):
    write_ros_map(GridMap([[0, 1, 0]], resolution=0.1, origin=(1.0, 1.0)), tmp_path / "wall.yaml")
    poses = tmp_path / "p.yaml"
    code, _, err = run(capsys, f"plan {tmp_path / 'wall.yaml'} --start 0,0 --goal 0,2 --poses {poses}")
    assert code == 3, err
    msg = yaml.safe_load(poses.read_text())
    assert msg["header"]["frame_id"] == "map" and msg["poses"] == []


def test_headings_are_in_the_ros_frame():
    # y up: a move to the row above (smaller row) is +y, yaw +90°
    g = GridMap([[0, 0], [0, 0]], resolution=1.0)
    msg = poses_from_points([(0.5, 1.5), (0.5, 0.5), (1.5, 0.5), (1.5, 0.5)], g)
    yaws = [
        2 * math.atan2(p["pose"]["orientation"]["z"], p["pose"]["orientation"]["w"]) for p in msg["poses"]
    ]
    assert yaws == pytest.approx([math.pi / 2, 0.0, 0.0, 0.0])
    assert headings(np.array([[0.0, 0.0]])).tolist() == [0.0]


def test_path_world_is_null_without_resolution(tmp_path, capsys):
    js = tmp_path / "r.json"
    code, _, err = run(
        capsys, "plan literature:g20_classic --start 0,0 --goal 19,19 --planner astar", f"--json {js}"
    )
    assert code == 0, err
    assert json.loads(js.read_text())["path_world"] is None


def test_plan_image_with_resolution_and_cells(tmp_path, capsys):
    from PIL import Image

    img = np.full((40, 60), 255, dtype=np.uint8)
    img[10:30, 28:32] = 0  # a wall in the middle
    Image.fromarray(img, mode="L").save(tmp_path / "plan.png")
    js = tmp_path / "r.json"
    code, out, err = run(
        capsys,
        f"plan {tmp_path / 'plan.png'} --resolution 0.05 --cells 30 --start 10,2 --goal 10,27",
        f"--planner theta-star --json {js}",
    )
    assert code == 0, err
    data = json.loads(js.read_text())
    assert data["path_world"] is not None and data["length_m"] == pytest.approx(data["length"] * 0.1)
    # without a resolution: cells, no world path, and the scene figure in pixel units
    fig = tmp_path / "scene.png"
    code, out, err = run(
        capsys,
        f"plan {tmp_path / 'plan.png'} --cells 30 --robot-radius 1 --start 10,2 --goal 10,27",
        f"--planner theta-star --json {js} --scene-plot {fig}",
    )
    assert code == 0, err
    assert json.loads(js.read_text())["path_world"] is None and fig.stat().st_size > 5_000
    assert "robot radius 1 cells" in out


def test_convert_yaml_round_trip(tmp_path, capsys):
    out = tmp_path / "coarse.yaml"
    code, stdout, err = run(capsys, f"convert ros:tb3_sandbox --cell-size 0.1 --robot-radius 0.1 --out {out}")
    assert code == 0, err
    assert "wrote" in stdout and (tmp_path / "coarse.pgm").exists()
    expected = prepare("ros:tb3_sandbox", cell_size=0.1, robot_radius=0.1).grid
    back = read_ros_yaml(out)
    assert back == expected.with_(name="coarse")
    code, _, err = run(capsys, f"convert ros:tb3_sandbox --cells 64 --out {tmp_path / 'c.txt'}")
    assert code == 0, err
    txt = load_map(tmp_path / "c.txt")
    assert txt.shape == (64, 64)
    assert np.array_equal(txt.occupancy, prepare("ros:tb3_sandbox", cells=64).grid.occupancy)


def test_convert_image_otsu(tmp_path, capsys):
    from PIL import Image

    rng = np.random.default_rng(3)
    img = np.where(rng.random((30, 30)) < 0.2, 40, 220).astype(np.uint8)
    Image.fromarray(img, mode="L").save(tmp_path / "i.png")
    out = tmp_path / "i.yaml"
    code, _, err = run(capsys, f"convert {tmp_path / 'i.png'} --threshold otsu --resolution 0.1 --out {out}")
    assert code == 0, err
    assert np.array_equal(read_ros_yaml(out).occupancy, img < 128)


# -- bad input ------------------------------------------------------------------------------------------


def write_ros(tmp_path, text: str, image: bool = True):
    if image:
        (tmp_path / "m.pgm").write_bytes(b"P5\n2 1\n255\n" + bytes([0, 254]))
    (tmp_path / "m.yaml").write_text(text, encoding="utf-8")
    return tmp_path / "m.yaml"


@pytest.mark.parametrize(
    "text, image, needles",
    [
        ("resolution: 0.05\norigin: [0, 0, 0]\n", True, ["no 'image'"]),
        ("image: m.pgm\norigin: [0, 0, 0]\n", True, ["no 'resolution'"]),
        ("image: m.pgm\nresolution: 0.05\n", False, ["m.pgm", "not found"]),
    ],
)
def test_bad_yaml_in_the_cli(tmp_path, capsys, text, image, needles):
    path = write_ros(tmp_path, text, image)
    code, _, err = run(capsys, f"plan {path} --start 0,0 --goal 0,1 --planner astar")
    assert_input_error(code, err, *needles)
    code, _, err = run(capsys, f"convert {path} --out {tmp_path / 'o.txt'}")
    assert_input_error(code, err, *needles)


def test_unreadable_image(tmp_path, capsys):
    path = write_ros(tmp_path, "image: m.pgm\nresolution: 0.05\n", image=False)
    (tmp_path / "m.pgm").write_bytes(b"garbage, not a PGM")
    code, _, err = run(capsys, f"plan {path} --start 0,0 --goal 0,1")
    assert_input_error(code, err, "m.pgm", "cannot read")
    (tmp_path / "x.png").write_bytes(b"not a png")
    code, _, err = run(capsys, f"plan {tmp_path / 'x.png'} --start 0,0 --goal 0,1")
    assert_input_error(code, err, "x.png", "cannot read")


@pytest.mark.parametrize(
    "args, needles",
    [
        ("--cell-size 0", ["--cell-size", "positive"]),
        ("--cell-size -0.2", ["--cell-size"]),
        ("--robot-radius 0", ["--robot-radius", "positive"]),
        ("--robot-radius -1", ["--robot-radius"]),
        ("--cells 0", ["--cells"]),
        ("--cell-size 0.12", ["not a whole number", "0.1 or 0.15"]),
        ("--cell-size 0.1 --cells 4", ["--cells", "--cell-size"]),
        ("--threshold 128", ["--threshold", "images"]),
        ("--resolution 0.1", ["resolution", "YAML"]),
        ("--fraction 0.5", ["--fraction needs --cell-size"]),
    ],
)
def test_bad_options(capsys, args, needles):
    code, _, err = run(capsys, "plan ros:tb3_sandbox --start 200,200 --goal 201,201 --planner astar", args)
    assert_input_error(code, err, *needles)


def test_radius_that_swallows_the_start(capsys):
    # cell 97,80 (world (-1.95, -0.55)) is free, 0.43 m from the nearest obstacle: a 0.5 m radius swallows it
    grid = prepare("ros:tb3_sandbox", cell_size=0.1).grid
    assert grid.is_free((97, 80))
    code, _, err = run(
        capsys, "plan ros:tb3_sandbox --cell-size 0.1 --robot-radius 0.5 --start 97,80 --goal 95,81"
    )
    assert_input_error(
        code, err, "start 97,80", "inflated obstacle", "clearance available there: 0.430 m", "radius 0.5 m"
    )
    code, _, err = run(
        capsys,
        "plan ros:tb3_sandbox --cell-size 0.1 --robot-radius 0.5 --start-world=-1.95,-0.55 --goal 95,81",
    )
    assert_input_error(code, err, "start 97,80", "inflated obstacle")
    code, _, err = run(
        capsys, "plan ros:tb3_sandbox --cell-size 0.1 --robot-radius 0.5 --start 95,81 --goal 97,80"
    )
    assert_input_error(code, err, "goal 97,80", "inflated obstacle")


def test_world_start_outside_and_unknown_on_grid_files(tmp_path, capsys):
    code, _, err = run(capsys, "plan ros:tb3_sandbox --cell-size 0.1 --start-world=50,0 --goal 97,80")
    assert_input_error(code, err, "--start-world (50, 0) m is outside the map", "x in [-10, 9.2]")
    (tmp_path / "m.txt").write_text("0 0\n0 0\n", encoding="utf-8")
    code, _, err = run(capsys, f"plan {tmp_path / 'm.txt'} --start 0,0 --goal 1,1 --unknown free")
    assert_input_error(code, err, "--unknown", "only to ROS maps and images")
    code, _, err = run(
        capsys, f"plan {tmp_path / 'm.txt'} --start 0,0 --goal 1,1 --poses {tmp_path / 'p.yaml'}"
    )
    assert_input_error(code, err, "--poses needs world coordinates")
    code, _, err = run(capsys, f"plan {tmp_path / 'm.txt'} --start 0,0 --goal 1,1 --start-world=0,0")
    assert_input_error(code, err, "--start-world", "not allowed with")
    code, _, err = run(capsys, f"plan {tmp_path / 'm.txt'} --goal 1,1")
    assert_input_error(code, err, "--start")
    code, _, err = run(capsys, f"plan {tmp_path / 'm.txt'} --start 0,0 --goal 1,1 --cell-size 0.1")
    assert_input_error(code, err, "no resolution", "--cells")


def test_convert_bad_output(tmp_path, capsys):
    code, _, err = run(capsys, f"convert ros:tb3_sandbox --out {tmp_path / 'x.png'}")
    assert_input_error(code, err, "unknown output format", ".txt or .yaml")
    code, _, err = run(capsys, f"convert ros:tb3_sandbox --out {tmp_path / 'nodir' / 'x.txt'}")
    assert_input_error(code, err, "does not exist")
    (tmp_path / "m.txt").write_text("0 1\n", encoding="utf-8")
    code, _, err = run(capsys, f"convert {tmp_path / 'm.txt'} --cells 1 --out {tmp_path / 'o.yaml'}")
    assert_input_error(code, err, "no resolution")


def test_write_ros_map_keeps_frame(tmp_path):
    g = GridMap([[1, 0, 0], [0, 0, 1]], resolution=0.2, origin=(3.0, -1.0, 0.0))
    write_ros_map(g, tmp_path / "g.yaml")
    doc = yaml.safe_load((tmp_path / "g.yaml").read_text())
    assert doc["image"] == "g.pgm" and doc["origin"] == [3.0, -1.0, 0.0] and doc["resolution"] == 0.2
