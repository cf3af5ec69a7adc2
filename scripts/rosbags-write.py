"""Writes the bags of scripts/check-rosbags with PyPI's rosbags (its own writers, not
ours): every pose type in ROS 1 bags (uncompressed, bz2, lz4 chunks) and rosbag2
bags (sqlite3 and mcap storage), and the EuRoC file of what was put in."""

import math
import sys
from pathlib import Path

import numpy as np

from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys import Stores, get_typestore

COUNT = 5
# stamps beyond 2^53 ns, odd nanoseconds: f64 seconds cannot hold them
SEC, NSEC = 1_700_000_000, 123_456_789


def stamp(k):
    return SEC + k, NSEC + 7 * k


def values(k):
    a = 0.3 + 0.1 * k
    return (k * 1.0, 0.5 * k, -1.25), (0.0, 0.0, math.sin(a), math.cos(a))


def message(ts, kind, k, ros1):
    T = ts.types
    sec, nsec = stamp(k)
    time = T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec)
    if ros1:
        header = T["std_msgs/msg/Header"](seq=k, stamp=time, frame_id="map")
    else:
        header = T["std_msgs/msg/Header"](stamp=time, frame_id="map")
    (x, y, z), (qx, qy, qz, qw) = values(k)
    point = T["geometry_msgs/msg/Point"](x=x, y=y, z=z)
    quat = T["geometry_msgs/msg/Quaternion"](x=qx, y=qy, z=qz, w=qw)
    pose = T["geometry_msgs/msg/Pose"](position=point, orientation=quat)
    cov = np.arange(36, dtype=np.float64)
    pwc = T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=cov)
    if kind == "geometry_msgs/msg/PoseStamped":
        return T[kind](header=header, pose=pose)
    if kind == "geometry_msgs/msg/PoseWithCovarianceStamped":
        return T[kind](header=header, pose=pwc)
    if kind == "geometry_msgs/msg/TransformStamped":
        v = T["geometry_msgs/msg/Vector3"](x=x, y=y, z=z)
        tf = T["geometry_msgs/msg/Transform"](translation=v, rotation=quat)
        return T[kind](header=header, child_frame_id="base", transform=tf)
    if kind == "nav_msgs/msg/Odometry":
        v = T["geometry_msgs/msg/Vector3"](x=x, y=y, z=z)
        twist = T["geometry_msgs/msg/Twist"](linear=v, angular=v)
        twc = T["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=cov)
        return T[kind](header=header, child_frame_id="base", pose=pwc, twist=twc)
    if kind == "nav_msgs/msg/Path":
        poses = [message(ts, "geometry_msgs/msg/PoseStamped", j, ros1) for j in range(k + 1)]
        return T[kind](header=header, poses=poses)
    raise ValueError(kind)


KINDS = [
    "geometry_msgs/msg/PoseStamped",
    "geometry_msgs/msg/PoseWithCovarianceStamped",
    "geometry_msgs/msg/TransformStamped",
    "nav_msgs/msg/Odometry",
    "nav_msgs/msg/Path",
]

def write(out):
    """Writes every bag, and expected.csv, under `out`."""
    ros1 = get_typestore(Stores.ROS1_NOETIC)
    ros2 = get_typestore(Stores.ROS2_JAZZY)
    for kind in KINDS:
        short = kind.split("/")[-1]
        for compression in [None, Writer1.CompressionFormat.BZ2, Writer1.CompressionFormat.LZ4]:
            name = compression.name.lower() if compression else "none"
            w = Writer1(out / f"{short}-{name}.bag")
            if compression:
                w.set_compression(compression)
            w.open()
            c = w.add_connection("/pose", kind, typestore=ros1)
            chatter = w.add_connection("/chatter", "std_msgs/msg/String", typestore=ros1)
            for k in range(COUNT):
                w.write(c, 5 + k, ros1.serialize_ros1(message(ros1, kind, k, True), kind))
                text = ros1.types["std_msgs/msg/String"](data="hello")
                w.write(chatter, 6 + k, ros1.serialize_ros1(text, "std_msgs/msg/String"))
            w.close()
        for plugin in [StoragePlugin.SQLITE3, StoragePlugin.MCAP]:
            w = Writer2(out / f"{short}-{plugin.name.lower()}", version=9, storage_plugin=plugin)
            w.open()
            c = w.add_connection("/pose", kind, typestore=ros2)
            for k in range(COUNT):
                w.write(c, 5 + k, ros2.serialize_cdr(message(ros2, kind, k, False), kind))
            w.close()

    with open(out / "expected.csv", "w") as f:
        f.write("#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []\n")
        for k in range(COUNT):
            sec, nsec = stamp(k)
            (x, y, z), (qx, qy, qz, qw) = values(k)
            f.write(f"{sec}{nsec:09d},{x!r},{y!r},{z!r},{qw!r},{qx!r},{qy!r},{qz!r}\n")


def compare(got_path, want_path):
    """Stamps equal digit for digit, values to 1e-12 (libm's last bit differs)."""
    got = [l.split(",") for l in open(got_path).read().splitlines()[1:]]
    want = [l.split(",") for l in open(want_path).read().splitlines()[1:]]
    assert len(got) == len(want), (len(got), len(want))
    for g, w in zip(got, want):
        assert g[0] == w[0], (g[0], w[0])
        assert all(abs(float(a) - float(b)) <= 1e-12 for a, b in zip(g[1:], w[1:])), (g, w)


if __name__ == "__main__":
    if sys.argv[1] == "write":
        write(Path(sys.argv[2]))
    else:
        compare(sys.argv[2], sys.argv[3])
