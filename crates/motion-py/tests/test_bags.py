"""ROS bags from Python: read_poses(path, topic=...) and tf="parent:child" (docs/math.md §15).

The rosbag2 .db3 and ROS 1 bags of the fuzz corpus (written by motion-io's tests, which
check that the committed files read as fresh ones): detected by their magic bytes, their
stamps, their errors. TF bags are written here by a minimal MCAP writer (records without
chunks or summary) and CDR encoder, so that the test needs nothing beyond numpy.
"""

import struct

import numpy as np
import pytest

import rational_motion as rm

from conftest import ROOT

CORPUS = ROOT / "fuzz" / "corpus"
# the seeds' stamps: 1700000000.123456789 s + k (1 s + 7 ns)
TIMES = [1_700_000_000.123456789 + k * 1.000000007 for k in range(3)]


@pytest.mark.parametrize(
    "path, fmt, topic, count",
    [
        ("db3/seed-good.db3", "rosbag2", None, 3),
        ("ros1/seed-good.bag", "rosbag1", "/pose", 3),
        ("ros1/seed-bz2.bag", "rosbag1", None, 2),
        ("ros1/seed-lz4.bag", "rosbag1", None, 2),
    ],
)
def test_bags_read_as_pose_files(path, fmt, topic, count):
    t = rm.read_poses(CORPUS / path, topic=topic)
    assert t.format == fmt
    assert len(t) == count
    np.testing.assert_allclose(t.times, TIMES[:count], rtol=0, atol=1e-6)
    # the translations put in: (k, k / 2, -1.25)
    np.testing.assert_array_equal(t.translations[:, 0], np.arange(count))
    np.testing.assert_array_equal(t.translations[:, 2], -1.25)


def test_bag_errors_say_where():
    with pytest.raises(rm.MotionError, match=r"no topic `/gt`: choose one of /path \(nav_msgs/Path\)"):
        rm.read_poses(CORPUS / "ros1" / "seed-good.bag", topic="/gt")
    with pytest.raises(rm.MotionError, match="several topics of poses"):
        rm.read_poses(CORPUS / "ros1" / "seed-good.bag")
    with pytest.raises(rm.MotionError, match="message 1 .* its 50 bytes end before the message does"):
        rm.read_poses(CORPUS / "db3" / "seed-short.db3")
    with pytest.raises(rm.MotionError, match="not a ROS 1 bag"):
        rm.read_poses(CORPUS / "db3" / "seed-good.db3", format="rosbag1")



@pytest.mark.parametrize("path, fmt", [("ros1/seed-tf.bag", "rosbag1"), ("db3/seed-tf.db3", "rosbag2")])
def test_tf_of_ros1_and_db3_bags(path, fmt):
    # world -> odom static (1, 2, 3), odom -> base at (k, 0.25, -1), turning about z
    t = rm.read_poses(CORPUS / path, tf=("world", "base"))
    assert t.format == fmt
    assert len(t) == 5
    assert t.notes == []
    np.testing.assert_allclose(t.times, [1_700_000_000 + 0.05 * k for k in range(5)], rtol=0, atol=1e-6)
    # the static link turns a quarter about x: odom's (k, 0.25, -1) is world's (k, 1, 0.25) + (1, 2, 3)
    want = np.array([[1.0 + k, 3.0, 3.25] for k in range(5)])
    np.testing.assert_allclose(t.translations, want, rtol=0, atol=1e-12)

MAGIC = b"\x89MCAP0\r\n"

TF_SCHEMA = """geometry_msgs/TransformStamped[] transforms
================================================================================
MSG: geometry_msgs/TransformStamped
std_msgs/Header header
string child_frame_id
Transform transform
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
================================================================================
MSG: geometry_msgs/Transform
Vector3 translation
Quaternion rotation
================================================================================
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z
================================================================================
MSG: geometry_msgs/Quaternion
float64 x
float64 y
float64 z
float64 w
"""


def _string(s):
    b = s.encode()
    return struct.pack("<I", len(b)) + b


def _record(opcode, content):
    return struct.pack("<BQ", opcode, len(content)) + content


def write_mcap(path, topics):
    """An MCAP file of tf2_msgs/msg/TFMessage topics: {name: [CDR message, ...]}."""
    out = [MAGIC, _record(0x01, _string("ros2") + _string("test_bags.py"))]
    schema = TF_SCHEMA.encode()
    out.append(
        _record(
            0x03,
            struct.pack("<H", 1)
            + _string("tf2_msgs/msg/TFMessage")
            + _string("ros2msg")
            + struct.pack("<I", len(schema))
            + schema,
        )
    )
    log_time = 1
    for channel, (name, messages) in enumerate(topics.items(), start=1):
        out.append(
            _record(
                0x04,
                struct.pack("<HH", channel, 1)
                + _string(name)
                + _string("cdr")
                + struct.pack("<I", 0),
            )
        )
        for k, data in enumerate(messages):
            out.append(_record(0x05, struct.pack("<HIQQ", channel, k, log_time, log_time) + data))
            log_time += 1
    out.append(_record(0x0F, struct.pack("<I", 0)))
    out.append(_record(0x02, struct.pack("<QQI", 0, 0, 0)))
    out.append(MAGIC)
    path.write_bytes(b"".join(out))


