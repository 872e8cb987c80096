"""``bcaco map-publisher MAP.yaml`` on the real ROS 2 middleware: a subscriber with map_server's QoS
(transient local) receives the map as the library reads it, and SIGINT ends the publisher cleanly."""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

pytest.importorskip("rclpy", reason="rclpy (the 'ros' extra) is not installed or does not load")

import rclpy  # noqa: E402
from nav_msgs.msg import OccupancyGrid  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402

from bcaco.maps import read_ros_occupancy  # noqa: E402
from bcaco.maps.map_server import ros_map_path  # noqa: E402

WAIT_S = 60.0


def test_map_publisher_latches_the_map_and_ends_on_sigint(tmp_path):
    yaml_path = ros_map_path("tb3_sandbox")
    domain = random.randint(1, 200)
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               ROS_LOG_DIR=str(tmp_path / "roslog"))  # fmt: skip
    log = tmp_path / "publisher.log"
    with open(log, "wb") as out:
        proc = subprocess.Popen([sys.executable, "-m", "bcaco", "map-publisher", str(yaml_path)], env=env,
                                stdout=out, stderr=subprocess.STDOUT)  # fmt: skip
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain)
    try:
        node = rclpy.create_node("bcaco_map_listener", context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        got: list = []
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)  # fmt: skip
        node.create_subscription(OccupancyGrid, "map", got.append, qos)
        t_end = time.monotonic() + WAIT_S
        while not got:
            assert proc.poll() is None, log.read_text(errors="replace")
            assert time.monotonic() < t_end, f"no map within {WAIT_S:g} s:\n{log.read_text(errors='replace')}"
            executor.spin_once(timeout_sec=0.05)
        msg = got[0]
        ros = read_ros_occupancy(yaml_path)
        h, w = ros.to_grid().shape
        assert (msg.info.height, msg.info.width) == (h, w) and msg.header.frame_id == "map"
        assert msg.info.resolution == pytest.approx(ros.to_grid().resolution)
        data = np.array(msg.data, dtype=np.int8).reshape(h, w)[::-1]  # rows bottom-up in the message
        assert np.array_equal(data != 0, ros.to_grid().occupancy)  # occupied (100) or unknown (-1): blocked
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=WAIT_S) == 0, log.read_text(errors="replace")
        assert "Traceback" not in log.read_text(errors="replace")
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        rclpy.shutdown(context=context)
