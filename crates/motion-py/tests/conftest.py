"""Shared fixtures: the motion-cli binary, the bundled poses, a timestamped trajectory."""

import os
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

import rational_motion as rm

ROOT = pathlib.Path(__file__).resolve().parents[3]
POSES = ROOT / "assets" / "poses.txt"


def _cli_path():
    """motion-cli: $MOTION_CLI, else the debug build in $CARGO_TARGET_DIR (or target/),
    brought up to date by cargo (a no-op when it is) so that a stale binary never answers."""
    given = os.environ.get("MOTION_CLI")
    if given:
        return pathlib.Path(given)
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    if not target.is_absolute():
        target = ROOT / target
    exe = target / "debug" / ("motion-cli.exe" if os.name == "nt" else "motion-cli")
    cargo = shutil.which("cargo")
    if cargo is not None:
        subprocess.run([cargo, "build", "--quiet", "-p", "motion-cli"], cwd=ROOT, check=True)
    elif not exe.exists():
        pytest.skip("motion-cli is not built and cargo is not on PATH")
    return exe


@pytest.fixture(scope="session")
def cli():
    """Runs motion-cli with arguments; returns the completed process (text)."""
    exe = _cli_path()

    def run(*args, check=True):
        p = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"motion-cli {' '.join(map(str, args))} failed:\n{p.stderr}")
        return p

    return run


@pytest.fixture(scope="session")
def poses_file():
    return POSES


def helix(n, seed=1):
    """n poses on a noisy helix, turning about z, with times in seconds."""
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 4.0 * np.pi, n)
    t = np.stack([np.cos(s), np.sin(s), 0.1 * s], axis=1) + 1e-3 * rng.standard_normal((n, 3))
    half = 0.5 * (s + 0.05 * rng.standard_normal(n))
    axis = np.array([0.1, 0.2, 1.0]) / np.linalg.norm([0.1, 0.2, 1.0])
    q = np.concatenate([np.sin(half)[:, None] * axis, np.cos(half)[:, None]], axis=1)
    times = 1_000.0 + np.arange(n) * 0.05 + 0.01 * rng.random(n)
    return q, t, times


@pytest.fixture()
def tum_file(tmp_path):
    """A TUM file of 200 timestamped helix poses, written by write_poses."""
    q, t, times = helix(200)
    path = tmp_path / "helix.tum"
    rm.write_poses(path, (q, t), times, format="tum")
    return path
