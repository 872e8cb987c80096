"""Issue 15 "done when": every ``bcaco …`` line of the README's shell blocks runs as written and exits 0.

The lines run in one scratch folder (in README order, each line once, whichever test asks first), against
bundled data, the shared MovingAI data (``../shared/data`` beside the folder, as beside the project) or
maps made here for the names the README invents (``my_map.txt``, ``room.map``, ``floor.png``, ``my_maps/``,
a ROS 2 bag ``recording/``). Two things differ from the text, both listed here:

* :data:`SKIP`: lines that need what a test machine does not have (ROS 2 and a running graph, a Dask
  scheduler on the network), each with its reason;
* benchmark lines run with ``--runs 1`` (:data:`RUNS`): the README's counts (50, 20, 3) are for real
  measurements and take minutes to hours; the command line is otherwise the README's. They are marked
  ``slow`` (``-m "not slow"`` leaves them out).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import shlex
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from bcaco import cli
from bcaco.maps.synthetic import random_map
from tests.helpers import PROJECT_ROOT, SHARED_DATA

README = PROJECT_ROOT / "README.md"

#: A README line containing this text is not run, for this reason.
SKIP = {
    "bcaco ros-node": "needs ROS 2 (rclpy, the 'ros' extra) and a running ROS graph to talk to",
    "bcaco map-publisher": "publishes until Ctrl-C (tests/ros/test_map_publisher.py runs it on ROS 2)",
    "--scheduler tcp://": "needs a Dask scheduler on the network (tcp://scheduler-host:8786)",
}
#: Benchmark runs per pair used here instead of the README's (see the module docstring).
RUNS = "1"


def readme_commands(text: str) -> list[str]:
    """Every ``bcaco …`` command of the ```` ```sh ```` blocks: continuations joined, comments dropped,
    ``a && b`` split into two."""
    out = []
    for block in re.findall(r"^```sh\n(.*?)^```", text, flags=re.S | re.M):
        for line in block.replace("\\\n", " ").splitlines():
            line = re.split(r"\s#\s", f" {line} ", maxsplit=1)[0].strip()
            for part in line.split("&&"):
                part = " ".join(part.split())
                if part.startswith("bcaco "):
                    out.append(part)
    return out


COMMANDS = readme_commands(README.read_text(encoding="utf-8"))


def test_the_readme_has_the_commands_we_expect():
    assert len(COMMANDS) >= 20
    assert any(c.startswith("bcaco plan literature:g20_classic") for c in COMMANDS)
    assert any(c.startswith("bcaco bench my_maps/ room.map") for c in COMMANDS)
    assert "bcaco report results.sqlite --out report/" in COMMANDS


def as_run(command: str) -> list[str]:
    """The argv run for a README command (``--runs`` lowered for benches, see :data:`RUNS`)."""
    argv = shlex.split(command)[1:]
    if argv[0] == "bench":
        if "--runs" in argv:
            argv[argv.index("--runs") + 1] = RUNS
        else:
            argv += ["--runs", RUNS]
    return argv


def _write_movingai(path: Path, occ: np.ndarray) -> None:
    rows = ["".join("@" if v else "." for v in row) for row in occ]
    path.write_text(
        f"type octile\nheight {occ.shape[0]}\nwidth {occ.shape[1]}\nmap\n" + "\n".join(rows) + "\n"
    )


def _open_map(side_rows: int, side_cols: int, seed: int, free: list[tuple[int, int]]) -> np.ndarray:
    occ = random_map(max(side_rows, side_cols), 0.12, seed=seed).occupancy[:side_rows, :side_cols].copy()
    for r, c in free:
        occ[max(r - 1, 0) : r + 2, max(c - 1, 0) : c + 2] = False
    return occ


def _write_bag(path: Path) -> bool:
    """``recording/``: a rosbag2 (MCAP) with the bundled tb3_sandbox on ``/map``; False without rosbags."""
    try:
        from rosbags.rosbag2 import StoragePlugin, Writer
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        return False
    from bcaco.maps.map_server import read_ros_occupancy, ros_map_path
    from bcaco.maps.ros_messages import msg_from_grid, rosbags_kit

    store = get_typestore(Stores.ROS2_KILTED)
    ros = read_ros_occupancy(ros_map_path("tb3_sandbox"))
    msg = msg_from_grid(ros.to_grid(), (1, 0), "map", rosbags_kit(store), unknown=ros.unknown)
    kind = "nav_msgs/msg/OccupancyGrid"
    with Writer(path, version=Writer.VERSION_LATEST, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection("/map", kind, typestore=store)
        w.write(conn, 10**9, store.serialize_cdr(msg, kind))
    return True


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    """The scratch folder: ``root/work`` (the working directory), ``root/shared/data`` → the shared data."""
    root = tmp_path_factory.mktemp("readme")
    work = root / "work"
    work.mkdir()
    if SHARED_DATA.is_dir():
        (root / "shared").mkdir()
        (root / "shared" / "data").symlink_to(SHARED_DATA, target_is_directory=True)
    np.savetxt(
        work / "my_map.txt", _open_map(48, 24, 3, [(3, 4), (40, 17)]).astype(int), fmt="%d", delimiter=""
    )
    _write_movingai(work / "room.map", _open_map(32, 32, 5, [(0, 0), (31, 31)]))
    berlin = SHARED_DATA / "movingai" / "mapf" / "Berlin_1_256" / "Berlin_1_256.map"
    if berlin.is_file():
        (work / "Berlin_1_256.map").symlink_to(berlin)
    from PIL import Image

    floor = np.full((120, 160), 255, dtype=np.uint8)
    floor[:4, :] = floor[-4:, :] = floor[:, :4] = floor[:, -4:] = 0  # walls
    floor[40:44, 20:120] = 0
    Image.fromarray(floor).save(work / "floor.png")
    (work / "my_maps").mkdir()
    for k in (1, 2):
        occ = _open_map(44, 20, 10 + k, [(3, 4), (40, 17)])
        np.savetxt(work / "my_maps" / f"map{k}.txt", occ.astype(int), fmt="%d", delimiter="")
    has_bag = _write_bag(work / "recording")
    return {"work": work, "bag": has_bag}


@cache
def _outcomes() -> dict[str, tuple[int, str, str]]:
    return {}


def run_readme(workspace, index: int) -> tuple[int, str, str]:
    """Run the README's commands up to number ``index`` (in order, in the workspace; a command the README
    repeats word for word, ``bcaco report results.sqlite --out report/``, runs once); the outcome of that
    one."""
    done = _outcomes()
    for c in COMMANDS[: index + 1]:
        if c not in done and not any(key in c for key in SKIP):
            out, err = io.StringIO(), io.StringIO()
            cwd = os.getcwd()
            os.chdir(workspace["work"])
            try:
                with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                    code = cli.main(as_run(c))
            finally:
                os.chdir(cwd)
            done[c] = (code, out.getvalue(), err.getvalue())
    return done[COMMANDS[index]]


def _params():
    out = []
    for k, c in enumerate(COMMANDS):
        marks = []
        why = next((why for k, why in SKIP.items() if k in c), None)
        if why:
            marks.append(pytest.mark.skip(reason=why))
        if c.startswith(("bcaco bench", "bcaco demo", "bcaco report")) or "Berlin_1_256" in c:
            marks.append(pytest.mark.slow)
        out.append(pytest.param(k, c, marks=marks, id=f"{k:02d} {c[:70]}"))
    return out


@pytest.mark.parametrize("index, command", _params())
def test_readme_command_runs_as_written(workspace, index, command):
    if "movingai" in command or "Berlin_1_256" in command or "../shared/data" in command:
        if not SHARED_DATA.is_dir():
            pytest.skip(f"shared data not available: {SHARED_DATA}")
    if command.startswith("bcaco plan recording/") and not workspace["bag"]:
        pytest.skip("rosbags (the 'bags' extra) is not installed: no bag to read")
    code, out, err = run_readme(workspace, index)
    assert code == 0, f"{command}\nexit {code}\nstdout: {out[-2000:]}\nstderr: {err[-2000:]}"
    assert "error:" not in err and "Traceback" not in err
    if command.endswith("--json -"):
        assert json.loads(out)["status"] == "ok"
