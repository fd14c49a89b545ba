"""Native objects shared between Python threads (python/src/runs.cpp: SharedSession;
python/skyrelay/env.py: RelayEnv's lock): concurrent calls take turns, results are those of
one thread, a closed object raises; and Python checks a plan as the CLI does
(cosim::plan_from_arrays, energy accounted alike on every engine).

Two threads hammer one object for SKYRELAY_THREAD_SECONDS seconds each test (default 1; 60
for the soak of docs/RELIABILITY.md)."""

from __future__ import annotations

import os
import threading
import time

import numpy as np
import pytest

import skyrelay
from skyrelay import _core
from conftest import QUICK
from skyrelay.env import RelayEnv

SECONDS = float(os.environ.get("SKYRELAY_THREAD_SECONDS", "1"))


def _hammer(work, threads: int = 2) -> None:
    """Runs work() in `threads` threads until it returns False (the flight ended); an
    exception in a thread fails the test."""
    errors: list[BaseException] = []

    def loop() -> None:
        try:
            while work():
                pass
        except BaseException as e:  # noqa: BLE001 - reported below
            errors.append(e)

    pool = [threading.Thread(target=loop) for _ in range(threads)]
    for t in pool:
        t.start()
    for t in pool:
        t.join()
    assert not errors, errors


def _rounds():
    """Round numbers until SECONDS have passed (at least one round)."""
    deadline = time.monotonic() + SECONDS
    r = 0
    while r == 0 or time.monotonic() < deadline:
        yield r
        r += 1


# A small battery: a flight ends within a few dozen slots, so a round is short.
SMALL = {**QUICK, "uav.battery_wh": 4}  # 2 Wh sags to its cut-off at hover: refused


@pytest.mark.parametrize("engine", ["kinematic", "bullet"])
def test_two_threads_flying_one_session_get_the_flight_of_one(engine):
    s = skyrelay.Scenario.load(overrides={**SMALL, "physics.engine": engine})
    alone = _core.Session(s._core)
    hover = np.array(alone.start_m)
    while alone.fly_slot(hover, 0) and not alone.state()["ended"]:
        pass
    b = alone.state()
    b_series = alone.finish().flight_columns()[0]
    for _ in _rounds():
        shared = _core.Session(s._core)

        def fly_and_read() -> bool:
            # The same slot every call, so the order of the calls cannot change the flight.
            flown = shared.fly_slot(hover, 0)
            state = shared.state()
            assert state["slots"] >= 1
            return flown and not state["ended"]

        _hammer(fly_and_read)
        a = shared.state()
        assert a["slots"] == b["slots"] >= 2
        assert np.array_equal(a["gn_bits"], b["gn_bits"])
        assert a["energy_j"] == b["energy_j"]
        assert np.array_equal(a["position_m"], b["position_m"])
        # Every logged series of the two flights, bit for bit.
        a_series = shared.finish().flight_columns()[0]
        for key in b_series:
            assert np.array_equal(a_series[key], b_series[key], equal_nan=True), key


def test_two_threads_stepping_one_env_get_the_episode_of_one():
    overrides = {**QUICK, "physics.engine": "bullet"}
    action = {"offset_m": np.array([3.0, -2.0]), "gn": 1}
    alone = RelayEnv(overrides=overrides, max_slots=30)
    alone.reset(seed=1)
    episode = [alone.step(action) for _ in range(30)]
    env = RelayEnv(overrides=overrides, max_slots=30)
    for _ in _rounds():
        env.reset(seed=1)
        seen = []

        def step() -> bool:
            try:
                result = env.step(action)
            except RuntimeError as e:  # the other thread's step ended the episode
                assert "has ended" in str(e)
                return False
            seen.append(result)
            return not (result[2] or result[3])

        _hammer(step)
        assert len(seen) == 30
        # Each step any thread got is the step of one thread with that slot number.
        for obs, reward, terminated, truncated, info in seen:
            ref = episode[info["slot"] - 1]
            for key in obs:
                assert np.array_equal(obs[key], ref[0][key]), key
            assert (reward, terminated, truncated) == ref[1:4]
            assert info["energy_j"] == ref[4]["energy_j"]


def test_a_closed_session_or_env_raises_instead_of_crashing():
    s = skyrelay.Scenario.load(overrides={**QUICK, "physics.engine": "kinematic"})
    session = _core.Session(s._core)
    session.fly_slot(np.array(session.start_m), 0)
    session.close()
    session.close()  # idempotent
    assert session.closed
    for call in (session.state, session.finish, lambda: session.fly_slot(np.zeros(3), 0)):
        with pytest.raises(RuntimeError, match="closed"):
            call()
    env = RelayEnv(overrides={**QUICK, "physics.engine": "kinematic"})
    env.reset(seed=0)
    env.close()
    with pytest.raises(RuntimeError, match="closed"):
        env.step({"offset_m": np.zeros(2), "gn": 0})
    with pytest.raises(RuntimeError, match="closed"):
        env.reset()


def test_plan_arrays_are_checked_as_the_cli_checks_them():
    s = skyrelay.Scenario.load(overrides={**QUICK, "physics.engine": "kinematic"})
    good = np.zeros((3, 3))
    good[:, 2] = 100.0
    gns = np.zeros(3, dtype=np.int32)
    _core.plan_from_arrays(s._core, good, gns)
    nan = good.copy()
    nan[1, 0] = np.nan
    with pytest.raises(ValueError, match=r"position_m\[1, 0\]"):
        _core.plan_from_arrays(s._core, nan, gns)
    huge = good.copy()
    huge[2, 1] = 1e300
    with pytest.raises(ValueError, match="finite coordinate"):
        _core.plan_from_arrays(s._core, huge, gns)
    many = 2_000_000
    with pytest.raises(ValueError, match="100000 slots"):
        _core.plan_from_arrays(s._core, np.zeros((many, 3)), np.zeros(many, dtype=np.int32))
    with pytest.raises(ValueError, match="served_gn"):
        _core.plan_from_arrays(s._core, good, np.array([0, 99, 0], dtype=np.int32))
    session = _core.Session(s._core)
    with pytest.raises(ValueError, match="waypoint"):
        session.fly_slot(np.array([np.inf, 0.0, 100.0]), 0)


def test_a_kinematic_plan_drawing_more_than_the_battery_is_refused_before_it_flies():
    # A hover plan ten times the battery's length (it once reported completed after drawing
    # 1,538 kJ from a 162 kJ battery): fly() checks it as `skyrelay run` does and names the slot
    # from which it runs past the usable budget.
    s = skyrelay.Scenario.load(overrides={**QUICK, "physics.engine": "kinematic",
                                          "uav.battery_wh": 4})
    m = s.model
    n = 10 * int(m["battery_j"] / (m["hover_power_w"] * m["slot_s"]))
    q = np.tile([0.0, 0.0, m["altitude_m"]], (n, 1))
    with pytest.raises(skyrelay.ScenarioError, match=r"slot \d+: energy"):
        skyrelay.fly(s, skyrelay.Plan({"position_m": q,
                                       "served_gn": np.zeros(n, dtype=np.int32)}, {}))