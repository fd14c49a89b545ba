"""The GIL is released while C++ plans and flies, and Ctrl-C still interrupts
(python/src/core.hpp: without_gil, python_cancel_check)."""

from __future__ import annotations

import os
import signal
import threading
import time

import pytest

import skyrelay
from conftest import QUICK

# Algorithm 1 on a shrunk layout: plans in about 1.5 s.
ALG1_SMALL = {**QUICK, "planner.algorithm": "alg1", "ground_nodes.count": 4,
              "area.side_m": 400}


def _ticks_while(target, *args) -> tuple[int, float]:
    """Runs target(*args) in a thread; counts this thread's 1 ms sleeps until it returns."""
    worker = threading.Thread(target=target, args=args)
    ticks = 0
    t0 = time.perf_counter()
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    return ticks, time.perf_counter() - t0


# Whether two threads finish faster than in series depends on what else the machine runs, so
# that speed-up is measured in bench/python_gil_bench.py, not asserted here. What is asserted
# cannot depend on load: while C++ works, other Python threads run, and two threads planning
# at once get exactly the plans of one thread planning twice.


def test_python_runs_while_another_thread_plans():
    s = skyrelay.Scenario.load(overrides=ALG1_SMALL)
    ticks, elapsed = _ticks_while(skyrelay.plan, s)
    # Holding the GIL, planning would leave this loop no turn until it returned (a tick or
    # two); released, the loop ticks about every millisecond (40 per second even when busy).
    assert elapsed > 0.2
    assert ticks > 40 * elapsed, f"{ticks} ticks in {elapsed:.2f} s"


def test_two_threads_planning_at_once_get_the_plans_of_one():
    s = skyrelay.Scenario.load(overrides=ALG1_SMALL)
    serial = skyrelay.plan(s)
    results = [None, None]

    def work(i):
        results[i] = skyrelay.plan(s)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results:
        assert r.r_min_bits == serial.r_min_bits
        assert (r.position_m == serial.position_m).all()
        assert (r.served_gn == serial.served_gn).all()


def test_python_runs_while_another_thread_flies():
    s = skyrelay.Scenario.load(overrides=QUICK)  # the default hover, a 1 s rigid-body flight
    p = skyrelay.plan(s)
    ticks, elapsed = _ticks_while(skyrelay.fly, s, p)
    # Holding the GIL, the flight would leave this loop no turn until it returned (a tick or
    # two); released, the loop ticks about every millisecond (40 per second even when busy).
    assert elapsed > 0.2
    assert ticks > 40 * elapsed, f"{ticks} ticks in {elapsed:.2f} s"


@pytest.fixture
def sigint_raises():
    """Python's own SIGINT handler, even where the test runner started with SIGINT ignored
    (then Python installs none)."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def test_ctrl_c_interrupts_planning(sigint_raises):
    s = skyrelay.Scenario.load(overrides={**QUICK, "planner.algorithm": "alg1"})  # ~3 s
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    t0 = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        skyrelay.plan(s)
    elapsed = time.perf_counter() - t0
    timer.join()
    assert elapsed < 2.0, f"interrupted after {elapsed:.2f} s"


def test_ctrl_c_interrupts_a_flight(sigint_raises):
    s = skyrelay.Scenario.load(overrides={**QUICK, "uav.battery_wh": 200})  # ~4 s of flight
    p = skyrelay.plan(s)
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    t0 = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        skyrelay.fly(s, p)
    elapsed = time.perf_counter() - t0
    timer.join()
    assert elapsed < 2.0, f"interrupted after {elapsed:.2f} s"
