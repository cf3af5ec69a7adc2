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


def test_smoothing_a_loop_pulls_a_wobble_in_and_keeps_the_seam():
    q, t = ellipse(40)
    clean = t.copy()
    t = t + np.stack([0 * t[:, 0], 0 * t[:, 0], 0.05 * (-1.0) ** np.arange(40)], 1)
    m = rm.fit((q, t), closed=True, smooth="auto", params="uniform")
    assert m.closed and m.mode == "approximation"
    s = m.smoothing
    assert s["lambda"] > 0 and s["gcv"] > 0
    assert np.abs(m.at(1.0) - m.at(0.0)).max() < 1e-9
    v = m.velocities(u=[0.0, 1.0])
    assert np.abs(v[1] - v[0]).max() < 1e-9
    # at the poses' own parameters the loop is nearer the clean ellipse than the data
    frames = m.sample(40)[:40]
    off = np.abs(frames[:, 2, 3] - clean[:, 2])
    assert off.max() < 0.03 and off.mean() < 0.012
    # the weight given by hand is the same loop
    again = rm.fit((q, t), closed=True, smooth=s["lambda"], params="uniform")
    assert np.array_equal(again.control_points, m.control_points)


def test_closed_motions_survive_json():
    m = rm.fit(ellipse(), closed=True)
    back = rm.Motion.from_json(m.to_json(resolution=10))
    assert back.closed
    assert np.array_equal(back.sample(50), m.sample(50))


def test_bad_loops_say_what_to_change():
    q, t = ellipse()
    with pytest.raises(rm.MotionError, match="at least 3 are needed for a closed motion"):
        rm.fit((q[:2], t[:2]), closed=True)
    with pytest.raises(rm.MotionError, match="which degree 1 does not have"):
        rm.fit((q, t), closed=True, degree=1, smooth="auto")
    with pytest.raises(rm.MotionError, match="a loop has no ends"):
        rm.fit((q, t), closed=True, free_ends=True, ctrl=5)
    with pytest.raises(rm.MotionError, match="one less than the loop's distinct control points"):
        rm.fit((q[:4], t[:4]), closed=True, degree=4)
    # a closing step of half a turn about z: neither way back is the shorter
    a = np.pi / 2 * np.arange(4) / 3
    half = (np.stack([0 * a, 0 * a, np.sin(a), np.cos(a)], 1), np.stack([np.arange(4.0), np.arange(4.0) ** 2, 0 * a], 1))
    with pytest.raises(rm.MotionError, match="closing step from pose 3 back to pose 0 turns by 180 degrees"):
        rm.fit(half, closed=True, degree=2)
    m = rm.fit((q, t), closed=True)
    with pytest.raises(rm.MotionError, match="a closed motion's knots are simple .* given more than once"):
        m.refine([0.3, 0.3])
    with pytest.raises(rm.MotionError, match="is a breakpoint already"):
        m.refine(m.knots[m.degree + 2])
    with pytest.raises(rm.MotionError, match=r"strictly inside \(0, 1\)"):
        m.refine(0.0)


def test_a_refined_loop_stays_closed_and_samples_the_same():
    q, t = ellipse()
    for loop in (rm.fit((q, t), closed=True), rm.fit(orbit(), closed=True, degree=4)):
        finer = loop.refine([0.0123, 0.4321, 0.9876])
        assert finer.closed
        assert len(finer.knots) == len(loop.knots) + 3
        a, b = loop.sample(200), finer.sample(200)
        assert np.abs(a - b).max() < 1e-12
        assert np.abs(b[0] - b[-1]).max() < 1e-9


def orbit(count=8):
    """A camera orbiting the origin, looking at it (OpenCV: +z forward, -y up): the
    orientation turns once round, so the aligned quaternions end near -q_0."""
    a = 2 * np.pi * np.arange(count) / count
    c = np.stack([4 * np.cos(a), 4 * np.sin(a), np.full(count, 1.5)], 1)
    z = -c / np.linalg.norm(c, axis=1, keepdims=True)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    y = np.cross(z, x)
    m = np.tile(np.eye(4), (count, 1, 1))
    m[:, :3, :3] = np.stack([x, y, z], 2)
    m[:, :3, 3] = c
    return m


@pytest.mark.parametrize("method", ["dq", "polar"])
@pytest.mark.parametrize("degree", [2, 3, 5])
def test_an_orbit_turning_once_round_closes(method, degree):
    m = rm.fit(orbit(), degree=degree, method=method, closed=True)
    assert m.closed
    assert np.abs(m.residuals).max() < 1e-8
    # the same pose, velocity and acceleration at both ends
    assert np.abs(m.at(1.0) - m.at(0.0)).max() < 1e-9
    v = m.velocities(u=[0.0, 1.0])
    assert np.abs(v[1] - v[0]).max() < 1e-9
    if degree >= 3:
        acc = m.accelerations(u=[0.0, 1.0])
        assert np.abs(acc[1] - acc[0]).max() < 1e-9
    # anti-periodic: the repeated control points are the first ones negated
    cp = m.control_points
    assert np.array_equal(cp[8:], -cp[:degree])
    back = rm.Motion.from_json(m.to_json(resolution=10))
    assert back.closed and np.array_equal(back.sample(50), m.sample(50))
