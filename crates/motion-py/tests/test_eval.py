"""evaluate gives motion-cli eval's numbers, recovers a known alignment, and says what is wrong."""

import csv
import json

import numpy as np
import pytest

import rational_motion as rm
from conftest import helix


def qmul(a, b):
    """Hamilton products of quaternions x y z w, row by row."""
    ax, ay, az, aw = np.moveaxis(np.broadcast_to(a, np.broadcast_shapes(a.shape, b.shape)), -1, 0)
    bx, by, bz, bw = np.moveaxis(np.broadcast_to(b, np.broadcast_shapes(a.shape, b.shape)), -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def rotation(q):
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


# the estimate's frame: turned 0.7 rad about (1, 2, 3), shifted, scaled by 1.5
AXIS = np.array([1.0, 2.0, 3.0]) / np.linalg.norm([1.0, 2.0, 3.0])
FRAME_Q = np.append(np.sin(0.35) * AXIS, np.cos(0.35))
FRAME_T = np.array([3.0, -1.0, 0.5])
FRAME_S = 1.5


def seen_from_frame(q, t, noise=0.0, seed=7):
    rng = np.random.default_rng(seed)
    t = t + noise * rng.standard_normal(t.shape)
    return qmul(FRAME_Q, q), FRAME_S * t @ rotation(FRAME_Q).T + FRAME_T


@pytest.fixture()
def files(tmp_path):
    """A TUM ground truth of 200 helix poses, and a noisy estimate of it seen from
    FRAME, every other time, its clock 0.02 s ahead, running past the ground truth's end."""
    q, t, times = helix(200)
    gt = tmp_path / "gt.tum"
    rm.write_poses(gt, (q, t), times, format="tum")
    eq, et = seen_from_frame(q[::2], t[::2], noise=2e-3)
    est_times = times[::2] + 0.02
    est_times[-1] += 1.0  # outside the ground truth's times
    est = tmp_path / "est.tum"
    rm.write_poses(est, (eq, et), est_times, format="tum")
    return gt, est


CASES = [
    ([], {}),
    (["--align", "sim3"], {"align": "sim3"}),
    (["--align", "se3", "--relation", "full"], {"align": "se3", "relation": "full"}),
    (["--align", "sim3", "--time-offset", "auto", "--offset-range", "0.1"], {"align": "sim3", "time_offset": "auto", "offset_range": 0.1}),
    (["--align", "posyaw", "--up", "y", "--align-first", "30"], {"align": "posyaw", "up": "y", "align_first": 30}),
    (["--metric", "rpe", "--align", "sim3", "--delta", "0.5", "--delta-unit", "m", "--all-pairs"], {"metric": "rpe", "align": "sim3", "delta": 0.5, "delta_unit": "m", "all_pairs": True}),
    (["--align", "origin", "--association", "nearest", "--t-max-diff", "0.03", "--time-offset", "-0.02"], {"align": "origin", "association": "nearest", "t_max_diff": 0.03, "time_offset": -0.02}),
    (["--align", "sim3", "--association", "nearest", "--time-offset", "-0.02", "--relation", "angle-deg"], {"align": "sim3", "association": "nearest", "time_offset": -0.02, "relation": "angle-deg"}),
    (["--align", "se3", "--degree", "2", "--ctrl", "60", "--max-gap", "inf"], {"align": "se3", "degree": 2, "ctrl": 60, "max_gap": float("inf")}),
    (["--align", "sim3", "--smooth", "1e-6", "--method", "polar"], {"align": "sim3", "smooth": 1e-6, "method": "polar"}),
]


@pytest.mark.parametrize("args,kwargs", CASES)
def test_the_numbers_are_the_clis(cli, files, tmp_path, args, kwargs):
    gt, est = files
    table = tmp_path / "errors.csv"
    out = json.loads(cli("eval", *args, "--format", "json", "--errors", table, gt, est).stdout)
    r = rm.evaluate(str(gt), est, **kwargs)
    for key in ["metric", "relation", "association", "time_offset", "ground_truth_fit", "stats"]:
        assert r[key] == out[key], key
    a = r["align"]
    assert (a["kind"], a["poses"], a["scale"]) == (out["align"]["kind"], out["align"]["poses"], out["align"]["scale"])
    np.testing.assert_array_equal(a["rotation"], out["align"]["rotation"])
    np.testing.assert_array_equal(a["translation"], out["align"]["translation"])
    rows = list(csv.DictReader(table.open()))
    assert len(rows) == len(r["errors"]) == r["stats"]["count"]
    np.testing.assert_array_equal(r["errors"], [float(row["error"]) for row in rows])
    # the table's x y z is the aligned position at each error's pose
    k = np.searchsorted(r["indices"], r["error_indices"])
    np.testing.assert_array_equal(r["positions"][k], [[float(row[c]) for c in "xyz"] for row in rows])
    np.testing.assert_allclose(r["times"][k], [float(row["time"]) for row in rows], rtol=0, atol=1e-9)


def test_kitti_drift_is_the_clis(cli, tmp_path):
    # a straight 400 m drive at 1 m a frame, the estimate 2 % too long, without times
    n = 400
    q = np.tile([0.0, 0.0, 0.0, 1.0], (n, 1))
    t = np.c_[np.arange(n, dtype=float), np.zeros(n), np.zeros(n)]
    gt, est = tmp_path / "gt.kitti", tmp_path / "est.kitti"
    rm.write_poses(gt, (q, t), format="kitti")
    rm.write_poses(est, (q, 1.02 * t), format="kitti")
    table = tmp_path / "errors.csv"
    out = json.loads(cli("eval", "--metric", "kitti", "--format", "json", "--errors", table, gt, est).stdout)
    r = rm.evaluate(gt, est, metric="kitti")
    assert r["stats"] == out["stats"]
    rows = list(csv.DictReader(table.open()))
    columns = ["first", "last", "length", "translation_percent", "rotation_deg_per_100m"]
    np.testing.assert_array_equal(r["segments"], [[float(row[c]) for c in columns] for row in rows])
    np.testing.assert_array_equal(r["errors"], r["segments"][:, 3])
    assert r["association"]["kind"] == "index" and r["times"] is None
    assert len(r["errors"]) == r["stats"]["segments"] > 0
    # each segment ends on the first frame past L, 1 m further: 2 % of (L + 1) over L
    assert 2.0 < r["stats"]["translation_percent"] < 2.0 * 101 / 100
    np.testing.assert_allclose(r["errors"].mean(), r["stats"]["translation_percent"], rtol=1e-12)


def test_a_known_sim3_alignment_is_recovered():
    q, t, times = helix(150)
    gt = rm.Trajectory((q, t), times)
    est = rm.Trajectory(seen_from_frame(q, t), times)
    r = rm.evaluate(gt, est, align="sim3", association="nearest")
    a = r["align"]
    # the alignment takes the estimate back: x -> R^T (x - p) / s
    np.testing.assert_allclose(a["rotation"], rotation(FRAME_Q).T, atol=1e-9)
    np.testing.assert_allclose(a["scale"], 1 / FRAME_S, rtol=1e-9)
    np.testing.assert_allclose(a["translation"], -rotation(FRAME_Q).T @ FRAME_T / FRAME_S, atol=1e-9)
    np.testing.assert_allclose(r["positions"], t, atol=1e-9)
    assert r["stats"]["max"] < 1e-9
    assert r["association"] == {"kind": "nearest", "poses": 150, "scored": 150, "excluded": {"outside": 0, "in_gaps": 0, "gaps": 0, "unmatched": 0}}
    # without the scale, se3 leaves an error
    assert rm.evaluate(gt, est, align="se3", association="nearest")["stats"]["rmse"] > 0.1


def test_an_estimated_time_offset_is_found(files):
    gt, est = files
    r = rm.evaluate(gt, est, align="sim3", time_offset="auto", offset_range=0.1)
    # the offset moves the estimate's times onto the ground truth's: 0.02 s back
    assert abs(r["time_offset"]["seconds"] + 0.02) < 2e-3
    assert r["time_offset"]["std"] > 0
    assert r["ground_truth_fit"].startswith("dq, degree 3, 200 control points (interpolation)")
    g, e = rm.read_poses(gt).times, rm.read_poses(est).times + r["time_offset"]["seconds"]
    outside = np.count_nonzero((e < g[0]) | (e > g[-1]))
    assert r["association"]["excluded"]["outside"] == outside >= 1
    assert r["association"]["scored"] == 100 - outside


def test_repeated_ground_truth_times_are_approximated_and_noted(cli, tmp_path):
    q, t, times = helix(120)
    times[40] = times[39]  # one repeat
    gt = tmp_path / "gt.tum"
    rm.write_poses(gt, (q, t), times, format="tum")
    p = cli("eval", "--format", "json", "--align", "se3", gt, gt)
    out = json.loads(p.stdout)
    r = rm.evaluate(gt, gt, align="se3")
    assert r["ground_truth_fit"] == out["ground_truth_fit"] == "dq, degree 3, 30 control points (approximation), time parameters"
    assert r["stats"] == out["stats"]
    cli_notes = [line.removeprefix("note: ") for line in p.stderr.splitlines() if line.startswith("note: ")]
    assert r["notes"] == [n.replace("--ctrl or --smooth", "ctrl or smooth") for n in cli_notes]
    assert "1 timestamp repeats" in r["notes"][-1]


def cli_error(cli, *args):
    p = cli("eval", *args, check=False)
    assert p.returncode != 0
    return p.stderr.strip().removeprefix("error: ")


@pytest.mark.parametrize(
    "args,kwargs,cli_option,keyword",
    [
        (["--align-first", "5"], {"align_first": 5}, "--align-first", "align_first"),
        (["--metric", "rpe", "--delta", "1000", "--delta-unit", "m"], {"metric": "rpe", "delta": 1000, "delta_unit": "m"}, "--delta", "delta"),
        (["--association", "nearest", "--time-offset", "100"], {"association": "nearest", "time_offset": 100}, "--association nearest", 'association="nearest"'),
        (["--association", "index"], {"association": "index"}, "--association index", 'association="index"'),
    ],
)
def test_bad_options_raise_the_clis_message(cli, files, args, kwargs, cli_option, keyword):
    gt, est = files
    message = cli_error(cli, *args, gt, est)
    assert message.startswith(cli_option + ":"), message
    with pytest.raises(rm.MotionError) as e:
        rm.evaluate(gt, est, **kwargs)
    assert str(e.value) == keyword + message.removeprefix(cli_option)


def test_bad_arguments_say_which(files, tmp_path):
    gt, est = files
    for kwargs, start in [
        ({"metric": "ate"}, "metric: `ate` is not one of"),
        ({"align": "sim"}, "align: `sim` is not one of"),
        ({"time_offset": "soon"}, "time_offset: `soon` is neither"),
        ({"max_gap": -1.0}, "max_gap:"),
        ({"relation": "angle"}, "relation:"),
    ]:
        with pytest.raises(rm.MotionError, match="^" + start):
            rm.evaluate(gt, est, **kwargs)
    with pytest.raises(rm.MotionError, match="cannot open"):
        rm.evaluate(tmp_path / "missing.tum", est)
    q, t, _ = helix(10)
    untimed = rm.Trajectory((q, t))
    with pytest.raises(rm.MotionError, match='^association="spline": est has no timestamps'):
        rm.evaluate(gt, untimed, association="spline")
    with pytest.raises(rm.MotionError, match="^est: give a path, a Trajectory"):
        rm.evaluate(gt, 3.5)


def test_parallel_evaluations_equal_serial_ones():
    from concurrent.futures import ThreadPoolExecutor

    def job(k):
        q, t, times = helix(150 + 10 * k, seed=k)
        est = rm.Trajectory(seen_from_frame(q, t, noise=1e-3, seed=k), times + 0.01 * k)
        r = rm.evaluate(rm.Trajectory((q, t), times), est, align="sim3", time_offset="auto", offset_range=0.2)
        return r["stats"], r["errors"], r["time_offset"]

    serial = [job(k) for k in range(4)]
    with ThreadPoolExecutor(max_workers=4) as pool:
        parallel = list(pool.map(job, range(4)))
    for (s, e, o), (s2, e2, o2) in zip(serial, parallel):
        assert s == s2 and o == o2
        np.testing.assert_array_equal(e, e2)
