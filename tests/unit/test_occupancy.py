"""OccupancyGrid fields and messages ⇄ GridMap (``maps.occupancy``, ``maps.ros_messages``), no ROS.

* Against map_server: the OccupancyGrid map_server publishes for a map file (its values, bottom row first)
  reads back as exactly the GridMap that ``read_ros_yaml`` gives for that file, for the bundled tb3_sandbox
  and every map of ``shared/data/ros_maps``, under both unknown policies.
* Frames: OccupancyGrid cell ``(i, j)`` (row ``i`` from the bottom) and GridMap cell ``(H - 1 - i, j)`` have
  the same world centre ``origin + res · (j + ½, i + ½)``.
* The threshold and the unknown policy, value by value; round trips exact (hypothesis); bad fields refused.
* The message helpers on duck-typed messages (``SimpleNamespace``) through a kit that builds namespaces.
"""

from __future__ import annotations

import doctest
import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import bcaco
from bcaco.errors import InputError
from bcaco.maps import GridMap, read_ros_occupancy, read_ros_yaml
from bcaco.maps import occupancy as occupancy_mod
from bcaco.maps import ros_messages as messages
from bcaco.maps.map_server import occupancy_from_ros, ros_map_path
from bcaco.maps.occupancy import check_fields, grid_from_fields, grid_from_occupancy, occupancy_from_grid
from bcaco.maps.ros_messages import MessageKit, grid_from_msg, msg_from_grid, path_msg, path_poses, stamp_ns
from bcaco.maps.world import headings, quaternion_from_yaw
from tests.helpers import grids, shared_data

SHARED_ROS_MAPS = ("depot", "warehouse", "willow-2010-02-18-0.10")


def ns_kit() -> MessageKit:
    """A kit whose 'messages' are namespaces holding exactly the given fields."""
    return MessageKit(lambda msgtype: lambda **f: SimpleNamespace(_type=msgtype, **f), np.asarray, "ns")


def pose_ns(x=0.0, y=0.0, yaw=0.0, q=None):
    q = quaternion_from_yaw(yaw) if q is None else q
    return SimpleNamespace(position=SimpleNamespace(x=x, y=y, z=0.0), orientation=SimpleNamespace(**q))


def grid_msg_ns(data, width, height, resolution=0.05, origin=None, frame_id="map"):
    info = SimpleNamespace(
        width=width, height=height, resolution=resolution, origin=origin or pose_ns(-1.0, -2.0)
    )
    return SimpleNamespace(header=SimpleNamespace(frame_id=frame_id), info=info, data=data)


# -- against map_server ------------------------------------------------------------------------------


@pytest.mark.parametrize("unknown", ["obstacle", "free"])
def test_tb3_sandbox_published_grid_reads_as_the_map_server_reading(unknown):
    yaml_path = ros_map_path("tb3_sandbox")
    ros = read_ros_occupancy(yaml_path)
    fields = occupancy_from_ros(ros)
    assert (fields.width, fields.height, fields.resolution) == (384, 384, 0.05)
    assert fields.origin == (-10.0, -10.0, 0.0)
    # bottom row first: the first OccupancyGrid row is the image's last row
    assert np.array_equal(fields.rows()[0], np.asarray(ros.data)[-1])
    assert sorted(np.unique(fields.data).tolist()) == [-1, 0, 100]
    grid = grid_from_fields(fields, unknown=unknown)
    assert grid == read_ros_yaml(yaml_path, unknown=unknown)
    expected_obstacles = 870 + (138683 if unknown == "obstacle" else 0)  # the map's README counts
    assert grid.obstacle_count == expected_obstacles


@pytest.mark.parametrize("name", SHARED_ROS_MAPS)
def test_shared_ros_maps_published_grid_reads_as_the_map_server_reading(name):
    yaml_path = shared_data("ros_maps", f"{name}.yaml")
    fields = occupancy_from_ros(read_ros_occupancy(yaml_path))
    for unknown in ("obstacle", "free"):
        got = grid_from_fields(fields, unknown=unknown, lethal_threshold=65)
        assert got == read_ros_yaml(yaml_path, unknown=unknown, lethal_threshold=65)


def test_message_round_trip_of_tb3_sandbox_is_exact():
    grid = bcaco.load_map("ros:tb3_sandbox")
    msg = msg_from_grid(grid, stamp=(12, 34), frame_id="map", kit=ns_kit())
    assert msg.header.frame_id == "map" and stamp_ns(msg.header.stamp) == 12 * 10**9 + 34
    assert (msg.info.width, msg.info.height, msg.info.resolution) == (384, 384, 0.05)
    assert (msg.info.origin.position.x, msg.info.origin.position.y) == (-10.0, -10.0)
    back = grid_from_msg(msg)
    assert back == grid and back.name == "map"


