"""skyrelay.env.RelayEnv (python/skyrelay/env.py): the Gymnasium API, invariants under random
actions, and replaying a plan gives the CLI's flight."""

from __future__ import annotations

import numpy as np
import pytest

import skyrelay
from conftest import QUICK, assert_arrays_identical, run_cli, set_args
from skyrelay.env import RelayEnv

# A small battery so that random episodes end by depletion within a few dozen slots.
# 6 Wh: the smallest FDR packs that hold the hover load above their cut-off are ~3.4 Wh.
# The paper's model prices the kinematic playback's slots at about twice the vehicle's own power,
# so a random episode reaches the battery within max_steps.
SMALL_BATTERY = {**QUICK, "uav.battery_wh": 6, "planner.power_model": "paper"}


def random_episode(env: RelayEnv, seed: int, max_steps: int = 200):
    obs, info = env.reset(seed=seed)
    steps = [(obs, 0.0, False, False, info)]
    for _ in range(max_steps):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        steps.append((obs, reward, terminated, truncated, info))
        if terminated or truncated:
            break
    return steps


@pytest.mark.parametrize("engine", ["kinematic", "bullet"])
def test_random_actions_keep_every_invariant(engine):
    env = RelayEnv(overrides={**SMALL_BATTERY, "physics.engine": engine})
    steps = random_episode(env, seed=5)
    half = 0.5 * env.area_side_m
    # The flight ends at the step that reaches the battery: at most one step's energy over.
    step_j = max(info["power_w"] for *_, info in steps) * env.scenario.model["step_s"]
    for (obs0, _, _, _, info0), (obs1, reward, _, _, info1) in zip(steps, steps[1:]):
        assert env.observation_space.contains(obs1)
        assert info1["energy_j"] >= info0["energy_j"]
        assert info1["energy_j"] <= env.battery_j + step_j
        assert np.all(obs1["gn_bits"] >= obs0["gn_bits"])
        assert reward == pytest.approx(info1["r_min_bits"] - info0["r_min_bits"])
        assert reward >= 0.0
        assert np.all(np.abs(info1["waypoint_m"][:2]) <= half)
        assert info1["waypoint_m"][2] == env.altitude_m
        step_m = np.hypot(*(info1["waypoint_m"][:2] - info0["waypoint_m"][:2]))
        assert step_m <= env.max_step_m * (1 + 1e-12)
    *_, terminated, truncated, info = steps[-1]
    assert terminated and not truncated, "the battery runs out before max_slots"
    # The rigid body's pack runs out in the air (no failsafe in a slot-by-slot episode that
    # asks for more): the motors stop and it falls; the playback just stops.
    assert info["outcome"] == ("battery_depleted" if engine == "kinematic" else "crashed")
    with pytest.raises(RuntimeError):
        env.step(env.action_space.sample())


def test_the_same_seed_gives_the_same_episode():
    a = random_episode(RelayEnv(overrides={**SMALL_BATTERY, "physics.engine": "kinematic"}), 3)
    b = random_episode(RelayEnv(overrides={**SMALL_BATTERY, "physics.engine": "kinematic"}), 3)
    assert len(a) == len(b)
    for sa, sb in zip(a, b):
        for key in sa[0]:
            assert np.array_equal(sa[0][key], sb[0][key])


def test_the_episode_truncates_at_max_slots():
    env = RelayEnv(overrides={**QUICK, "physics.engine": "kinematic"}, max_slots=3)
    env.reset(seed=0)
    flags = [env.step({"offset_m": np.zeros(2), "gn": 0})[2:4] for _ in range(3)]
    assert flags == [(False, False), (False, False), (False, True)]


def test_bad_actions_are_refused():
    env = RelayEnv(overrides={**QUICK, "physics.engine": "kinematic"})
    env.reset()
    with pytest.raises(ValueError):
        env.step({"offset_m": np.zeros(2), "gn": env.gn_count})
    with pytest.raises(ValueError):
        env.step({"offset_m": np.array([np.nan, 0.0]), "gn": 0})


def replay(env: RelayEnv, plan) -> tuple[float, bool]:
    """A scripted policy: each slot's waypoint and GN from the plan."""
    _, info = env.reset(seed=0)
    waypoint = info["waypoint_m"]
    for n, (q, gn) in enumerate(zip(plan.position_m, plan.served_gn)):
        _, _, terminated, truncated, info = env.step({"offset_m": q[:2] - waypoint[:2], "gn": gn})
        waypoint = info["waypoint_m"]
        if n + 1 < len(plan.position_m):
            assert not (terminated or truncated), f"ended after slot {n}: {info}"
    return info["r_min_bits"], terminated or truncated


def test_replaying_the_hover_plan_flies_the_cli_run_bit_for_bit(tmp_path):
    overrides = {**QUICK, "radio.noise_power_dbm": "-100"}  # every GN in reach
    run_cli("run", "--quiet", "--out", str(tmp_path), *set_args(overrides))
    logged = skyrelay.read_run(tmp_path / "run.h5")
    assert logged.flight.r_min_bits > 0
    env = RelayEnv(overrides=overrides, max_slots=logged.plan.slots)
    r_min, done = replay(env, logged.plan)
    assert done
    assert r_min == logged.flight.r_min_bits
    episode = env.episode()
    for name in logged.flight.sim:
        assert_arrays_identical(episode.flight[name], logged.flight[name], f"/sim/{name}")
    for name in logged.flight.radio:
        assert_arrays_identical(episode.flight[name], logged.flight[name], f"/radio/{name}")
    assert episode.flight.outcome == logged.flight.outcome == "completed"


def test_replaying_a_moving_plan_played_back_gives_the_cli_r_min(tmp_path):
    # The paper's power model: a slot-by-slot episode cannot price the physics model's
    # acceleration at a waypoint before it knows the next one.
    overrides = {**QUICK, "planner.algorithm": "alg1", "ground_nodes.count": "4",
                 "area.side_m": "400", "physics.engine": "kinematic",
                 "planner.power_model": "paper"}
    run_cli("run", "--quiet", "--out", str(tmp_path), *set_args(overrides))
    logged = skyrelay.read_run(tmp_path / "run.h5")
    env = RelayEnv(overrides=overrides, max_slots=logged.plan.slots)
    r_min, done = replay(env, logged.plan)
    assert done
    # Waypoints pass through offsets (prev + (q - prev)): equal to rounding, not bit for bit.
    assert r_min == pytest.approx(logged.flight.r_min_bits, rel=1e-9)
    assert env.episode().flight.energy_j[-1] == pytest.approx(logged.flight.energy_j[-1],
                                                              rel=1e-9)


def test_registers_with_gymnasium_when_installed():
    gymnasium = pytest.importorskip("gymnasium")
    from skyrelay.env import ENV_ID

    env = gymnasium.make(ENV_ID, overrides={**QUICK, "physics.engine": "kinematic"})
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
