"""The binding gives the CLI's numbers: same file, same options, same output bytes."""

import numpy as np
import pytest

import rational_motion as rm

# (CLI options, keyword arguments), for the bundled four poses
FITS = [
    ([], {}),
    (["--degree", "2"], {"degree": 2}),
    (["--method", "polar"], {"method": "polar"}),
    (["--knots", "uniform", "--params", "centripetal"], {"knots": "uniform", "params": "centripetal"}),
    (["--degree", "2", "--ctrl", "3"], {"degree": 2, "ctrl": 3}),
    (["--degree", "2", "--ctrl", "3", "--free-ends"], {"degree": 2, "ctrl": 3, "free_ends": True}),
    (["--no-align", "--radius", "7.5"], {"align": False, "radius": 7.5}),
    (["--params", "uniform", "--knots", "0,0,0,0,1,1,1,1"], {"params": "uniform", "knots": [0, 0, 0, 0, 1, 1, 1, 1]}),
]

BSPLINES = [
    ([], {}),
    (["--degree", "2", "--weights", "1,4,1,1"], {"degree": 2, "weights": [1, 4, 1, 1]}),
    (["--degree", "2", "--knots", "0,0,0,0.3,1,1,1", "--method", "polar"], {"degree": 2, "knots": "0,0,0,0.3,1,1,1", "method": "polar"}),
]


def csv_matrices(text):
    """The CLI's CSV: u, m00..m33 (row-major), maybe six velocity columns."""
    rows = [line.split(",") for line in text.splitlines()[1:] if line]
    data = np.array(rows, dtype=np.float64)
    return data[:, 0], data[:, 1:17].reshape(-1, 4, 4), data[:, 17:]


@pytest.mark.parametrize("args,kwargs", FITS)
def test_fit_json_is_the_clis_byte_for_byte(cli, poses_file, args, kwargs):
    out = cli("fit", *args, "--format", "json", "--resolution", "37", poses_file).stdout
    motion = rm.fit(rm.read_poses(poses_file), **kwargs)
    assert motion.to_json(37) == out


@pytest.mark.parametrize("args,kwargs", BSPLINES)
def test_bspline_json_is_the_clis_byte_for_byte(cli, poses_file, args, kwargs):
    out = cli("bspline", *args, "--format", "json", poses_file).stdout
    assert rm.bspline(rm.read_poses(poses_file), **kwargs).to_json() == out


@pytest.mark.parametrize("args,kwargs", FITS[:5])
def test_sampled_matrices_and_velocities_equal_the_clis_csv(cli, poses_file, args, kwargs):
    out = cli("fit", *args, "--velocities", "--resolution", "50", poses_file).stdout
    u, ms, vs = csv_matrices(out)
    motion = rm.fit(rm.read_poses(poses_file), **kwargs)
    np.testing.assert_array_equal(u, np.arange(51) / 50)  # z / resolution, as core
    # the CSV goes through the frame sampler, sample() through the dense sampler:
    # the same motion, different summation order
    np.testing.assert_allclose(motion.sample(50), ms, rtol=0, atol=1e-12)
    # at(u) is the CSV's path: the very bits
    np.testing.assert_array_equal(motion.at(u), ms)
    np.testing.assert_array_equal(motion.velocities(50), vs)


def test_timed_fit_equals_the_cli_on_a_tum_file(cli, tum_file, tmp_path):
    out = cli("fit", "--ctrl", "40", "--format", "json", tum_file).stdout
    traj = rm.read_poses(tum_file)
    assert traj.format == "tum" and traj.times is not None
    motion = rm.fit(traj, ctrl=40)
    assert motion.time_span == (traj.times[0], traj.times[-1])
    assert motion.to_json() == out
    # the TUM output: timestamps and poses written the CLI's way
    motion.write(tmp_path / "py.tum", resolution=60)
    cli("fit", "--ctrl", "40", "--resolution", "60", "-o", tmp_path / "cli.tum", tum_file)
    assert (tmp_path / "py.tum").read_bytes() == (tmp_path / "cli.tum").read_bytes()


def test_arrays_give_what_the_file_gives(cli, tum_file):
    traj = rm.read_poses(tum_file)
    from_file = rm.fit(traj, ctrl=30, method="polar")
    from_pair = rm.fit((traj.quaternions, traj.translations), traj.times, ctrl=30, method="polar")
    # the unit quaternions read back are normalised again: equal to rounding
    np.testing.assert_allclose(from_pair.control_points, from_file.control_points, rtol=0, atol=1e-13)
    np.testing.assert_allclose(from_pair.params, from_file.params, rtol=0, atol=1e-15)
    from_matrices = rm.fit(traj.matrices(), traj.times, ctrl=30, method="polar")
    # matrices round the quaternions through R: equal to rounding
    np.testing.assert_allclose(from_matrices.sample(20), from_file.sample(20), atol=1e-12)


