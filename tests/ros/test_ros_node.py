"""The planner node on the real ROS 2 middleware: one ``bcaco-ros-node`` subprocess for the whole module.

The node runs as ``python -m bcaco.ros.node --ros-args -p planner:=theta-star -p cell_size:=0.1 -p
robot_radius:=0.1`` on a random ``ROS_DOMAIN_ID`` with ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``; this
process is the client: it asks for a plan before any map exists, publishes tb3_sandbox as map_server would
(``OccupancyGrid``, transient local), then calls ``GetPlan`` on ``plan_path``. Each returned path is checked
with the exact segment test on the grid prepared independently here (``bcaco.maps.pipeline.prepare``), and
must start and end at the requested poses; bad requests get an empty path and one error line in the node's
log, and the node answers the next one. The last test stops the node with SIGTERM (exit code 0).

Every wait is bounded (:data:`WAIT_S`); the subprocess is killed by its pid in the fixture's teardown. The
module skips when rclpy (the ``ros`` extra) cannot be imported.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy", reason="rclpy (the 'ros' extra) is not installed or does not load")

from nav_msgs.msg import OccupancyGrid, Path  # noqa: E402
from nav_msgs.srv import GetPlan  # noqa: E402
from rcl_interfaces.msg import Parameter as ParameterMsg  # noqa: E402
from rcl_interfaces.msg import ParameterType, ParameterValue  # noqa: E402
from rcl_interfaces.srv import SetParameters  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402

import bcaco  # noqa: E402
from bcaco.maps import read_ros_occupancy  # noqa: E402
from bcaco.maps.map_server import ros_map_path  # noqa: E402
from bcaco.maps.pipeline import prepare  # noqa: E402
from bcaco.maps.ros_messages import msg_from_grid, path_poses, yaw_from_quaternion  # noqa: E402
from bcaco.maps.world import cell_centres, points_to_world, quaternion_from_yaw  # noqa: E402
from bcaco.ros.node import warm_up  # noqa: E402
from bcaco.ros.planning import config_from_values  # noqa: E402

WAIT_S = 30.0
NODE_PARAMS = {"planner": "theta-star", "cell_size": 0.1, "robot_radius": 0.1}
START, GOAL = (-2.0, -0.5, 0.0), (1.5, 0.5, 1.0)


class Harness:
    """The node subprocess, its log, and a client node in this process (own context and domain)."""

    def __init__(self, tmp, params=None):
        self.domain = random.randint(1, 200)  # valid ROS 2 domain ids: 0..232 (Fast DDS)
        self.log_path = tmp / "node.log"
        env = dict(os.environ)
        env.update(
            ROS_DOMAIN_ID=str(self.domain),
            ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
            ROS_LOG_DIR=str(tmp / "roslog"),
            RCUTILS_LOGGING_BUFFERED_STREAM="0",
        )
        self._saved = {
            k: os.environ.get(k) for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_LOG_DIR")
        }
        for k in self._saved:
            os.environ[k] = env[k]
        args = [f"{k}:={v}" for k, v in (NODE_PARAMS if params is None else params).items()]
        cmd = [sys.executable, "-m", "bcaco.ros.node", "--ros-args"] + [x for a in args for x in ("-p", a)]
        self._log = open(self.log_path, "wb")  # noqa: SIM115 (closed in close())
        self.proc = subprocess.Popen(cmd, env=env, stdout=self._log, stderr=subprocess.STDOUT)
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=self.domain)
        self.node = rclpy.create_node("bcaco_test_client", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.client = self.node.create_client(GetPlan, "plan_path")
        self.params = self.node.create_client(SetParameters, "bcaco_planner/set_parameters")
        self.plans: list = []
        self.node.create_subscription(Path, "plan", self.plans.append, 10)
        qos = QoSProfile(
            history=HistoryPolicy.KEEP_LAST,
            depth=1,
            reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL,
        )
        self.map_pub = self.node.create_publisher(OccupancyGrid, "map", qos)

    def log(self) -> str:
        return self.log_path.read_text(encoding="utf-8", errors="replace")

    def errors(self) -> list[str]:
        return [line for line in self.log().splitlines() if line.startswith("[ERROR]")]

    def wait_log(self, needle: str, count: int = 1) -> None:
        t_end = time.monotonic() + WAIT_S
        while self.log().count(needle) < count:
            assert self.proc.poll() is None, f"the node exited ({self.proc.returncode}):\n{self.log()}"
            assert time.monotonic() < t_end, (
                f"no {needle!r} in the node's log after {WAIT_S:g} s:\n{self.log()}"
            )
            time.sleep(0.05)

    def spin_until(self, future):
        self.executor.spin_until_future_complete(future, timeout_sec=WAIT_S)
        assert future.done(), f"no answer within {WAIT_S:g} s; node log:\n{self.log()}"
        return future.result()

    def plan(self, start=START, goal=GOAL, tolerance=0.0, frames=("map", "map")):
        req = GetPlan.Request()
        for stamped, (x, y, yaw), frame in ((req.start, start, frames[0]), (req.goal, goal, frames[1])):
            stamped.header.frame_id = frame
            stamped.pose.position.x, stamped.pose.position.y = float(x), float(y)
            q = quaternion_from_yaw(yaw)
            o = stamped.pose.orientation
            o.x, o.y, o.z, o.w = q["x"], q["y"], q["z"], q["w"]
        req.tolerance = float(tolerance)
        return self.spin_until(self.client.call_async(req)).plan

    def set_parameter(self, name: str, value):
        kinds = {str: ("string_value", ParameterType.PARAMETER_STRING),
                 float: ("double_value", ParameterType.PARAMETER_DOUBLE)}  # fmt: skip
        field, kind = kinds[type(value)]
        pv = ParameterValue(type=kind, **{field: value})
        req = SetParameters.Request(parameters=[ParameterMsg(name=name, value=pv)])
        assert self.params.wait_for_service(timeout_sec=WAIT_S)
        return self.spin_until(self.params.call_async(req)).results[0]

    def stop(self, sig=signal.SIGTERM) -> int | None:
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
        try:
            return self.proc.wait(timeout=WAIT_S)
        except subprocess.TimeoutExpired:
            return None

    def close(self) -> None:
        try:
            self.node.destroy_node()
            self.executor.shutdown()
            rclpy.try_shutdown(context=self.context)
        finally:
            if self.proc.poll() is None:
                os.kill(self.proc.pid, signal.SIGKILL)
                self.proc.wait(timeout=WAIT_S)
            self._log.close()
            for k, v in self._saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v


@pytest.fixture(scope="module")
def grid():
    """The planning grid the node should build: tb3_sandbox filled to 0.1 m, inflated by 0.1 m."""
    return prepare(bcaco.load_map("ros:tb3_sandbox"), cell_size=0.1, robot_radius=0.1).grid


@pytest.fixture(scope="module")
def node(tmp_path_factory):
    warm_up(config_from_values(NODE_PARAMS))  # compile the kernels here (no time limit): the node loads them
    h = Harness(tmp_path_factory.mktemp("ros_node"))
    try:
        assert h.client.wait_for_service(timeout_sec=WAIT_S), f"no plan_path service:\n{h.log()}"
        h.no_map_answer = h.plan()
        h.no_map_errors = h.errors()
        ros = read_ros_occupancy(ros_map_path("tb3_sandbox"))
        msg = msg_from_grid(ros.to_grid(), h.node.get_clock().now().to_msg(), "map", unknown=ros.unknown)
        h.map_pub.publish(msg)  # as map_server does: 0 / 100 / -1, transient local
        h.wait_log("map: map 384x384 at 0.05 m in frame 'map' -> planning grid 192x192 at 0.1 m")
        yield h
    finally:
        h.close()


def poses_xy(path) -> np.ndarray:
    return path_poses(path).xy


def check_path(path, grid, start=START, goal=GOAL):
    assert path.header.frame_id == "map" and len(path.poses) >= 2
    xy = poses_xy(path)
    assert tuple(xy[0]) == start[:2] and tuple(xy[-1]) == goal[:2]  # float64 through DDS: exact
    last = path.poses[-1].pose.orientation
    assert yaw_from_quaternion(last) == pytest.approx(goal[2], abs=1e-12)
    cells = [grid.world_to_cell(tuple(p)) for p in xy]
    assert all(grid.is_free(c) for c in cells)
    assert bcaco.path_is_free(grid.occupancy, cells, "strict")
    assert all(bcaco.segment_free(grid.occupancy, a, b) for a, b in zip(cells, cells[1:], strict=False))
    centres = points_to_world(cell_centres(cells), grid)
    assert np.array_equal(xy[1:-1], centres[1:-1])  # smooth=none: the path's cell centres in between
    return cells


def test_before_the_map_an_empty_path_and_one_error_line(node):
    assert len(node.no_map_answer.poses) == 0
    assert len(node.no_map_errors) == 1
    assert "plan_path: no map received yet on 'map'; answering an empty path" in node.no_map_errors[0]


def test_get_plan_returns_a_free_path_between_the_requested_poses(node, grid):
    n_before = len(node.plans)
    path = node.plan()
    cells = check_path(path, grid)
    expected = bcaco.plan(grid, cells[0], cells[-1], planner="theta-star")
    assert cells == list(expected.path)  # the node planned on the same grid
    t_end = time.monotonic() + WAIT_S
    while len(node.plans) <= n_before and time.monotonic() < t_end:
        node.executor.spin_once(timeout_sec=0.1)
    assert len(node.plans) > n_before, "nothing published on 'plan'"
    assert np.array_equal(poses_xy(node.plans[-1]), poses_xy(path))


def test_bad_requests_get_an_empty_path_and_the_node_answers_the_next(node, grid):
    outside = (50.0, 0.0, 0.0)
    in_wall = (-9.95, -9.95, 0.0)
    cases = [
        (dict(goal=outside), "goal (50.000, 0.000) is off the map"),
        (dict(frames=("odom", "map")), "start is in frame 'odom', not the map frame 'map'"),
        (dict(goal=in_wall), "goal (-9.950, -9.950) lies in an obstacle and no reachable free cell"),
        (dict(start=in_wall), "start (-9.950, -9.950) lies in an obstacle"),
    ]
    for kwargs, needle in cases:
        n_errors = len(node.errors())
        path = node.plan(**kwargs)
        assert len(path.poses) == 0 and path.header.frame_id == "map"
        node.wait_log(needle)
        new = node.errors()[n_errors:]
        assert len(new) == 1 and needle in new[0], new
        check_path(node.plan(), grid)  # and the next request is answered
    assert node.proc.poll() is None


def test_tolerance_moves_a_blocked_goal(node, grid):
    from bcaco.geometry.graph import components

    labels = components(grid.occupancy, "strict")
    start = grid.world_to_cell(START[:2])
    reach = np.argwhere(labels == labels[start])
    centres = points_to_world(cell_centres(reach), grid)
    east = centres[np.argmax(centres[:, 0])]
    goal = (float(east[0]) + 0.25, float(east[1]), 0.0)
    assert len(node.plan(goal=goal).poses) == 0
    path = node.plan(goal=goal, tolerance=0.5)
    xy = poses_xy(path)
    d = np.hypot(centres[:, 0] - goal[0], centres[:, 1] - goal[1])
    assert np.hypot(*(xy[-1] - goal[:2])) == pytest.approx(float(d.min()), abs=1e-12)
    cells = [grid.world_to_cell(tuple(p)) for p in xy]
    assert bcaco.path_is_free(grid.occupancy, cells, "strict") and tuple(xy[0]) == START[:2]


def test_parameters_set_at_run_time_are_checked_and_used(node):
    bad = node.set_parameter("planner", "nope")
    assert not bad.successful and "nope" in bad.reason
    number = node.set_parameter("params", 5.0)  # a number, not KEY=VALUE strings: refused, the node runs on
    assert not number.successful and "parameter params must be KEY=VALUE strings" in number.reason
    ok = node.set_parameter("robot_radius", 0.2)
    assert ok.successful, ok.reason
    try:
        wider = prepare(bcaco.load_map("ros:tb3_sandbox"), cell_size=0.1, robot_radius=0.2).grid
        check_path(node.plan(), wider)
    finally:
        assert node.set_parameter("robot_radius", 0.1).successful


def test_sigterm_ends_the_node_cleanly(node):  # keep after the other tests that use the module's node
    assert node.stop(signal.SIGTERM) == 0, node.log()
    assert "Traceback" not in node.log()


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--ros-args", "-p", "planner:=nope"], "error: parameter planner: unknown planner 'nope'"),
        (["--ros-args", "-p", "robot_radius:=-1.0"], "error: parameter robot_radius must be a number >= 0"),
        (["--bogus"], "error: bcaco ros-node: unrecognized arguments: --bogus"),
        (["--ros-args", "-p", "params:=5"], "error: parameter params must be KEY=VALUE strings"),
        (
            ["--ros-args", "-p", "params:=['iterations=5', 'patience=0']"],
            "error: parameter params: bc-aco: parameter patience=0 is out of range",
        ),
        (
            ["--ros-args", "-p", "planner:=astar", "-p", "params:=[patience=3]"],
            "error: parameter params: astar: unknown parameter 'patience'",
        ),
    ],
)
def test_bad_start_up_arguments_exit_2_with_one_error_line(args, needle, tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "bcaco.ros.node", *args],
        env=_node_env(tmp_path),
        capture_output=True,
        text=True,
        timeout=WAIT_S,
    )
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.startswith(needle) and proc.stderr.count("\n") == 1, proc.stderr


@pytest.mark.parametrize("patience", ["3", "none"])
def test_patience_is_taken_like_any_other_planner_parameter(patience, tmp_path):
    """``-p params:="['patience=N']"`` (an int, or none) starts the node, and its warm-up plans with it."""
    params = ["iterations=20", "ants=5", f"patience={patience}"]
    config = config_from_values({"planner": "bc-aco", "params": params})
    warm_up(config)  # compile the kernels here (no time limit): the node loads them
    log = tmp_path / "node.log"
    with open(log, "wb") as out:
        proc = subprocess.Popen(
            [sys.executable, "-m", "bcaco.ros.node", "--ros-args", "-p", "planner:=bc-aco",
             "-p", f"params:={params!r}"],
            env=_node_env(tmp_path),
            stdout=out,
            stderr=subprocess.STDOUT,
        )  # fmt: skip
        try:
            deadline = time.monotonic() + WAIT_S
            # both lines: the warm-up thread may finish before the node logs that it is ready
            while time.monotonic() < deadline and not all(
                line in log.read_bytes() for line in (b"bc-aco warmed up", b"ready:")
            ):
                assert proc.poll() is None, log.read_text()
                time.sleep(0.05)
            text = log.read_text()
            assert f"planner bc-aco (iterations=20 ants=5 patience={patience})," in text, text
            assert "bc-aco warmed up" in text and "failed" not in text, text
            proc.send_signal(signal.SIGTERM)
            assert proc.wait(timeout=WAIT_S) == 0, log.read_text()
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait(timeout=WAIT_S)
    assert "Traceback" not in log.read_text(), log.read_text()


# The executor's spin_once, replaced in a subprocess of the node. The first case stands for a context shut
# down by someone else while the executor builds its next wait set (rclpy then raises RCLError, "the given
# context is not valid", not ExternalShutdownException; CI hit it when rclpy's signal handler did the
# shutting down). The second stands for a real failure while the context is still valid.
_SPIN_RACE = """
import sys
import rclpy
from rclpy.executors import MultiThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy

