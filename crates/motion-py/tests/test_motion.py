"""Round trips and checks against independent references."""

import numpy as np
import pytest

import rational_motion as rm
from conftest import helix


@pytest.fixture(scope="module")
def timed():
    q, t, times = helix(120)
    return rm.fit((q, t), times, ctrl=30), times


def test_trajectory_views_agree():
    q, t, times = helix(50)
    traj = rm.Trajectory((q, t), times)
    assert len(traj) == 50 and traj.format == "json"
    np.testing.assert_array_equal(traj.times, times)
    np.testing.assert_allclose(traj.quaternions, q / np.linalg.norm(q, axis=1)[:, None], atol=1e-15)
    m = traj.matrices()
    assert m.shape == (50, 4, 4) and m.flags.c_contiguous
    np.testing.assert_array_equal(m[:, :3, 3], t)
    np.testing.assert_array_equal(m[:, 3], np.tile([0, 0, 0, 1.0], (50, 1)))
    # R from the quaternion, by the textbook formula
    x, y, z, w = traj.quaternions.T
    r00 = 1 - 2 * (y * y + z * z)
    r10 = 2 * (x * y + w * z)
    np.testing.assert_allclose(m[:, 0, 0], r00, atol=1e-15)
    np.testing.assert_allclose(m[:, 1, 0], r10, atol=1e-15)
    again = rm.Trajectory(m, times)
    np.testing.assert_allclose(again.matrices(), m, atol=1e-15)


@pytest.mark.parametrize("fmt", ["tum", "euroc", "kitti", "seed", "json"])
def test_pose_files_round_trip(tmp_path, fmt):
    q, t, times = helix(30)
    path = tmp_path / f"p.{fmt}"
    keep_times = fmt in ("tum", "euroc", "json")
    rm.write_poses(path, (q, t), times if keep_times else None, format=fmt)
    back = rm.read_poses(path, format=fmt)
    assert len(back) == 30
    atol = 0 if fmt != "kitti" else 1e-15
    np.testing.assert_allclose(back.translations, t, rtol=0, atol=atol)
    if fmt == "euroc":  # nanoseconds
        np.testing.assert_allclose(back.times, times, rtol=0, atol=1e-9)
    elif keep_times:
        np.testing.assert_array_equal(back.times, times)


def test_json_round_trip_is_bit_for_bit(timed):
    m, _ = timed
    back = rm.Motion.from_json(m.to_json(7))
    for name in ["knots", "control_points", "weights", "params", "residuals"]:
        np.testing.assert_array_equal(getattr(back, name), getattr(m, name))
    assert (back.degree, back.method, back.mode, back.radius) == (m.degree, m.method, m.mode, m.radius)
    assert back.time_span == m.time_span
    np.testing.assert_array_equal(back.sample(33), m.sample(33))
    assert back.to_json(7) == m.to_json(7)


def test_written_json_reads_back(tmp_path, timed):
    m, _ = timed
    m.write(tmp_path / "m.json", resolution=5)
    back = rm.Motion.from_json((tmp_path / "m.json").read_text())
    np.testing.assert_array_equal(back.control_points, m.control_points)


def test_interpolation_passes_through_the_poses():
    q, t, times = helix(25)
    m = rm.fit((q, t), times)
    assert m.mode == "interpolation"
    at = m.at_times(times)
    np.testing.assert_allclose(at[:, :3, 3], t, atol=1e-9)
    np.testing.assert_allclose(m.at(m.params), at, atol=1e-12)
    assert m.residuals.max() < 1e-6


def test_velocities_are_derivatives_of_the_poses(timed):
    m, times = timed
    (t0, t1) = m.time_span
    h = 1e-6
    us = np.linspace(0.1, 0.9, 9)
    v = m.velocities(u=us)
    plus, minus = m.at(us + h), m.at(us - h)
    dt = 2 * h * (t1 - t0)
    np.testing.assert_allclose(v[:, :3], (plus[:, :3, 3] - minus[:, :3, 3]) / dt, rtol=1e-5, atol=1e-6)
    # angular velocity: R' R^T = [omega]x
    r = m.at(us)[:, :3, :3]
    w = np.einsum("kij,kjl->kil", (plus[:, :3, :3] - minus[:, :3, :3]) / dt, r.transpose(0, 2, 1))
    omega = np.stack([w[:, 2, 1], w[:, 0, 2], w[:, 1, 0]], axis=1)
    np.testing.assert_allclose(v[:, 3:], omega, rtol=1e-5, atol=1e-6)
    # at times is at their parameters; body is R^T world
    taus = t0 + us * (t1 - t0)
    np.testing.assert_allclose(m.velocities(times=taus), v, atol=1e-12)
    body = m.velocities(u=us, frame="body")
    np.testing.assert_allclose(body[:, :3], np.einsum("kji,kj->ki", r, v[:, :3]), atol=1e-12)
    assert m.velocities(10).shape == (11, 6)


