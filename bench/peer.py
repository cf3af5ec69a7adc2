#!/usr/bin/env python3
"""motion-core against scipy, side by side, on the same 8-dimensional data and knots.

Runs the motion-core timing example (which writes the data: dual-quaternion images of
a seeded smooth random walk, chord parameters, averaged knots), then times scipy on
those very arrays, and prints one table with the ratios. Not part of `cargo test`.

    bench/setup            # once: a virtual environment with numpy and scipy from PyPI
    bench/.venv/bin/python bench/peer.py
    bench/.venv/bin/python bench/peer.py --timed   # the robotics case alone
    bench/.venv/bin/python bench/peer.py --python  # the Python API against Rust alone
"""

import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import scipy
from scipy.interpolate import BSpline, CubicSpline, make_interp_spline, make_lsq_spline, make_smoothing_spline
from scipy.spatial.transform import Rotation, RotationSpline

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "bench" / "out"
REPEATS = int(os.environ.get("PEER_REPEATS", "5"))


def best(f, repeats=REPEATS):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return min(times)


def load(case):
    d = OUT / case
    x = np.fromfile(d / "x.f64", dtype="<f8")
    t = np.fromfile(d / "t.f64", dtype="<f8")
    y = np.fromfile(d / "y.f64", dtype="<f8").reshape(-1, 8)
    return x, t, y


def timed_case():
    """10^5 timestamped poses interpolated, evaluated at 10^6 instants with first and
    second derivatives: scipy's RotationSpline (rotations, order 0, 1, 2) plus a
    CubicSpline on the translations, built on the same times."""
    d = OUT / "timed"
    tau = np.fromfile(d / "tau.f64", dtype="<f8")
    at = np.fromfile(d / "at.f64", dtype="<f8")
    q = np.fromfile(d / "q.f64", dtype="<f8").reshape(-1, 4)  # x y z w, as scipy
    p = np.fromfile(d / "p.f64", dtype="<f8").reshape(-1, 3)
    rotations = Rotation.from_quat(q)
    # scipy's splines want times near zero for accuracy; the shift is part of the job
    result = {}

    def run():
        t = tau - tau[0]
        s = at - tau[0]
        rs = RotationSpline(t, rotations)
        cs = CubicSpline(t, p)
        result["r"] = rs(s)
        result["w"] = rs(s, 1)
        result["alpha"] = rs(s, 2)
        result["t"] = cs(s)
        result["v"] = cs(s, 1)
        result["a"] = cs(s, 2)

    elapsed = best(run, repeats=min(REPEATS, 3))
    ours = np.fromfile(d / "ours.f64", dtype="<f8").reshape(-1, 15)
    pick = slice(None, None, 1000)
    # different splines through the same data: they agree to the interpolation error
    # RotationSpline's rates are in the body frame: ours (world) rotated by R^T
    body = result["r"][pick].inv()
    ours[:, 9:12] = body.apply(ours[:, 9:12])
    ours[:, 12:15] = body.apply(ours[:, 12:15])
    names = [("translation", "t", 0), ("velocity", "v", 3), ("acceleration", "a", 6),
             ("angular velocity", "w", 9), ("angular acceleration", "alpha", 12)]
    agreement = {}
    for name, key, col in names:
        theirs = result[key][pick]
        diff = np.linalg.norm(ours[:, col:col + 3] - theirs, axis=1)
        agreement[name] = float(np.median(diff) / np.sqrt(np.mean(np.sum(theirs**2, axis=1))))
    return elapsed, agreement


def python_case(ours):
    """The Python API (rational_motion, a release build in the bench venv) fitting the
    lsq case's 10^6 poses from numpy arrays, against motion-core's fit of the same poses
    (`fit_from_poses`): what the binding adds is reading the arrays into core's poses."""
    import rational_motion as rm

    d = OUT / "lsq"
    q = np.fromfile(d / "q.f64", dtype="<f8").reshape(-1, 4)
    p = np.fromfile(d / "p.f64", dtype="<f8").reshape(-1, 3)
    # each motion is dropped before the clock stops, as the Rust loop drops its design
    elapsed = best(lambda: rm.fit((q, p), ctrl=10_000))
    m = rm.fit((q, p), ctrl=10_000)
    assert m.control_points.shape == (10_000, 8), m.control_points.shape
    return elapsed, len(q)


