"""Replanning latency of the ROS 2 planner node's loop on Berlin_1_256: from publishing a map that blocks
the current path to receiving the new ``plan`` (targets: theta-star ≤ 30 ms; bc-aco warm ≤ 0.5 × cold).

    .venv/bin/python benchmarks/ros_replan.py [--runs 10] [--planners theta-star,bc-aco] [--resolution 0.25]

Needs the ``ros`` extra (``make ros-extras``) and the MovingAI map (``../shared/data/movingai/mapf``); it
says so and exits when either is missing. For each planner one node subprocess runs (``python -m
bcaco.ros.node --ros-args -p planner:=P``, no filling, no inflation, ``strict``) on a random
``ROS_DOMAIN_ID`` with localhost discovery, as in ``tests/ros``. This process publishes Berlin_1_256 as an
``OccupancyGrid`` (``--resolution`` m/cell, origin 0; transient local, as map_server does), a pose on
``amcl_pose`` at cell (10, 10) and a goal on ``goal_pose`` at cell (245, 240), and waits for the first
``plan``.

Blocked replans: each run publishes a new map, the original with one wall (3 cells thick, up to 8 cells
either side) across the middle of the current path, kept only when the start and goal stay connected (the
other way). Two such maps alternate (wall A, wall B, A, ...): each blocks the path planned on the other;
when the current path happens to miss the wall of the map due next, a new wall is built on it (counted as
"rebuilt"). The latency runs from just before the map message is published to the new ``plan``'s arrival
here; every new plan must start at the pose, end at the goal and be free on the new map by the exact segment
test (``bcaco.path_is_free``, ``strict``), and the old one must be blocked on it. ``planner_status`` gives
the node's own figures beside: ``time`` (the planner's run) and ``latency`` (from the loop's handling of
the map to the publication); "map ready" is the node's log line for the prepared map (its wall-clock stamp)
less the publication's time. One extra first run is not counted (it loads the loop's validation kernels).

Warm starts (bc-aco): the node may warm-start only a replan on the same map message for the same goal from
within 1 m of the previous run's start, which happens only on a periodic check with ``improve_ratio`` > 0.
After the blocked runs, each run moves the pose 3 cells along the current path on the unchanged map (0.75 m
at 0.25 m/cell; a few cells stay within the 1 m only with cells under a third of a metre) and reads the
``planner_status`` of the first plan that starts at the new pose. With ``warm_start:=true`` the node gets
``replan_hz:=2`` and ``improve_ratio:=1e-300`` (1 − r rounds to 1: a plan as long as what is left of the
current one counts as an improvement, so that replans of the same route are published and their status can
be read); a replan that is longer is not published, and after ten checks the run counts as "not
published". With ``warm_start:=false`` the same goal is published again after the pose (a new goal is
always planned, cold). The printout says how many warm_start:=true runs planner_status reports as warm.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import bcaco
from _maps import DATA
from bcaco.geometry import components
from bcaco.maps.ros_messages import msg_from_grid, path_poses

MAP = DATA / "movingai" / "mapf" / "Berlin_1_256" / "Berlin_1_256.map"
START_CELL, GOAL_CELL = (10, 10), (245, 240)
WAIT_S = 60.0
MOVE_CELLS = 3
IMPROVE_WAIT_S = 5.0  # ten periodic checks at 2 Hz
WALL_HALF, WALL_THICK = 8, 1  # cells either side of the path; 2·WALL_THICK + 1 cells thick


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--planners", default="theta-star,bc-aco")
    ap.add_argument("--resolution", type=float, default=0.25, help="metres per cell of the published map")
    args = ap.parse_args()
    if not MAP.exists():
        print(f"skipped: {MAP} is absent (the shared MovingAI data)", file=sys.stderr)
        return 0
    try:
        import rclpy  # noqa: F401
        import visualization_msgs.msg  # noqa: F401
    except ImportError as exc:
        print(f"error: needs the ros extra (make ros-extras): {exc}", file=sys.stderr)
        return 2
    grid = bcaco.load_map(MAP).with_(resolution=args.resolution)
    rows = [measure(grid, p.strip(), args.runs) for p in args.planners.split(",")]
    print(
        f"\nBerlin_1_256 at {args.resolution:g} m/cell, {START_CELL} -> {GOAL_CELL}: a map that blocks the "
        f"path, to the new plan ({args.runs} runs each)"
    )
    print(
        f"{'planner':<12} {'median':>9} {'min':>9} {'max':>9} {'map ready':>10} {'node run':>10} "
        f"{'node latency':>13}  rebuilt"
    )
    for r in rows:
        lat = r["latency"]
        print(
            f"{r['planner']:<12} {statistics.median(lat):>7.1f}ms {min(lat):>7.1f}ms {max(lat):>7.1f}ms "
            f"{statistics.median(r['prepared']):>8.1f}ms {statistics.median(r['time']):>8.1f}ms "
            f"{statistics.median(r['node_latency']):>11.1f}ms  "
            f"{r['rebuilt']}"
        )
    for r in rows:
        if r["planner"] == "theta-star":
            med = statistics.median(r["latency"])
            verdict = "met" if med <= 30.0 else "missed"
            print(f"target theta-star ≤ 30 ms map message -> path: median {med:.1f} ms, {verdict}")
        if r.get("warm"):
            print(
                f"\n{r['planner']}: the pose moves {MOVE_CELLS} cells on the unchanged map (node run time):"
            )
            for label, times, flags, missing in r["warm"]:
                figures = (
                    f"median {statistics.median(times):.1f} ms, min {min(times):.1f}, max {max(times):.1f}"
                    if times
                    else "no run published"
                )
                print(
                    f"  warm_start {label:<5}: {figures} ({len(times)} runs, {sum(flags)} warm-started, "
                    f"{missing} not published)"
                )
            (_, warm, flags, _), (_, cold, _, _) = r["warm"]
            if not warm or not cold:
                print("target warm ≤ 0.5 × cold: not measured (no published run on one side)")
                continue
            ratio = statistics.median(warm) / statistics.median(cold)
            if not any(flags):
                print(
                    f"target warm ≤ 0.5 × cold: not measured — no warm_start:=true run started warm "
                    f"(planner_status warm_start false every time; the medians' ratio, {ratio:.2f}, "
                    "compares cold runs)"
                )
            else:
                verdict = "met" if ratio <= 0.5 else "missed"
                print(f"target warm ≤ 0.5 × cold: {ratio:.2f} ×, {verdict}")
    return 0


# -- maps ---------------------------------------------------------------------------------------------
def _cells(grid, xy) -> list[tuple[int, int]]:
    return [grid.world_to_cell((float(x), float(y))) for x, y in xy]


def wall_map(grid, path_cells) -> np.ndarray | None:
    """The original occupancy with a wall across the middle of ``path_cells`` (a polyline of cells) that
    blocks it and keeps the start and goal connected, or None when no such wall is found."""
    pts = np.asarray(path_cells, dtype=float)
    seg = np.hypot(*np.diff(pts, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    for frac in (0.5, 0.4, 0.6, 0.3, 0.7):
        s = frac * cum[-1]
        i = min(int(np.searchsorted(cum, s, side="right")) - 1, len(seg) - 1)
        d = (pts[i + 1] - pts[i]) / seg[i]
        mid = pts[i] + (s - cum[i]) * d
        n = np.array([-d[1], d[0]])
        for half in (WALL_HALF, WALL_HALF // 2, 3):
            occ = grid.occupancy.copy()
            for t in np.arange(-half, half + 0.5, 0.5):
                for u in np.arange(-WALL_THICK, WALL_THICK + 0.5, 0.5):
                    r, c = np.round(mid + t * n + u * d).astype(int)
                    if 0 <= r < occ.shape[0] and 0 <= c < occ.shape[1]:
                        occ[r, c] = True
            if occ[START_CELL] or occ[GOAL_CELL] or bcaco.path_is_free(occ, path_cells, "strict"):
                continue
            labels = components(occ, "strict")
            if labels[START_CELL] == labels[GOAL_CELL]:
                return occ
    return None


# -- the node -----------------------------------------------------------------------------------------
class Session:
    """The node subprocess, its log, and a client node in this process with the loop's topics."""

    def __init__(self, planner: str, tmp: Path):
        import rclpy
        from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
        from nav_msgs.msg import OccupancyGrid
        from nav_msgs.msg import Path as PathMsg
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
        from std_msgs.msg import String

        domain = random.randint(1, 200)
        env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_LOG_DIR=str(tmp / "roslog"))
        env.update(ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", RCUTILS_LOGGING_BUFFERED_STREAM="0")
        os.environ.update({k: env[k] for k in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_LOG_DIR")})
        self.log_path = tmp / "node.log"
        cmd = [sys.executable, "-m", "bcaco.ros.node", "--ros-args", "-p", f"planner:={planner}"]
        with open(self.log_path, "wb") as log:
            self.proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT)
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        self.node = rclpy.create_node("bcaco_bench_replan", context=self.ctx)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)
        self.plans: list = []  # (arrival perf_counter, Path)
        self.status: list = []
        self.node.create_subscription(
            PathMsg, "plan", lambda m: self.plans.append((time.perf_counter(), m)), 10
        )
        self.node.create_subscription(
            String, "planner_status", lambda m: self.status.append(json.loads(m.data)), 10
        )
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)  # fmt: skip
        self.map_pub = self.node.create_publisher(OccupancyGrid, "map", qos)
        self.goal_pub = self.node.create_publisher(PoseStamped, "goal_pose", 10)
        self.pose_pub = self.node.create_publisher(PoseWithCovarianceStamped, "amcl_pose", 10)
        self._pose_type, self._goal_type = PoseWithCovarianceStamped, PoseStamped

    def text(self) -> str:
        return self.log_path.read_text(encoding="utf-8", errors="replace")

    def spin_until(self, done, what: str) -> None:
        t_end = time.monotonic() + WAIT_S
        while not done():
            if self.proc.poll() is not None or time.monotonic() > t_end:
                raise RuntimeError(f"{what}: not within {WAIT_S:g} s; the node's log:\n{self.text()}")
            self.ex.spin_once(timeout_sec=0.01)

    def spin_for(self, seconds: float) -> None:
        t_end = time.monotonic() + seconds
        while time.monotonic() < t_end:
            self.ex.spin_once(timeout_sec=0.01)

    def map_msg(self, grid, occupancy):
        return msg_from_grid(grid.with_(occupancy=occupancy), self.node.get_clock().now().to_msg(), "map")

    def pose(self, xy) -> None:
        msg = self._pose_type()
        msg.header.frame_id = "map"
        msg.pose.pose.position.x, msg.pose.pose.position.y = float(xy[0]), float(xy[1])
        msg.pose.pose.orientation.w = 1.0
        self.pose_pub.publish(msg)

    def goal(self, xy) -> None:
        msg = self._goal_type()
        msg.header.frame_id = "map"
        msg.pose.position.x, msg.pose.position.y = float(xy[0]), float(xy[1])
        msg.pose.orientation.w = 1.0
        self.goal_pub.publish(msg)

    def set_parameters(self, **values) -> None:
        from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
        from rcl_interfaces.srv import SetParameters

        client = self.node.create_client(SetParameters, "bcaco_planner/set_parameters")
        if not client.wait_for_service(timeout_sec=WAIT_S):
            raise RuntimeError(f"no set_parameters service:\n{self.text()}")
        params = []
        for name, v in values.items():
            if isinstance(v, bool):
                pv = ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=v)
            else:
                pv = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=float(v))
            params.append(Parameter(name=name, value=pv))
        fut = client.call_async(SetParameters.Request(parameters=params))
        self.ex.spin_until_future_complete(fut, timeout_sec=WAIT_S)
        if not fut.done() or not all(r.successful for r in fut.result().results):
            raise RuntimeError(f"set_parameters {values} failed:\n{self.text()}")

    def close(self) -> None:
        import rclpy

        self.node.destroy_node()
        self.ex.shutdown()
        rclpy.try_shutdown(context=self.ctx)
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                os.kill(self.proc.pid, signal.SIGKILL)
                self.proc.wait()
        if self.proc.returncode not in (0, None):
            print(f"warning: the node exited with {self.proc.returncode}", file=sys.stderr)