# -- frames, thresholds, policies -------------------------------------------------------------------


def test_rows_are_flipped_and_world_centres_agree():
    h, w, res, ox, oy = 3, 4, 0.25, 1.5, -2.0
    data = np.zeros((h, w), dtype=np.int8)
    data[0, 1] = 100  # bottom row, column 1: next to the origin
    data[2, 3] = 100  # top row, last column
    grid = grid_from_occupancy(data.reshape(-1), w, h, res, (ox, oy, 0.0))
    assert grid.occupancy.astype(int).tolist() == [[0, 0, 0, 1], [0, 0, 0, 0], [0, 1, 0, 0]]
    for i in range(h):
        for j in range(w):
            wx, wy = grid.cell_to_world((h - 1 - i, j))
            assert math.isclose(wx, ox + res * (j + 0.5), abs_tol=1e-12)
            assert math.isclose(wy, oy + res * (i + 0.5), abs_tol=1e-12)
            assert grid.world_to_cell((ox + res * (j + 0.5), oy + res * (i + 0.5))) == (h - 1 - i, j)


@pytest.mark.parametrize(
    ("threshold", "values", "obstacle"),
    [
        (65, [0, 1, 64, 65, 99, 100], [0, 0, 0, 1, 1, 1]),
        (99, [0, 98, 99, 100, 64, 65], [0, 0, 1, 1, 0, 0]),
        (100, [0, 99, 100, 1, 50, 98], [0, 0, 1, 0, 0, 0]),
        (65, [-2, -128, 127, 101, 0, 0], [1, 1, 1, 1, 0, 0]),  # out-of-spec values read as bytes >= 65
    ],
)
def test_lethal_threshold(threshold, values, obstacle):
    grid = grid_from_occupancy(values, 6, 1, 0.1, lethal_threshold=threshold)
    assert grid.occupancy.astype(int).tolist() == [obstacle]


def test_default_threshold_is_65():
    assert occupancy_mod.DEFAULT_LETHAL_THRESHOLD == 65
    assert grid_from_occupancy([64, 65], 2, 1, 0.1).occupancy.astype(int).tolist() == [[0, 1]]


@pytest.mark.parametrize(("unknown", "expected"), [("obstacle", [[1, 0, 1]]), ("free", [[1, 0, 0]])])
def test_unknown_policy(unknown, expected):
    grid = grid_from_occupancy([100, 0, -1], 3, 1, 0.1, unknown=unknown)
    assert grid.occupancy.astype(int).tolist() == expected


def test_inverse_writes_100_0_and_unknown_from_a_mask():
    grid = GridMap([[1, 0, 0], [0, 0, 1]], resolution=0.5, origin=(3.0, 4.0))
    unknown = np.array([[0, 0, 1], [0, 0, 0]], dtype=bool)
    f = occupancy_from_grid(grid, unknown)
    assert f.rows().tolist() == [[0, 0, 100], [100, 0, -1]]  # bottom row first
    assert occupancy_from_grid(grid).rows().tolist() == [[0, 0, 100], [100, 0, 0]]
    assert (f.width, f.height, f.resolution, f.origin) == (3, 2, 0.5, (3.0, 4.0, 0.0))
    masks = occupancy_mod.occupancy_masks(f)
    assert np.array_equal(masks[2], unknown)  # (occupied, free, unknown) in bcaco row order
    assert np.array_equal(masks[0], grid.occupancy & ~unknown)


# -- round trips ------------------------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(
    occ=grids(max_side=9),
    res=st.sampled_from([0.01, 0.05, 0.1, 0.25, 1.0, 2.5]),
    ox=st.floats(-1e3, 1e3, allow_nan=False),
    oy=st.floats(-1e3, 1e3, allow_nan=False),
)
def test_grid_fields_grid_is_exact(occ, res, ox, oy):
    grid = GridMap(occ, resolution=res, origin=(ox, oy))
    assert grid_from_fields(occupancy_from_grid(grid)) == grid


@settings(max_examples=60, deadline=None)
@given(occ=grids(max_side=9), data=st.data())
def test_fields_grid_fields_is_exact_and_unknown_survives_with_its_mask(occ, data):
    h, w = occ.shape
    values = np.where(occ, 100, 0).astype(np.int8)
    unknown = data.draw(st.lists(st.booleans(), min_size=h * w, max_size=h * w))
    values.reshape(-1)[np.asarray(unknown, dtype=bool)] = -1
    fields = check_fields(values[::-1].reshape(-1), w, h, 0.05, (1.0, 2.0, 0.0))
    _, _, unk = occupancy_mod.occupancy_masks(fields)
    for policy in ("obstacle", "free"):
        grid = grid_from_fields(fields, unknown=policy)
        assert occupancy_from_grid(grid, unk) == fields
    known_only = check_fields(np.where(occ, 100, 0).astype(np.int8)[::-1].reshape(-1), w, h, 0.05)
    assert occupancy_from_grid(grid_from_fields(known_only)) == known_only


