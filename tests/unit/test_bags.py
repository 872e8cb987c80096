"""ROS 2 bags (``bcaco.maps.bags``): maps read from bags that rosbags' ``Writer`` makes, paths written to bags
and read back pose by pose with rosbags itself.

Skips when ``rosbags`` (the ``bags`` extra) is not installed; ``test_ros_extras_missing.py`` checks the
error given then.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

import bcaco
from bcaco.errors import InputError
from bcaco.maps import GridMap, read_ros_occupancy
from bcaco.maps import bags as bags_mod
from bcaco.maps.convert import fill_grid
from bcaco.maps.map_server import ros_map_path
from bcaco.maps.world import cell_centres, headings, points_to_world, quaternion_from_yaw

rosbags = pytest.importorskip("rosbags", reason="rosbags (the 'bags' extra) is not installed")

from rosbags.highlevel import AnyReader  # noqa: E402
from rosbags.rosbag2 import StoragePlugin, Writer  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

from bcaco.maps.ros_messages import msg_from_grid, path_msg, rosbags_kit  # noqa: E402

STORE = get_typestore(Stores.ROS2_KILTED)
KIT = rosbags_kit(STORE)
OG = "nav_msgs/msg/OccupancyGrid"
STORAGE = {"sqlite3": StoragePlugin.SQLITE3, "mcap": StoragePlugin.MCAP}


def write_bag(path, messages, storage="mcap"):
    """A rosbag2 directory with ``messages``: a list of ``(topic, msgtype, msg, stamp_ns)``."""
    with Writer(path, version=Writer.VERSION_LATEST, storage_plugin=STORAGE[storage]) as w:
        conns = {}
        for topic, msgtype, msg, t in messages:
            if topic not in conns:
                conns[topic] = w.add_connection(topic, msgtype, typestore=STORE)
            w.write(conns[topic], t, STORE.serialize_cdr(msg, msgtype))
    return path


@pytest.fixture(scope="module")
def tb3():
    """tb3_sandbox as map_server publishes it (0 / 100 / -1), and its planning grids."""
    ros = read_ros_occupancy(ros_map_path("tb3_sandbox"))
    return ros, ros.to_grid("obstacle"), ros.to_grid("free")


@pytest.fixture(scope="module")
def map_bags(tmp_path_factory, tb3):
    """Bags with two maps on /map (tb3_sandbox, then a small one) and a costmap on /costmap."""
    ros, _, _ = tb3
    base = tmp_path_factory.mktemp("bags")
    small = GridMap([[0, 1, 0], [0, 0, 0]], resolution=0.5, origin=(1.0, 2.0))
    msgs = [
        ("/map", OG, msg_from_grid(ros.to_grid(), (1, 0), "map", KIT, unknown=ros.unknown), 10**9),
        ("/map", OG, msg_from_grid(small, (2, 0), "map", KIT), 2 * 10**9),
        ("/costmap", OG, msg_from_grid(fill_grid(ros.to_grid(), 0.1), (3, 0), "map", KIT), 3 * 10**9),
        ("/plan", "nav_msgs/msg/Path", path_msg([(0.0, 0.0)], 0, "map", KIT), 3 * 10**9),
    ]
    out = {s: write_bag(base / s, msgs, s) for s in ("sqlite3", "mcap")}
    out["bare"] = out["mcap"] / "mcap.mcap"  # the MCAP file alone
    out["single"] = write_bag(base / "single", msgs[:1] + msgs[3:], "mcap")
    out["none"] = write_bag(base / "none", msgs[3:], "sqlite3")
    out["small"] = small
    return out


@pytest.mark.parametrize("kind", ["sqlite3", "mcap", "bare"])
def test_read_map_bag_topic_and_index(map_bags, tb3, kind):
    ros, grid_obstacle, grid_free = tb3
    bag = map_bags[kind]
    assert bags_mod.read_map_bag(bag, topic="/map") == map_bags["small"]  # the last one by default
    assert bags_mod.read_map_bag(bag, topic="/map", index=0) == grid_obstacle
    assert bags_mod.read_map_bag(bag, topic="/map", index=-2, unknown="free") == grid_free
    costmap = bags_mod.read_map_bag(bag, topic="/costmap")
    assert costmap == fill_grid(grid_obstacle, 0.1) and costmap.resolution == 0.1
    assert bcaco.load_map(bag, topic="/map", bag_index=0) == grid_obstacle
    assert bcaco.load_map(bag, topic="/map", bag_index=0).origin == (-10.0, -10.0, 0.0)


def test_read_map_bag_default_topic_is_the_only_occupancy_grid(map_bags, tb3):
    assert bags_mod.read_map_bag(map_bags["single"]) == tb3[1]
    assert bcaco.load_map(map_bags["single"]).name == "single"


@pytest.mark.parametrize(
    ("kind", "kwargs", "needle"),
    [
        ("mcap", {}, "has 2 nav_msgs/msg/OccupancyGrid topics (/costmap, /map); choose one with topic="),
        ("none", {}, "has no nav_msgs/msg/OccupancyGrid topic; its topics: /plan (nav_msgs/msg/Path)"),
        ("mcap", {"topic": "/scan"}, "no topic '/scan' in the bag; its nav_msgs/msg/OccupancyGrid topics: "),
        ("mcap", {"topic": "/plan"}, "topic /plan carries nav_msgs/msg/Path, not nav_msgs/msg/OccupancyGrid"),
        ("mcap", {"topic": "/map", "index": 2}, "topic /map has 2 messages; the bag index must be in -2..1"),
        ("sqlite3", {"topic": "/map", "index": -3}, "the bag index must be in -2..1"),
        ("mcap", {"topic": "/map", "index": "1"}, "bag index must be an integer"),
    ],
)
def test_read_map_bag_errors(map_bags, kind, kwargs, needle):
    with pytest.raises(InputError) as exc:
        bags_mod.read_map_bag(map_bags[kind], **kwargs)
    assert needle in str(exc.value) and "\n" not in str(exc.value)


def test_not_a_bag(tmp_path):
    with pytest.raises(InputError, match="bag not found"):
        bcaco.load_map(tmp_path / "missing.mcap")
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError, match="not a readable ROS 2 bag"):
        bcaco.load_map(tmp_path / "empty")
    (tmp_path / "junk.mcap").write_bytes(b"not an mcap file")
    with pytest.raises(InputError, match="not a readable ROS 2 bag"):
        bcaco.load_map(tmp_path / "junk.mcap")


# -- path bags ----------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def planned():
    """A theta-star plan on tb3_sandbox at 0.1 m, its world points and an LQ-S trajectory's."""
    grid = fill_grid(bcaco.load_map("ros:tb3_sandbox"), 0.1)
    start, goal = grid.world_to_cell((-2.0, -0.5)), grid.world_to_cell((1.5, 0.5))
    result = bcaco.plan(grid, start, goal, planner="theta-star")
    assert result and len(result.path) >= 3
    smoothed = bcaco.smooth(result, grid, "lqs")
    return points_to_world(cell_centres(result.path), grid), points_to_world(smoothed.points, grid)


