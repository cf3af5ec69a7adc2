"""Threads calling in parallel get the serial results; the GIL is released while
core fits and samples."""

import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import rational_motion as rm
from conftest import helix


def job(k):
    q, t, times = helix(300 + k, seed=k)
    m = rm.fit((q, t), times, ctrl=40 + k % 5, method="polar" if k % 2 else "dq")
    return m.sample(500), m.velocities(50), m.to_json(20)


def test_parallel_calls_equal_serial_ones():
    serial = [job(k) for k in range(8)]
    with ThreadPoolExecutor(max_workers=8) as pool:
        parallel = list(pool.map(job, range(8)))
    for (a, b, c), (x, y, z) in zip(serial, parallel):
        np.testing.assert_array_equal(a, x)
        np.testing.assert_array_equal(b, y)
        assert c == z


def test_one_motion_shared_by_threads():
    q, t, times = helix(400)
    m = rm.fit((q, t), times, ctrl=50)
    expected = m.sample(2000)
    with ThreadPoolExecutor(max_workers=6) as pool:
        results = list(pool.map(lambda _: m.sample(2000), range(12)))
    for r in results:
        np.testing.assert_array_equal(r, expected)
    # residuals are computed once, on first use, by whichever thread asks first
    with ThreadPoolExecutor(max_workers=6) as pool:
        rs = list(pool.map(lambda _: m.residuals, range(6)))
    for r in rs:
        np.testing.assert_array_equal(r, rs[0])


def test_the_gil_is_released_during_sampling():
    q, t, _ = helix(200)
    m = rm.fit((q, t), ctrl=60)
    ticks = 0
    done = threading.Event()

    def count():
        nonlocal ticks
        while not done.is_set():
            ticks += 1
            time.sleep(0)

    counter = threading.Thread(target=count)
    counter.start()
    try:
        start = time.perf_counter()
        before = ticks
        while time.perf_counter() - start < 0.3:
            m.sample(200_000)
        during = ticks - before
    finally:
        done.set()
        counter.join()
    # with the GIL held for whole samplings the counter would stall between them only
    assert during > 100, during
