"""The gap rule: times in gaps of the data are refused as times outside are."""

import json
import math

import numpy as np
import pytest

import rational_motion as rm
from conftest import helix


@pytest.fixture(scope="module")
def gapped():
    """A fit to 100 helix poses whose times jump by 3 s after pose 49."""
    q, t, times = helix(100)
    times = times + np.where(np.arange(100) >= 50, 3.0, 0.0)
    return rm.fit((q, t), times, ctrl=40), times


def test_a_time_in_the_gap_is_refused_and_named(gapped):
    m, times = gapped
    inside = times[10] + 0.02
    middle = 0.5 * (times[49] + times[50])
    with pytest.raises(rm.MotionError) as e:
        m.at_times([inside, middle, middle + 0.1])
    message = str(e.value)
    assert message.startswith(f"times: time {float(middle)!r} is in a gap of the data: ")
    assert f"between its times {float(times[49])!r} and {float(times[50])!r} (poses 49 and 50)" in message
    assert "(2 of 3 times are in gaps)" in message
    # the same rule for every way of sampling at times
    for sample in (
        lambda: m.velocities(times=[middle]),
        lambda: m.accelerations(times=[middle]),
        lambda: m.imu([inside, middle]),
    ):
        with pytest.raises(rm.MotionError, match="is in a gap of the data"):
            sample()


def test_the_gap_ends_and_times_near_them_are_inside(gapped):
    m, times = gapped
    # the gap's two poses are data times: their samples are the fitted poses there
    at = m.at_times([times[49], times[50]])
    us = (np.array([times[49], times[50]]) - times[0]) / (times[-1] - times[0])
    np.testing.assert_array_equal(at, m.at(us))
    # just before the gap, in a step of about 0.05 s, is inside
    assert m.at_times([times[49] - 0.01]).shape == (1, 4, 4)


def test_max_gap_moves_the_limit(gapped):
    m, times = gapped
    middle = 0.5 * (times[49] + times[50])
    step = times[50] - times[49]
    assert m.at_times([middle], max_gap=math.inf).shape == (1, 4, 4)
    assert m.at_times([middle], max_gap=step).shape == (1, 4, 4)
    with pytest.raises(rm.MotionError, match=r"longer than --max-gap"):
        m.at_times([middle], max_gap=step * (1 - 1e-9))
    # every ordinary step (about 0.05 s) becomes a gap below it
    with pytest.raises(rm.MotionError, match=r"\(poses 3 and 4\)"):
        m.at_times([0.5 * (times[3] + times[4])], max_gap=0.03)
    v = m.velocities(times=[middle], max_gap=10.0)
    assert v.shape == (1, 6) and np.all(np.isfinite(v))
    assert m.imu([times[49], middle], max_gap=math.inf).shape == (2, 6)


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, -math.inf])
def test_bad_limits_are_refused(gapped, bad):
    m, times = gapped
    with pytest.raises(rm.MotionError, match=r"^max_gap: the largest gap .* s is not a positive number of seconds"):
        m.at_times([times[3]], max_gap=bad)


def test_saved_motions_keep_the_rule(gapped):
    m, times = gapped
    text = m.to_json(4)
    saved = json.loads(text)
    assert saved["data_times"] == list(times)
    middle = 0.5 * (times[49] + times[50])
    back = rm.Motion.from_json(text)
    with pytest.raises(rm.MotionError, match="is in a gap of the data"):
        back.at_times([middle])
    assert back.at_times([middle], max_gap=math.inf).shape == (1, 4, 4)
    # refined motions too
    with pytest.raises(rm.MotionError, match="is in a gap of the data"):
        m.refine([0.5]).at_times([middle])
    # an older file without data times samples anywhere in its span
    del saved["data_times"]
    assert rm.Motion.from_json(json.dumps(saved)).at_times([middle]).shape == (1, 4, 4)
