"""The GIL is released while C++ plans and flies, and Ctrl-C still interrupts
(python/src/core.hpp: without_gil, python_cancel_check)."""

from __future__ import annotations

import hashlib
import os
import signal
import threading
import time

import pytest

import skyrelay
from conftest import NO_RENDER

# Algorithm 1 on a shrunk layout: plans in about 1.5 s.
ALG1_SMALL = {**NO_RENDER, "planner.algorithm": "alg1", "ground_nodes.count": 4,
              "area.side_m": 400}


def _wall(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def _hash_work() -> None:
    buf = b"x" * (32 << 20)
    for _ in range(4):
        hashlib.sha256(buf).digest()  # releases the GIL: a reference of parallel work


def _parallel(fn) -> float:
    threads = [threading.Thread(target=fn) for _ in range(2)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return time.perf_counter() - t0


def _ratio(fn) -> float:
    """Best of three two-thread wall times over best of three serial pairs."""
    serial = min(_wall(lambda: (fn(), fn())) for _ in range(3))
    return min(_parallel(fn) for _ in range(3)) / serial


@pytest.mark.timing
@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="needs two cores")
def test_two_threads_plan_faster_than_in_series():
    s = skyrelay.Scenario.load(overrides=ALG1_SMALL)
    skyrelay.plan(s)  # warm up (vehicle tables, page faults)
    # Other processes taking the cores make any timing meaningless: a reference that releases
    # the GIL (hashlib) says whether two threads can run at once right now.
    reference = _ratio(_hash_work)
    if reference > 0.75:
        pytest.skip(f"the machine is busy: two hashing threads take {reference:.2f} of serial")
    ratio = _ratio(lambda: skyrelay.plan(s))
    assert ratio < 0.8, f"two threads planning take {ratio:.2f} of serial (reference {reference:.2f})"


def test_python_runs_while_another_thread_flies():
    s = skyrelay.Scenario.load(overrides=NO_RENDER)  # the default hover, a 1 s rigid-body flight
    p = skyrelay.plan(s)
    worker = threading.Thread(target=skyrelay.fly, args=(s, p))
    ticks = 0
    t0 = time.perf_counter()
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.001)
    elapsed = time.perf_counter() - t0
    # Holding the GIL, the flight would leave this loop no turn until it returned (a tick or
    # two); released, the loop ticks about every millisecond (40 per second even when busy).
    assert elapsed > 0.2
    assert ticks > 40 * elapsed, f"{ticks} ticks in {elapsed:.2f} s"


def test_ctrl_c_interrupts_planning():
    s = skyrelay.Scenario.load(overrides={**NO_RENDER, "planner.algorithm": "alg1"})  # ~3 s
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    t0 = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        skyrelay.plan(s)
    elapsed = time.perf_counter() - t0
    timer.join()
    assert elapsed < 2.0, f"interrupted after {elapsed:.2f} s"


def test_ctrl_c_interrupts_a_flight():
    s = skyrelay.Scenario.load(overrides={**NO_RENDER, "uav.battery_wh": 200})  # ~4 s of flight
    p = skyrelay.plan(s)
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    t0 = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        skyrelay.fly(s, p)
    elapsed = time.perf_counter() - t0
    timer.join()
    assert elapsed < 2.0, f"interrupted after {elapsed:.2f} s"
