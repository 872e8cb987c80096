"""GetPlan round trip of the ROS 2 planner node on tb3_sandbox (the targets: theta-star ≤ 50 ms,
bc-aco with its defaults ≤ 0.5 s), and whether a plan in progress delays a map update.

    .venv/bin/python benchmarks/ros_node.py [--runs 20] [--planners theta-star,bc-aco]

Needs the ``ros`` extra (``make ros-extras``). For each planner one node subprocess runs
(``python -m bcaco.ros.node --ros-args -p planner:=P -p cell_size:=0.1 -p robot_radius:=0.1``) on a random
``ROS_DOMAIN_ID`` with localhost discovery; this process publishes tb3_sandbox as map_server would
(transient local), waits until the node logged the prepared map and the planner's warm-up, then times
``--runs`` GetPlan calls from ``call_async`` to the response (the node's own planning time, logged by it, is
shown beside). Start (-2.0, -0.5) and goal (1.5, 0.5) m, as in ``tests/ros``. Every answer is checked
(non-empty, ends at the requested poses).

Map updates: with the slowest planner, a new map is published right after a request is sent; the times at
which the node logged "map: ..." and answered are compared (the map worker runs beside the planning thread).
"""

from __future__ import annotations

import argparse
import os
import random
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

WAIT_S = 60.0
START, GOAL = (-2.0, -0.5), (1.5, 0.5)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--planners", default="theta-star,bc-aco")
    args = ap.parse_args()
    try:
        import rclpy  # noqa: F401
    except ImportError as exc:
        print(f"error: needs the ros extra (make ros-extras): {exc}", file=sys.stderr)
        return 2
    rows = []
    for planner in args.planners.split(","):
        rows.append(measure(planner.strip(), args.runs))
    print(f"\nGetPlan round trip on tb3_sandbox (0.1 m cells, 0.1 m radius), {args.runs} calls each:")
    print(f"{'planner':<12} {'median':>9} {'min':>9} {'max':>9} {'node planning (median)':>24}")
    for r in rows:
        print(
            f"{r['planner']:<12} {r['median']:>7.1f}ms {r['min']:>7.1f}ms {r['max']:>7.1f}ms "
            f"{r['node_median']:>22.1f}ms"
        )
    slow = max(rows, key=lambda r: r["median"])
    if slow.get("update") is not None:
        map_t, reply_t = slow["update"]
        print(
            f"\nmap update during a {slow['planner']} plan: the map was prepared {map_t:.0f} ms after it was "
            f"published, the plan answered after {reply_t:.0f} ms"
        )
    return 0


def measure(planner: str, runs: int) -> dict:
    import rclpy
    from nav_msgs.msg import OccupancyGrid
    from nav_msgs.srv import GetPlan
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    from bcaco.maps import read_ros_occupancy
    from bcaco.maps.map_server import ros_map_path
    from bcaco.maps.ros_messages import msg_from_grid, path_poses

    tmp = Path(tempfile.mkdtemp(prefix="bcaco-ros-bench-"))
    domain = random.randint(1, 200)
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_LOG_DIR=str(tmp / "roslog"))
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.update({k: env[k] for k in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_LOG_DIR")})
    log_path = tmp / "node.log"
    params = [f"planner:={planner}", "cell_size:=0.1", "robot_radius:=0.1"]
    cmd = [sys.executable, "-m", "bcaco.ros.node", "--ros-args"] + [x for p in params for x in ("-p", p)]
    with open(log_path, "wb") as log:
        proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node("bcaco_bench_client", context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)

    def text() -> str:
        return log_path.read_text(encoding="utf-8", errors="replace")

    def wait_log(needle: str, count: int = 1) -> float:
        t_end = time.monotonic() + WAIT_S
        while text().count(needle) < count:
            if proc.poll() is not None or time.monotonic() > t_end:
                raise RuntimeError(f"no {needle!r} in the node's log:\n{text()}")
            time.sleep(0.002)
        return time.monotonic()

    try:
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)  # fmt: skip
        pub = node.create_publisher(OccupancyGrid, "map", qos)
        ros = read_ros_occupancy(ros_map_path("tb3_sandbox"))
        msg = msg_from_grid(ros.to_grid(), node.get_clock().now().to_msg(), "map", unknown=ros.unknown)
        client = node.create_client(GetPlan, "plan_path")
        if not client.wait_for_service(timeout_sec=WAIT_S):
            raise RuntimeError(f"no plan_path service:\n{text()}")
        pub.publish(msg)
        wait_log("map: map 384x384")
        wait_log(f"{planner} warmed up")

        def request():
            req = GetPlan.Request()
            req.start.header.frame_id = req.goal.header.frame_id = "map"
            req.start.pose.position.x, req.start.pose.position.y = START
            req.goal.pose.position.x, req.goal.pose.position.y = GOAL
            return client.call_async(req)

        def answer(fut):
            ex.spin_until_future_complete(fut, timeout_sec=WAIT_S)
            if not fut.done():
                raise RuntimeError(f"no answer:\n{text()}")
            poses = path_poses(fut.result().plan)
            if len(poses) < 2 or tuple(poses.xy[0]) != START or tuple(poses.xy[-1]) != GOAL:
                raise RuntimeError(f"bad answer ({len(poses)} poses):\n{text()}")

        times = []
        for _ in range(runs + 1):  # the first call sets up the client's connection: not counted
            t0 = time.perf_counter()
            answer(request())
            times.append((time.perf_counter() - t0) * 1e3)
        times = times[1:]
        node_ms = [
            float(line.rsplit(",", 1)[1].split("ms")[0])
            for line in text().splitlines()
            if "plan_path:" in line and line.rstrip().endswith("ms")
        ][-runs:]
        print(f"{planner}: median {statistics.median(times):.1f} ms over {runs} calls", flush=True)
        row = {
            "planner": planner,
            "median": statistics.median(times),
            "min": min(times),
            "max": max(times),
            "node_median": statistics.median(node_ms),
            "update": None,
        }
        # a map update while a plan runs: the node's log stamps (wall clock) say when each was done
        n_lines = len(text().splitlines())
        t0 = time.time()
        fut = request()
        time.sleep(0.005)
        msg.header.stamp = node.get_clock().now().to_msg()
        pub.publish(msg)
        t_pub = time.time()
        answer(fut)
        t_end = time.monotonic() + WAIT_S
        while True:
            new = text().splitlines()[n_lines:]
            stamps = {k: _stamp(new, k) for k in ("map: map 384x384", "plan_path:")}
            if all(v is not None for v in stamps.values()) or time.monotonic() > t_end:
                break
            time.sleep(0.01)
        if all(v is not None for v in stamps.values()):
            row["update"] = ((stamps["map: map 384x384"] - t_pub) * 1e3, (stamps["plan_path:"] - t0) * 1e3)
        return row
    finally:
        node.destroy_node()
        ex.shutdown()
        rclpy.try_shutdown(context=ctx)
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                os.kill(proc.pid, signal.SIGKILL)
                proc.wait()
        if proc.returncode not in (0, None):
            print(f"warning: the node exited with {proc.returncode}", file=sys.stderr)


def _stamp(lines: list[str], needle: str) -> float | None:
    """Wall-clock seconds of the first log line holding ``needle`` (``[INFO] [1797436167.121063430] ...``)."""
    for line in lines:
        if needle in line:
            return float(line.split("] [", 1)[1].split("]", 1)[0])
    return None


if __name__ == "__main__":
    sys.exit(main())
