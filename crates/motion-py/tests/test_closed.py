"""closed=True: a periodic motion through or near the poses, back to the first with
every derivative below the degree continuous (docs/math.md §16)."""

import numpy as np
import pytest

import rational_motion as rm


def ellipse(count=10):
    """Poses round an ellipse, the body turning twice about z (the quaternion comes back)."""
    a = 2 * np.pi * np.arange(count) / count
    q = np.stack([0.2 * np.sin(3 * a) * np.cos(a), 0.2 * np.sin(3 * a) * np.sin(a), np.sin(a), np.cos(a)], 1)
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    t = np.stack([3 * np.cos(a), 2 * np.sin(a), 0.3 * np.sin(2 * a)], 1)
    return q, t


@pytest.mark.parametrize("method", ["dq", "polar"])
@pytest.mark.parametrize("degree", [2, 3, 5])
def test_closed_interpolation_passes_every_pose_and_has_no_seam(method, degree):
    q, t = ellipse()
    m = rm.fit((q, t), degree=degree, method=method, closed=True)
    assert m.closed and m.mode == "interpolation"
    assert np.abs(m.residuals).max() < 1e-8
    assert np.abs(m.at(1.0) - m.at(0.0)).max() < 1e-9
    v = m.velocities(u=[0.0, 1.0])
    assert np.abs(v[1] - v[0]).max() < 1e-9
    if degree >= 3:
        acc = m.accelerations(u=[0.0, 1.0])
        assert np.abs(acc[1] - acc[0]).max() < 1e-9
    # the distinct control points, then the first `degree` again
    cp = m.control_points
    assert cp.shape == (10 + degree, 8)
    assert np.array_equal(cp[10:], cp[:degree])


def test_an_open_fit_does_not_close():
    q, t = ellipse()
    m = rm.fit((q, t))
    assert not m.closed
    assert np.abs(m.at(1.0) - m.at(0.0)).max() > 0.1


def test_closed_approximation_and_bspline():
    q, t = ellipse(40)
    m = rm.fit((q, t), ctrl=12, closed=True)
    assert m.mode == "approximation" and m.closed
    assert np.abs(m.at(1.0) - m.at(0.0)).max() < 1e-9
    assert np.abs(m.residuals[:, 0]).max() < 0.05
    b = rm.bspline(ellipse(6), closed=True, weights=[1, 2, 1, 1, 3, 1])
    assert b.closed and b.control_points.shape == (9, 8)
    assert np.abs(b.at(1.0) - b.at(0.0)).max() < 1e-9


def test_closed_motions_survive_json():
    m = rm.fit(ellipse(), closed=True)
    back = rm.Motion.from_json(m.to_json(resolution=10))
    assert back.closed
    assert np.array_equal(back.sample(50), m.sample(50))


def test_bad_loops_say_what_to_change():
    q, t = ellipse()
    with pytest.raises(rm.MotionError, match="at least 3 are needed for a closed motion"):
        rm.fit((q[:2], t[:2]), closed=True)
    with pytest.raises(rm.MotionError, match="does not combine with smoothing"):
        rm.fit((q, t), closed=True, smooth="auto")
    with pytest.raises(rm.MotionError, match="a loop has no ends"):
        rm.fit((q, t), closed=True, free_ends=True, ctrl=5)
    with pytest.raises(rm.MotionError, match="one less than the loop's distinct control points"):
        rm.fit((q[:4], t[:4]), closed=True, degree=4)
    # one full turn about z: the quaternion ends in the other hemisphere
    a = np.pi * np.arange(8) / 8
    turning = (np.stack([0 * a, 0 * a, np.sin(a), np.cos(a)], 1), np.stack([np.cos(2 * a), np.sin(2 * a), 0 * a], 1))
    with pytest.raises(rm.MotionError, match="pose 7 and pose 0 point into opposite hemispheres"):
        rm.fit(turning, closed=True)
    with pytest.raises(rm.MotionError, match="the motion is closed"):
        rm.fit((q, t), closed=True).refine(0.5)