def test_tolerance_chooses_the_clis_count(cli, tum_file):
    p = cli("fit", "--tolerance", "0.01,0.5", "--format", "json", tum_file)
    motion = rm.fit(rm.read_poses(tum_file), tolerance=(0.01, 0.5))
    assert motion.to_json() == p.stdout
    n = len(motion.control_points)
    assert f"{n} control points" in p.stderr
    assert motion.residuals[:, 0].max() <= 0.01 and motion.residuals[:, 1].max() <= 0.5


def test_residuals_are_the_clis(cli, tum_file):
    import json

    saved = json.loads(cli("fit", "--ctrl", "25", "--format", "json", tum_file).stdout)["residuals"]
    r = rm.fit(rm.read_poses(tum_file), ctrl=25).residuals
    assert r.shape == (200, 2)
    expected = np.array([[p["translation"], p["rotation_deg"]] for p in saved["per_pose"]])
    np.testing.assert_array_equal(r, expected)
    assert r[:, 0].max() == saved["max_translation"] > 0


ERRORS = [
    (["--degree", "9"], {"degree": 9}, "degree"),
    (["--ctrl", "2"], {"ctrl": 2}, "ctrl"),
    (["--radius", "-1"], {"radius": -1.0}, "radius"),
    (["--knots", "0,0,1"], {"knots": "0,0,1"}, "knots"),
]


@pytest.mark.parametrize("args,kwargs,name", ERRORS)
def test_errors_carry_the_clis_message(cli, poses_file, args, kwargs, name):
    p = cli("fit", *args, poses_file, check=False)
    assert p.returncode == 1
    with pytest.raises(rm.MotionError) as e:
        rm.fit(rm.read_poses(poses_file), **kwargs)
    cli_message = p.stderr.strip().removeprefix("error: ").removeprefix(f"--{name}: ")
    assert str(e.value) == f"{name}: {cli_message}"


def test_parse_errors_are_placed_as_the_cli_places_them(cli, tmp_path):
    bad = tmp_path / "bad.tum"
    bad.write_text("1 0 0 0 0 0 0 1\n2 0 0 x 0 0 0 1\n")
    p = cli("fit", bad, check=False)
    with pytest.raises(rm.MotionError) as e:
        rm.read_poses(bad)
    assert str(e.value) == p.stderr.strip().removeprefix("error: ")
    assert f"{bad}:2:" in str(e.value)


@pytest.mark.parametrize(
    "args,kwargs",
    [
        (["--smooth", "1e-3"], {"smooth": 1e-3}),
        (["--smooth", "auto", "--ctrl", "50"], {"smooth": "auto", "ctrl": 50}),
        (["--smooth", "0.5", "--free-ends", "--method", "polar"], {"smooth": 0.5, "free_ends": True, "method": "polar"}),
    ],
)
def test_smoothed_fits_equal_the_clis(cli, tum_file, args, kwargs):
    import json

    out = cli("fit", *args, "--format", "json", tum_file).stdout
    motion = rm.fit(rm.read_poses(tum_file), **kwargs)
    assert motion.to_json() == out
    saved = json.loads(out)
    s = motion.smoothing
    assert s is not None and s["lambda"] > 0
    assert saved["smoothing"]["lambda"] == s["lambda"]
    assert saved["smoothing"]["gcv"] == s["gcv"]
    assert saved["mode"] == motion.mode == "approximation"
    assert rm.fit(rm.read_poses(tum_file)).smoothing is None


def test_refine_and_sample_of_a_saved_motion_equal_the_clis(cli, tum_file, tmp_path):
    saved = tmp_path / "m.json"
    cli("fit", "--ctrl", "30", "-o", saved, tum_file)
    motion = rm.Motion.from_json(saved.read_text())
    out = cli("refine", "--insert", "0.25,0.5,0.5", "--format", "json", saved).stdout
    assert motion.refine(insert=[0.25, 0.5, 0.5]).to_json() == out
    cli("sample", "--resolution", "23", "--velocities", "-o", tmp_path / "cli.csv", saved)
    motion.write(tmp_path / "py.csv", resolution=23, velocities=True)
    assert (tmp_path / "py.csv").read_bytes() == (tmp_path / "cli.csv").read_bytes()
    cli("sample", "--resolution", "9", "-o", tmp_path / "cli.glb", saved)
    motion.write(tmp_path / "py.glb", resolution=9)
    assert (tmp_path / "py.glb").read_bytes() == (tmp_path / "cli.glb").read_bytes()


def test_smooth_errors_carry_the_clis_message(cli, poses_file):
    p = cli("fit", "--smooth", "-1", poses_file, check=False)
    assert p.returncode == 1
    with pytest.raises(rm.MotionError) as e:
        rm.fit(rm.read_poses(poses_file), smooth=-1.0)
    assert str(e.value) == "smooth: " + p.stderr.strip().removeprefix("error: --smooth: ")