def test_message_resolution_float32_reads_back_as_the_decimal():
    f32 = float(np.float32(0.05))  # what a subscriber receives for 0.05
    assert f32 != 0.05
    msg = grid_msg_ns([0, 0], 2, 1, resolution=f32)
    assert grid_from_msg(msg).resolution == 0.05
    assert grid_from_msg(grid_msg_ns([0], 1, 1, resolution=float(np.float32(0.03)))).resolution == 0.03


# -- bad input --------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        (dict(data=[0] * 5, width=3, height=2, resolution=0.1), "has 5 values, but width x height is 3 x 2"),
        (dict(data=[], width=0, height=2, resolution=0.1), "width must be a positive integer"),
        (dict(data=[0, 0], width=2, height=1, resolution=0.0), "resolution must be positive"),
        (dict(data=[0, 300], width=2, height=1, resolution=0.1), "int8 values"),
        (dict(data=[0.5, 0], width=2, height=1, resolution=0.1), "must be integers"),
        (dict(data=[0, 0], width=2, height=1, resolution=0.1, origin=(0, 0, 0.3)), "yaw of 0.3 rad"),
        (dict(data=[0, 0], width=2, height=1, resolution=0.1, origin=(0, math.nan)), "finite"),
    ],
)
def test_bad_fields_are_refused(kwargs, needle):
    with pytest.raises(InputError, match="^") as exc:
        grid_from_occupancy(**kwargs)
    assert needle in str(exc.value) and "\n" not in str(exc.value)


def test_rotated_or_tilted_message_origin_is_refused():
    with pytest.raises(InputError, match="yaw of 0.5 rad"):
        grid_from_msg(grid_msg_ns([0], 1, 1, origin=pose_ns(0.0, 0.0, yaw=0.5)))
    tilted = pose_ns(q={"x": 0.1, "y": 0.0, "z": 0.0, "w": 0.995})
    with pytest.raises(InputError, match="tilted"):
        grid_from_msg(grid_msg_ns([0], 1, 1, origin=tilted))
    # a yaw of 0 after a quaternion round trip is accepted
    assert grid_from_msg(grid_msg_ns([0], 1, 1, origin=pose_ns(0.0, 0.0, yaw=1e-12))).origin[2] == 0.0


def test_inverse_needs_a_resolution():
    with pytest.raises(InputError, match="no resolution"):
        occupancy_from_grid(GridMap([[0]]))
    with pytest.raises(InputError, match="unknown mask has shape"):
        occupancy_from_grid(GridMap([[0, 0]], resolution=1.0), np.zeros((2, 2), dtype=bool))


# -- Path messages ----------------------------------------------------------------------------------


def test_path_msg_poses_and_headings():
    pts = [(0.0, 0.0), (1.0, 0.0), (1.0, 0.0), (1.0, 2.0)]
    msg = path_msg(pts, stamp=5 * 10**9 + 7, frame_id="odom", kit=ns_kit())
    assert msg.header.frame_id == "odom" and (msg.header.stamp.sec, msg.header.stamp.nanosec) == (5, 7)
    assert all(p.header.frame_id == "odom" and p.header.stamp.sec == 5 for p in msg.poses)
    back = path_poses(msg)
    assert np.array_equal(back.xy, np.asarray(pts))
    assert np.allclose(back.yaw, headings(np.asarray(pts)), atol=1e-12)
    assert np.allclose(back.yaw, [0.0, math.pi / 2, math.pi / 2, math.pi / 2], atol=1e-12)
    assert back.frame_id == "odom" and back.stamp_ns == 5 * 10**9 + 7
    assert len(path_poses(path_msg([], kit=ns_kit()))) == 0


def test_path_msg_bad_points():
    with pytest.raises(InputError, match=r"\(N, 2\)"):
        path_msg([1.0, 2.0, 3.0], kit=ns_kit())
    with pytest.raises(InputError, match="finite"):
        path_msg([(0.0, math.inf)], kit=ns_kit())
    with pytest.raises(InputError, match="2 points but 1 yaw"):
        path_msg([(0, 0), (1, 1)], yaw=[0.0], kit=ns_kit())
    with pytest.raises(InputError, match="stamp"):
        path_msg([(0, 0)], stamp="now", kit=ns_kit())


def test_doctests_of_the_occupancy_modules():
    for mod in (occupancy_mod, messages):
        failed, _ = doctest.testmod(mod, optionflags=doctest.ELLIPSIS)
        assert failed == 0, mod.__name__
