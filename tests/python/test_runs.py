"""plan, fly, run and read_run (python/skyrelay/runs.py) against the CLI's run.h5."""

from __future__ import annotations

import gc

import numpy as np
import pytest

import skyrelay
from conftest import QUICK, assert_arrays_identical, assert_group_matches_log, run_cli, set_args

# The default hover flight (Bullet rigid body) at a noise where every GN gets bits, and a
# small Algorithm 1 instance (its search traces) played back kinematically: both cheap.
CASES = {
    "hover_bullet": {**QUICK, "radio.noise_power_dbm": "-100"},
    "alg1_kinematic": {**QUICK, "planner.algorithm": "alg1", "ground_nodes.count": "4",
                       "area.side_m": "400", "physics.engine": "kinematic"},
}


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request, tmp_path_factory):
    overrides = CASES[request.param]
    out = tmp_path_factory.mktemp(request.param)
    run_cli("run", "--quiet", "--out", str(out), *set_args(overrides))
    return overrides, skyrelay.read_run(out / "run.h5")


def test_plan_and_fly_equal_the_cli_log_bit_for_bit(case):
    overrides, logged = case
    s = skyrelay.Scenario.load(overrides=overrides)
    p = skyrelay.plan(s)
    assert_group_matches_log(p, logged.plan, "/plan")
    f = skyrelay.fly(s, p)
    assert_group_matches_log(f.sim, logged.flight.sim, "/sim")
    assert_group_matches_log(f.radio, logged.flight.radio, "/radio")
    assert f.r_min_bits == logged.flight.r_min_bits
    assert s.to_yaml() == logged.attrs["scenario"]


def test_run_writes_the_log_the_cli_writes(case, tmp_path):
    overrides, logged = case
    r = skyrelay.run(overrides=overrides, out=tmp_path)
    mine = skyrelay.read_run(r.path)
    for name in ("plan", "validation", "layout"):
        assert_group_matches_log(getattr(mine, name), getattr(logged, name), name)
        assert set(getattr(mine, name)) == set(getattr(logged, name))
    assert_group_matches_log(mine.flight, logged.flight, "flight")
    assert set(mine.flight) == set(logged.flight)
    assert {k: v for k, v in mine.attrs.items()} == logged.attrs
    # The in-memory run is what its log holds.
    assert_group_matches_log(r.plan, mine.plan, "plan in memory")
    assert_group_matches_log(r.flight, mine.flight, "flight in memory")
    assert_group_matches_log(r.validation, mine.validation, "validation in memory")
    assert r.scenario == logged.scenario


def test_read_run_gives_str_numbers_and_arrays(case):
    _, logged = case
    assert isinstance(logged.plan.summary["algorithm"], str)
    assert isinstance(logged.flight.outcome, str)
    assert isinstance(logged.plan.summary["slots"], int)
    assert logged.plan.position_m.shape == (logged.plan.slots, 3)
    assert logged.flight.position_m.shape == (len(logged.flight.time_s), 3)
    assert logged.flight.outcome == "completed"


def test_a_plan_read_from_a_log_flies_like_the_planned_one(case):
    overrides, logged = case
    s = skyrelay.Scenario.load(overrides=overrides)
    f = skyrelay.fly(s, logged.plan)
    assert_arrays_identical(f.gn_bits, logged.flight.gn_bits, "gn_bits")
    assert_arrays_identical(f.energy_j, logged.flight.energy_j, "energy_j")


def test_the_log_file_holds_no_nan_and_marks_missing_values(case, tmp_path):
    import h5py

    overrides, logged = case
    with h5py.File(logged.path, "r") as f:
        marked = []

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and obj.dtype.kind == "f":
                assert np.all(np.isfinite(obj[()])), name
                if "_FillValue" in obj.attrs:
                    marked.append(name)

        f.visititems(visit)
    assert "radio/snr_db" in marked and "plan/slot_snr_db" in marked
    # Read back, a missing value is NaN again, where the GN id says idle.
    idle = logged.flight.served_gn == -1
    assert np.all(np.isnan(logged.flight.snr_db[idle]))
    assert np.all(np.isfinite(logged.flight.snr_db[~idle]))


def test_arrays_are_read_only_views_that_keep_the_run_alive():
    s = skyrelay.Scenario.load(overrides={**QUICK, "physics.engine": "kinematic"})
    f = skyrelay.fly(s, skyrelay.plan(s))
    position = f.position_m
    expected = position.copy()
    assert not position.flags.writeable and not position.flags.owndata
    with pytest.raises(ValueError):
        position[0, 0] = 1.0
    del f
    gc.collect()
    assert np.array_equal(position, expected)


def test_the_plan_is_the_same_on_any_number_of_planner_threads():
    s = skyrelay.Scenario.load(overrides=CASES["alg1_kinematic"])
    one = skyrelay.plan(s, threads=1)
    for threads in (2, 0):
        p = skyrelay.plan(s, threads=threads)
        for name in ("position_m", "served_gn", "n_sweep_slots", "n_sweep_r_min_bits"):
            assert np.array_equal(p[name], one[name]), (name, threads)
        assert p.summary["r_min_bits"] == one.summary["r_min_bits"]
    with pytest.raises(ValueError, match="threads"):
        skyrelay.plan(s, threads=-1)


def test_a_battery_too_small_is_a_plan_error_with_the_cli_message(tmp_path):
    # table_fit: a first-principles pack of 0.01 Wh is refused as bad input before planning.
    overrides = {**QUICK, "uav.battery_wh": "0.01", "physics.power": "table_fit"}
    proc = run_cli("run", "--quiet", "--out", str(tmp_path), *set_args(overrides), check=False)
    assert proc.returncode == 1
    with pytest.raises(skyrelay.PlanError) as e:
        skyrelay.plan(overrides=overrides)
    assert proc.stderr == f"skyrelay: cannot plan: {e.value}\n"
    assert isinstance(e.value, skyrelay.Error)


def test_a_run_check_outside_the_loader_names_its_key():
    with pytest.raises(skyrelay.ScenarioError) as e:
        skyrelay.run(overrides={**QUICK, "physics.step_s": 0.0003})
    assert e.value.key == "physics.step_s" and e.value.file is None


def test_the_package_version_is_the_cmake_project_version():
    import tomllib

    from conftest import ROOT

    with open(ROOT / "pyproject.toml", "rb") as f:
        assert tomllib.load(f)["project"]["version"] == skyrelay.__version__