class Cdr:
    """Little-endian CDR, aligned from the end of the 4-byte encapsulation header."""

    def __init__(self):
        self.b = bytearray(b"\x00\x01\x00\x00")

    def align(self, n):
        while (len(self.b) - 4) % n:
            self.b.append(0)

    def u32(self, v):
        self.align(4)
        self.b += struct.pack("<I", v)

    def f64(self, v):
        self.align(8)
        self.b += struct.pack("<d", v)

    def string(self, s):
        self.u32(len(s) + 1)
        self.b += s.encode() + b"\x00"


def tf_message(transforms):
    """transforms: (parent, child, stamp ns, (x, y, z), (qx, qy, qz, qw)) each."""
    c = Cdr()
    c.u32(len(transforms))
    for parent, child, ns, t, q in transforms:
        c.u32(ns // 10**9)
        c.u32(ns % 10**9)
        c.string(parent)
        c.string(child)
        for v in (*t, *q):
            c.f64(v)
    return bytes(c.b)


T0 = 1_700_000_000_000_000_001
QUARTER_Z = (0.0, 0.0, np.sin(np.pi / 4), np.cos(np.pi / 4))


@pytest.fixture()
def robot(tmp_path):
    """world -> odom static (1 m along x, a quarter turn about z); odom -> base at five
    stamps, k m along x; map -> odom2 on /tf for its first 0.2 s only."""
    dynamic = [
        tf_message(
            [
                ("odom", "base", T0 + k * 100_000_000, (float(k), 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)),
                ("map", "odom2", T0 + k * 100_000_000, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)),
            ][: 1 if k > 2 else 2]
        )
        for k in range(5)
    ]
    dynamic += [
        tf_message([("odom2", "base2", T0 + k * 50_000_000, (0.0, float(k), 0.0), (0.0, 0.0, 0.0, 1.0))])
        for k in range(9)
    ]
    static = [tf_message([("world", "odom", 0, (1.0, 0.0, 0.0), QUARTER_Z)])]
    path = tmp_path / "robot.mcap"
    write_mcap(path, {"/tf": dynamic, "/tf_static": static})
    return path


def test_tf_chains_static_and_dynamic_links(robot):
    t = rm.read_poses(robot, tf="world:base")
    assert len(t) == 5 and t.format == "mcap"
    # the quarter turn takes k m along x to k m along y, then 1 m along x
    want = np.array([[1.0, k, 0.0] for k in range(5)])
    assert np.abs(t.translations - want).max() < 1e-12
    assert np.abs(np.abs(t.quaternions @ np.array(QUARTER_Z)) - 1.0).max() < 1e-12
    assert np.allclose(t.times - 1.7e9, 0.1 * np.arange(5) + 1e-9, atol=1e-6)
    assert t.notes == []
    pair = rm.read_poses(robot, tf=("world", "base"))
    assert np.array_equal(pair.translations, t.translations)


def test_stamps_outside_a_link_are_dropped_with_a_note(robot):
    t = rm.read_poses(robot, tf="map:base2")
    # odom2 -> base2 every 50 ms for 0.4 s; map -> odom2 only up to 0.2 s
    assert len(t) == 5
    assert np.abs(t.translations[:, 1] - np.arange(5)).max() < 1e-12
    assert t.notes == [
        "--tf map:base2: 4 of 9 stamps of odom2 -> base2 dropped: outside the stamps of "
        "map -> odom2 (1700000000.000000001 s to 1700000000.200000001 s)"
    ]


@pytest.mark.parametrize(
    "tf, match",
    [
        ("a:b:c", r"tf: --tf `a:b:c`: it names 3 frames"),
        ("world", r"tf: --tf `world`: no `:` between the two frames"),
        (("world", "a:b"), r"tf: a frame name holds `:`"),
        (3, r"tf: give \"parent:child\" or a pair"),
        ("world:nowhere", r"frame `nowhere` is in no transform of /tf or /tf_static; its frames: base, base2"),
        ("world:base2", r"no chain of transforms joins `world` and `base2`"),
    ],
)
def test_bad_chains_raise(robot, tf, match):
    with pytest.raises(rm.MotionError, match=match):
        rm.read_poses(robot, tf=tf)


def test_topic_and_tf_exclude_each_other(robot):
    with pytest.raises(rm.MotionError, match=r"both choose the poses: give one of them"):
        rm.read_poses(robot, topic="/tf", tf="world:base")


def test_topic_of_a_cli_written_bag(cli, tmp_path, tum_file):
    out = tmp_path / "gt.mcap"
    cli("convert", "--output-topic", "/gt", "-o", out, tum_file)
    t = rm.read_poses(out, topic="/gt")
    tum = rm.read_poses(tum_file)
    assert len(t) == len(tum) == 200
    assert np.abs(t.translations - tum.translations).max() == 0.0
    with pytest.raises(rm.MotionError, match=r"the bag has no topic `/nope`: choose one of /gt"):
        rm.read_poses(out, topic="/nope")
    with pytest.raises(rm.MotionError, match=r"the bag has no /tf or /tf_static topic to chain"):
        rm.read_poses(out, tf="map:base")
    with pytest.raises(rm.MotionError, match=r"chains the transforms of a bag, but this is not an MCAP file"):
        rm.read_poses(tum_file, tf="map:base")