def main():
    if "--python" in sys.argv[1:]:
        print("building and timing motion-core ...", file=sys.stderr)
        cargo = subprocess.run(
            ["cargo", "run", "--quiet", "--release", "-p", "motion-core", "--example", "peer", "--", str(OUT)],
            cwd=ROOT, check=True, capture_output=True, text=True,
        )
        ours = json.loads(cargo.stdout)
        elapsed, n = python_case(ours)
        rust = ours["fit_from_poses"]
        print(f"fit of {n:.0e} poses -> 1e4 ctrl from numpy arrays: rational_motion {elapsed * 1e3:.1f} ms, "
              f"motion-core {rust * 1e3:.1f} ms ({elapsed / rust:.2f}x)")
        return
    only_timed = "--timed" in sys.argv[1:]
    print("building and timing motion-core ...", file=sys.stderr)
    env = dict(os.environ, **({"PEER_ONLY_TIMED": "1"} if only_timed else {}))
    cargo = subprocess.run(
        ["cargo", "run", "--quiet", "--release", "-p", "motion-core", "--example", "peer", "--", str(OUT)],
        cwd=ROOT, check=True, capture_output=True, text=True, env=env,
    )
    ours = json.loads(cargo.stdout)
    if only_timed:
        timed, agreement_timed = timed_case()
        print(f"1e5 timed poses + 1e6 samples with vel + acc: scipy {timed * 1e3:.1f} ms, "
              f"motion-core {ours['timed'] * 1e3:.1f} ms ({ours['threads']} threads, "
              f"{timed / ours['timed']:.1f}x), {ours['timed_one_thread'] * 1e3:.1f} ms "
              f"on 1 thread ({timed / ours['timed_one_thread']:.1f}x)")
        print("median |ours - scipy| / rms(scipy) at 1000 instants: " +
              ", ".join(f"{k} {v:.1e}" for k, v in agreement_timed.items()))
        return

    print("timing scipy ...", file=sys.stderr)
    x, t, y = load("lsq")
    k = 3
    norm_eq = best(lambda: make_lsq_spline(x, y, t, k=k, method="norm-eq"))
    qr = best(lambda: make_lsq_spline(x, y, t, k=k, method="qr"), repeats=1)  # ~50 s a run
    # same curve: scipy's free-end least squares is motion-core's Ends::Free
    spline = make_lsq_spline(x, y, t, k=k, method="norm-eq")
    c = np.fromfile(OUT / "lsq" / "c.f64", dtype="<f8").reshape(-1, 8)
    agreement = float(np.max(np.abs(spline.c - c)) / np.max(np.abs(c)))
    u = np.linspace(0.0, 1.0, ours["frames"])
    curve = BSpline(t, c, k)
    evaluate = best(lambda: curve(u))

    xi, ti, yi = load("interp")
    interp = best(lambda: make_interp_spline(xi, yi, k=k, t=ti))

    xs, _, ys = load("smooth")
    lam = ours["smooth_lambda"]
    smoothing = best(lambda: [make_smoothing_spline(xs, ys[:, c], lam=lam) for c in range(8)], repeats=1)
    fitted = np.stack([make_smoothing_spline(xs, ys[:, c], lam=lam)(xs) for c in range(8)], axis=1)
    f = np.fromfile(OUT / "smooth" / "f.f64", dtype="<f8").reshape(-1, 8)
    smooth_agreement = float(np.max(np.abs(fitted - f)) / np.max(np.abs(f)))
    timed, agreement_timed = timed_case()

    rows = [
        ("lsq 1e6 poses -> 1e4 ctrl, norm-eq", norm_eq, ours["lsq_free"]),
        ("lsq 1e6 poses -> 1e4 ctrl, qr", qr, ours["lsq_free"]),
        ("interpolation 1e5 poses", interp, ours["interp"]),
        ("evaluate 1e6 frames (ours: to 4x4 matrices)", evaluate, ours["sample_matrices"]),
        ("smoothing 1e5 poses, as many ctrl, fixed lambda", smoothing, ours["smooth_fixed"]),
        ("  ours with lambda by GCV (auto)", smoothing, ours["smooth_auto"]),
        ("1e5 timed poses + 1e6 samples, vel + acc", timed, ours["timed"]),
        ("  the same, motion-core on 1 thread", timed, ours["timed_one_thread"]),
    ]
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
          f"python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}; "
          f"motion-core on {ours['threads']} threads")
    print(f"{'case':<46} {'scipy':>10} {'motion-core':>12} {'ratio':>8}")
    for name, theirs, mine in rows:
        print(f"{name:<46} {theirs * 1e3:>8.1f}ms {mine * 1e3:>10.1f}ms {theirs / mine:>7.1f}x")
    print(f"{'motion-core fit from 1e6 poses (images, chord, knots, lsq)':<60} {ours['fit_from_poses'] * 1e3:.1f}ms")
    print(f"{'motion-core fit from 1e5 poses (interpolation)':<60} {ours['interp_from_poses'] * 1e3:.1f}ms")
    print(f"{'motion-core fit peak memory / pose array':<60} "
          f"{ours['fit_peak_rss'] / 2**20:.0f} MiB / {ours['pose_array_bytes'] / 2**20:.0f} MiB "
          f"= {ours['fit_peak_rss'] / ours['pose_array_bytes']:.2f}x")
    print(f"control points agree with scipy's to {agreement:.1e} (relative)")
    print(f"smoothing: lambda {lam:.3e} (GCV {ours['smooth_gcv']:.3e}, tr H {ours['smooth_trace']:.1f}); "
          f"auto / fixed = {ours['smooth_auto'] / ours['smooth_fixed']:.1f}x; "
          f"smoothed values agree with scipy's (knots at every x) to {smooth_agreement:.1e} (relative)")
    print("timed case, median |ours - scipy| / rms(scipy) at 1000 instants: " +
          ", ".join(f"{k} {v:.1e}" for k, v in agreement_timed.items()))
    try:
        elapsed, _ = python_case(ours)
    except ImportError:
        print("rational_motion is not installed in this environment (bench/setup installs it)")
    else:
        print(f"{'Python API fit from 1e6 poses (numpy arrays), / motion-core':<60} {elapsed * 1e3:.1f}ms "
              f"= {elapsed / ours['fit_from_poses']:.2f}x")


if __name__ == "__main__":
    main()