def read_all(path):
    """``{topic: [(stamp, msg), ...]}`` read with rosbags itself."""
    out = {}
    with AnyReader([path], default_typestore=STORE) as reader:
        for conn, t, raw in reader.messages():
            out.setdefault(conn.topic, []).append((t, reader.deserialize(raw, conn.msgtype)))
    return out


def check_poses(msg, world, stamp_ns, frame_id="map"):
    assert msg.header.frame_id == frame_id
    assert msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec == stamp_ns
    assert len(msg.poses) == len(world)
    yaws = headings(world)
    for pose, (x, y), yaw in zip(msg.poses, world, yaws, strict=True):
        assert pose.header.frame_id == frame_id
        p, q = pose.pose.position, pose.pose.orientation
        assert (p.x, p.y, p.z) == (x, y, 0.0)  # float64 all the way: exact
        want = quaternion_from_yaw(float(yaw))
        assert (q.x, q.y, q.z, q.w) == (want["x"], want["y"], want["z"], want["w"])


@pytest.mark.parametrize("name", ["out.mcap", "outdir"])
def test_write_path_bag_every_pose_reads_back(tmp_path, planned, name):
    world, smooth_world = planned
    stamp = 1_700_000_000 * 10**9 + 123
    out = bags_mod.write_path_bag(tmp_path / name, world, stamp=stamp, extra={"/plan_smoothed": smooth_world})
    assert out == tmp_path / name and (out.is_file() if name.endswith(".mcap") else out.is_dir())
    got = read_all(out)
    assert sorted(got) == ["/plan", "/plan_smoothed"]
    ((t, plan_msg),) = got["/plan"]
    ((t2, smooth_msg),) = got["/plan_smoothed"]
    assert t == t2 == stamp
    check_poses(plan_msg, world, stamp)
    check_poses(smooth_msg, smooth_world, stamp)
    back = bags_mod.read_path_bag(out, topic="/plan")
    assert np.array_equal(back.xy, world) and back.frame_id == "map" and back.stamp_ns == stamp
    assert bags_mod.bag_topics(out) == {"/plan": "nav_msgs/msg/Path", "/plan_smoothed": "nav_msgs/msg/Path"}
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".bcaco-bag-")]  # no temporary left


def test_write_path_bag_options_and_errors(tmp_path, planned):
    world, _ = planned
    out = bags_mod.write_path_bag(
        tmp_path / "p.mcap", world[:2], frame_id="odom", topic="/route", stamp=(5, 6)
    )
    msg = read_all(out)["/route"][0][1]
    check_poses(msg, world[:2], 5 * 10**9 + 6, "odom")
    bags_mod.write_path_bag(out, world, stamp=(7, 0))  # a bare file is replaced
    assert len(read_all(out)["/plan"][0][1].poses) == len(world)
    d = bags_mod.write_path_bag(tmp_path / "d", world, storage="sqlite3", stamp=0)
    assert any(p.suffix == ".db3" for p in d.iterdir())
    assert bags_mod.read_path_bag(d).stamp_ns == 0
    before = math.floor(time.time())
    now = bags_mod.read_path_bag(bags_mod.write_path_bag(tmp_path / "now.mcap", world)).stamp_ns
    assert now // 10**9 >= before
    for call, needle in [
        (lambda: bags_mod.write_path_bag(d, world), "exists already"),
        (lambda: bags_mod.write_path_bag(tmp_path / "nodir" / "x.mcap", world), "does not exist"),
        (lambda: bags_mod.write_path_bag(tmp_path / "e.mcap", []), "no points to write on /plan"),
        (lambda: bags_mod.write_path_bag(tmp_path / "t.mcap", world, topic="plan"), "absolute ROS name"),
        (lambda: bags_mod.write_path_bag(tmp_path / "s", world, storage="zip"), "storage must be one of"),
        (lambda: bags_mod.write_path_bag(tmp_path / "s.mcap", world, storage="sqlite3"), "is MCAP storage"),
    ]:
        with pytest.raises(InputError) as exc:
            call()
        assert needle in str(exc.value)