def spin_once(self, timeout_sec=None):
    if {shutdown}:
        rclpy.try_shutdown(context=self.context)
    with self.context.handle:
        _rclpy.WaitSet(0, 0, 0, 0, 0, 0, self.context.handle)
    raise RuntimeError("the wait set was built on a valid context")

MultiThreadedExecutor.spin_once = spin_once
from bcaco.ros.node import main
sys.exit(main([]))
"""


def _node_env(tmp_path) -> dict:
    env = dict(os.environ, ROS_DOMAIN_ID=str(random.randint(1, 200)), ROS_LOG_DIR=str(tmp_path))
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    return env


@pytest.mark.parametrize("shutdown", [True, False])
def test_a_shutdown_racing_the_executor_is_a_clean_exit_and_nothing_else_is(shutdown, tmp_path):
    proc = subprocess.run(
        [sys.executable, "-c", _SPIN_RACE.format(shutdown=shutdown)],
        env=_node_env(tmp_path),
        capture_output=True,
        text=True,
        timeout=WAIT_S,
    )
    if shutdown:
        assert proc.returncode == 0, proc.stderr
        assert "Traceback" not in proc.stderr, proc.stderr
    else:
        assert proc.returncode == 1, proc.stderr
        assert "RuntimeError: the wait set was built on a valid context" in proc.stderr


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_during_start_up_or_a_wait_ends_the_node_at_once(sig, tmp_path):
    """The node handles SIGINT / SIGTERM itself: sent while it starts (its planner warming up) and again
    while it waits for requests, each ends it with exit code 0 within a few poll intervals, no traceback."""
    for delay in (0.0, 0.5):
        log = tmp_path / f"node-{delay}.log"
        with open(log, "wb") as out:
            proc = subprocess.Popen(
                [sys.executable, "-m", "bcaco.ros.node", "--ros-args", "-p", "planner:=astar"],
                env=_node_env(tmp_path),
                stdout=out,
                stderr=subprocess.STDOUT,
            )
            try:
                deadline = time.monotonic() + WAIT_S
                while b"ready:" not in log.read_bytes() and time.monotonic() < deadline:
                    time.sleep(0.02)
                time.sleep(delay)
                sent = time.monotonic()
                proc.send_signal(sig)
                assert proc.wait(timeout=WAIT_S) == 0, log.read_text()
                assert time.monotonic() - sent < 10.0, "the shutdown took long"
            finally:
                if proc.poll() is None:
                    proc.kill()
                    proc.wait(timeout=WAIT_S)
        assert "Traceback" not in log.read_text(), log.read_text()
