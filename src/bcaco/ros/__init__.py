"""ROS 2: OccupancyGrid and Path messages, and a planner node (``bcaco ros-node``).

Importing this package needs no ROS: :mod:`bcaco.maps.ros_messages` duck-types messages, so the same
helpers serve rclpy's message classes and rosbags' dataclasses (through a
:class:`~bcaco.maps.ros_messages.MessageKit`). The node
(:mod:`bcaco.ros.node`) needs the ``ros`` extra (``pip install 'bcaco[ros]'``).
"""

from ..maps.ros_messages import (
    MessageKit,
    PathPoses,
    grid_from_msg,
    msg_from_grid,
    path_msg,
    path_poses,
    pose_xy_yaw,
    rclpy_kit,
    rosbags_kit,
    stamp_ns,
    yaw_from_quaternion,
)

__all__ = [
    "MessageKit",
    "PathPoses",
    "grid_from_msg",
    "msg_from_grid",
    "path_msg",
    "path_poses",
    "pose_xy_yaw",
    "rclpy_kit",
    "rosbags_kit",
    "stamp_ns",
    "yaw_from_quaternion",
]
