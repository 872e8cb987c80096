"""Without the ``bags`` / ``ros`` extras: one clear error, never a traceback (runs with or without them)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

import bcaco
from bcaco.errors import InputError
from bcaco.maps import bags as bags_mod


def hide(monkeypatch, package: str) -> None:
    """Make ``import package`` raise ImportError for the rest of the test."""
    for name in [m for m in sys.modules if m == package or m.startswith(package + ".")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, package, None)


def test_missing_rosbags_is_one_clear_error(monkeypatch, tmp_path):
    hide(monkeypatch, "rosbags")
    (tmp_path / "bag").mkdir()
    for call in (
        lambda: bcaco.load_map(tmp_path / "bag"),
        lambda: bcaco.load_map(tmp_path / "x.mcap", topic="/map"),
        lambda: bags_mod.write_path_bag(tmp_path / "out.mcap", [(0.0, 0.0)]),
        lambda: bags_mod.read_path_bag(tmp_path / "out.mcap"),
    ):
        with pytest.raises(InputError) as exc:
            call()
        assert str(exc.value) == (
            "reading or writing ROS 2 bags needs the 'rosbags' package: pip install 'bcaco[bags]'"
        )


def test_a_directory_named_like_a_map_file_is_not_read_as_a_bag(tmp_path):
    (tmp_path / "grid.txt").mkdir()
    with pytest.raises(InputError, match="map path is a directory"):
        bcaco.load_map(tmp_path / "grid.txt")


def test_node_without_rclpy_exits_2_with_one_error_line(monkeypatch, capsys):
    from bcaco.ros import node

    hide(monkeypatch, "rclpy")
    assert node.main(["--ros-args", "-p", "planner:=theta-star"]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.startswith("error: the ROS node needs rclpy and the nav_msgs wheels: pip install 'bcaco[ros]'")
    assert err.count("\n") == 1


ROS_PROBE = """
import contextlib, io, json, sys
import bcaco
seen = {"import bcaco": "rclpy" in sys.modules}
from bcaco.cli import main
for argv in (["--help"], ["planners"]):
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        try:
            main(argv)
        except SystemExit:
            pass
    seen["bcaco " + " ".join(argv)] = "rclpy" in sys.modules
import bcaco.ros.node
seen["import bcaco.ros.node"] = "rclpy" in sys.modules or "bcaco.ros.planner_node" in sys.modules
print(json.dumps(seen))
"""


def test_rclpy_is_imported_only_by_the_node_itself():
    """``import bcaco``, ``bcaco --help``, ``bcaco planners`` and importing :mod:`bcaco.ros.node` (the entry
    point) load no rclpy: only :mod:`bcaco.ros.planner_node`, imported when the node starts, does."""
    out = subprocess.run([sys.executable, "-c", ROS_PROBE], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    seen = json.loads(out.stdout.splitlines()[-1])
    assert seen == dict.fromkeys(
        ["import bcaco", "bcaco --help", "bcaco planners", "import bcaco.ros.node"], False
    )