def _check(grid, occupancy, path, start_xy, goal_xy) -> list[tuple[int, int]]:
    xy = path_poses(path).xy
    if len(xy) < 2 or not np.allclose(xy[0], start_xy) or not np.allclose(xy[-1], goal_xy):
        raise RuntimeError(f"a plan of {len(xy)} poses that does not join the pose and the goal")
    cells = _cells(grid, xy)
    if not bcaco.path_is_free(occupancy, cells, "strict"):
        raise RuntimeError("a plan that is blocked on the map it was planned on")
    return cells


def measure(grid, planner: str, runs: int) -> dict:
    start_xy, goal_xy = grid.cell_to_world(START_CELL), grid.cell_to_world(GOAL_CELL)
    s = Session(planner, Path(tempfile.mkdtemp(prefix="bcaco-ros-replan-")))
    row: dict = {"planner": planner, "latency": [], "time": [], "node_latency": [], "prepared": [],
                 "rebuilt": 0}  # fmt: skip
    try:
        s.spin_until(lambda: f"{planner} warmed up" in s.text(), "the warm-up")
        s.map_pub.publish(s.map_msg(grid, grid.occupancy))
        s.spin_until(lambda: "map: map 256x256" in s.text(), "the map")
        s.pose(start_xy)
        s.spin_for(0.3)
        s.goal(goal_xy)
        s.spin_until(lambda: s.plans and s.status, "the first plan")
        cells = _check(grid, grid.occupancy, s.plans[-1][1], start_xy, goal_xy)
        maps: list = [None, None]
        for i in range(runs + 1):  # the first run loads the loop's validation kernels: not counted
            occ = maps[i % 2]
            if occ is None or bcaco.path_is_free(occ, cells, "strict"):
                row["rebuilt"] += occ is not None
                occ = maps[i % 2] = wall_map(grid, cells)
                if occ is None:
                    raise RuntimeError("no wall blocks the current path and leaves another way")
            msg = s.map_msg(grid, occ)
            n = len(s.plans)
            t0, wall = time.perf_counter(), time.time()
            s.map_pub.publish(msg)
            s.spin_until(lambda n=n: len(s.plans) > n and len(s.status) > n, "a plan on the blocking map")
            arrived, path = s.plans[n]
            status = s.status[n]
            if status["reason"] != "blocked":
                raise RuntimeError(f"a plan for {status['reason']!r}, not 'blocked'")
            cells = _check(grid, occ, path, start_xy, goal_xy)
            if i > 0:
                s.spin_until(lambda i=i: s.text().count("map: map 256x256") >= i + 2, "the map's log line")
                prepared = _stamp(s.text(), "map: map 256x256", i + 2)
                row["prepared"].append(float("nan") if prepared is None else (prepared - wall) * 1e3)
                row["latency"].append((arrived - t0) * 1e3)
                row["time"].append(status["time"] * 1e3)
                row["node_latency"].append(status["latency"] * 1e3)
        print(f"{planner}: median {statistics.median(row['latency']):.1f} ms over {runs} runs", flush=True)
        if planner == "bc-aco":
            row["warm"] = [warm_runs(s, grid, occ, goal_xy, flag, runs) for flag in (True, False)]
        return row
    finally:
        s.close()