def test_accelerations_are_derivatives_of_the_velocities(timed):
    m, _ = timed
    (t0, t1) = m.time_span
    h = 1e-6
    us = np.linspace(0.13, 0.87, 7)
    a = m.accelerations(u=us)
    dv = (m.velocities(u=us + h) - m.velocities(u=us - h)) / (2 * h * (t1 - t0))
    np.testing.assert_allclose(a, dv, rtol=1e-4, atol=1e-4)


def test_imu_at_rest_reads_gravity():
    still = np.eye(4)[None].repeat(3, 0)
    still[:, :3, 3] = [1.0, 2.0, 3.0]
    m = rm.bspline(still, degree=2)
    readings = m.imu(np.linspace(0, 2, 11), duration=2.0)
    assert readings.shape == (11, 6)
    np.testing.assert_allclose(readings[:, :3], 0, atol=1e-12)
    np.testing.assert_allclose(readings[:, 3:], np.tile([0, 0, 9.81], (11, 1)), atol=1e-12)
    up = m.imu([0.0, 1.0], duration=2.0, gravity=[0, 0, -1.0])
    np.testing.assert_allclose(up[:, 5], 1.0, atol=1e-12)


def test_imu_is_the_body_frame_derivatives(timed):
    m, times = timed
    taus = np.linspace(times[0], times[-1], 50)
    readings = m.imu(taus)
    v = m.velocities(times=taus, frame="body")
    np.testing.assert_allclose(readings[:, :3], v[:, 3:], atol=1e-9)
    noisy = m.imu(taus, noise=[1.7e-4, 2e-3, 1.9e-5, 3e-3], seed=7)
    again = m.imu(taus, noise=[1.7e-4, 2e-3, 1.9e-5, 3e-3], seed=7)
    np.testing.assert_array_equal(noisy, again)
    assert not np.array_equal(noisy, readings)
    assert not np.array_equal(noisy, m.imu(taus, noise=[1.7e-4, 2e-3, 1.9e-5, 3e-3], seed=8))


def test_refine_keeps_every_frame(timed):
    m, _ = timed
    r = m.refine(insert=[0.25, 0.5, 0.5])
    assert len(r.control_points) == len(m.control_points) + 3
    assert len(r.knots) == len(m.knots) + 3
    np.testing.assert_allclose(r.sample(200), m.sample(200), atol=1e-12)
    np.testing.assert_array_equal(r.residuals, m.residuals)


def test_properties(timed):
    m, times = timed
    assert m.degree == 3 and m.method == "dq" and m.mode == "approximation"
    assert m.knots.shape == (30 + 3 + 1,)
    assert m.control_points.shape == (30, 8) and m.weights.shape == (30,)
    assert m.params.shape == (120,) and m.params[0] == 0 and m.params[-1] == 1
    np.testing.assert_allclose(m.params, (times - times[0]) / (times[-1] - times[0]), atol=1e-15)
    assert m.radius > 0 and m.flipped == [] and m.notes == []
    b = rm.bspline(helix(5)[:2])
    assert b.params is None and b.residuals is None and b.mode == "bspline"
    few = rm.fit(helix(3)[:2])
    assert few.degree == 2 and "3 poses allow degree 2 at most" in few.notes[0]
    assert "Motion(" in repr(m) and "Trajectory(" in repr(rm.Trajectory(helix(3)[:2]))


def test_csv_and_glb_writes(tmp_path, timed):
    m, _ = timed
    m.write(tmp_path / "m.csv", resolution=10, velocities=True)
    rows = (tmp_path / "m.csv").read_text().splitlines()
    assert len(rows) == 12 and len(rows[1].split(",")) == 1 + 16 + 6
    m.write(tmp_path / "m.glb", resolution=10)
    assert (tmp_path / "m.glb").read_bytes()[:4] == b"glTF"
