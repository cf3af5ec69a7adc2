"""ROS bags through read_poses: the rosbag2 .db3 and ROS 1 bags of the fuzz corpus
(written by motion-io's tests, which check that the committed files read as fresh
ones): detected by their magic bytes, their stamps, their errors."""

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