def warm_runs(s: Session, grid, occupancy, goal_xy, warm: bool, runs: int):
    """``(label, node run times ms, warm_start flags, runs not published)`` of ``runs`` bc-aco replans
    after the pose moved :data:`MOVE_CELLS` cells along the current path on the unchanged map: with
    ``warm_start:=true`` the periodic improve checks (each waited for up to :data:`IMPROVE_WAIT_S`), with
    ``warm_start:=false`` the same goal published again (always planned, cold)."""
    if warm:
        s.set_parameters(replan_hz=2.0, improve_ratio=1e-300, warm_start=True)
    else:
        s.set_parameters(replan_hz=1.0, improve_ratio=0.0, warm_start=False)
        s.spin_for(1.0)  # an improve check under way ends
    times, flags, missing = [], [], 0
    for _ in range(runs):
        xy = path_poses(s.plans[-1][1]).xy
        moved = _along(xy, MOVE_CELLS * grid.resolution)
        n = len(s.plans)
        s.pose(moved)
        if not warm:
            s.spin_for(0.2)
            s.goal(goal_xy)
        t_end = time.monotonic() + (IMPROVE_WAIT_S if warm else WAIT_S)
        found = None
        while found is None and time.monotonic() < t_end:
            s.spin_for(0.05)
            for k in range(n, min(len(s.plans), len(s.status))):
                if np.allclose(path_poses(s.plans[k][1]).xy[0], moved):
                    found = k
                    break
        if found is None:
            missing += 1
            continue
        _check(grid, occupancy, s.plans[found][1], moved, goal_xy)
        times.append(s.status[found]["time"] * 1e3)
        flags.append(bool(s.status[found]["warm_start"]))
    return ("true" if warm else "false", times, flags, missing)


def _stamp(text: str, needle: str, count: int) -> float | None:
    """Wall-clock seconds of the ``count``-th log line holding ``needle`` (``[INFO] [1797436167.12] ...``)."""
    lines = [line for line in text.splitlines() if needle in line]
    if len(lines) < count:
        return None
    return float(lines[count - 1].split("] [", 1)[1].split("]", 1)[0])


def _along(xy: np.ndarray, distance: float) -> tuple[float, float]:
    """The point ``distance`` along the polyline ``xy`` from its first point."""
    seg = np.hypot(*np.diff(xy, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    i = min(int(np.searchsorted(cum, distance, side="right")) - 1, len(seg) - 1)
    p = xy[i] + (distance - cum[i]) / seg[i] * (xy[i + 1] - xy[i])
    return float(p[0]), float(p[1])


if __name__ == "__main__":
    sys.exit(main())
