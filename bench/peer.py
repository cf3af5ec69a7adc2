#!/usr/bin/env python3
"""motion-core against scipy, side by side, on the same 8-dimensional data and knots.

Runs the motion-core timing example (which writes the data: dual-quaternion images of
a seeded smooth random walk, chord parameters, averaged knots), then times scipy on
those very arrays, and prints one table with the ratios. Not part of `cargo test`.

    bench/setup            # once: a virtual environment with numpy and scipy from PyPI
    bench/.venv/bin/python bench/peer.py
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
from scipy.interpolate import BSpline, make_interp_spline, make_lsq_spline, make_smoothing_spline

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


def main():
    print("building and timing motion-core ...", file=sys.stderr)
    cargo = subprocess.run(
        ["cargo", "run", "--quiet", "--release", "-p", "motion-core", "--example", "peer", "--", str(OUT)],
        cwd=ROOT, check=True, capture_output=True, text=True,
    )
    ours = json.loads(cargo.stdout)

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

    rows = [
        ("lsq 1e6 poses -> 1e4 ctrl, norm-eq", norm_eq, ours["lsq_free"]),
        ("lsq 1e6 poses -> 1e4 ctrl, qr", qr, ours["lsq_free"]),
        ("interpolation 1e5 poses", interp, ours["interp"]),
        ("evaluate 1e6 frames (ours: to 4x4 matrices)", evaluate, ours["sample_matrices"]),
        ("smoothing 1e5 poses, as many ctrl, fixed lambda", smoothing, ours["smooth_fixed"]),
        ("  ours with lambda by GCV (auto)", smoothing, ours["smooth_auto"]),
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


if __name__ == "__main__":
    main()
