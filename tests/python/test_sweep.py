"""sweep and read_sweep (python/skyrelay/sweep.py) against the CLI's sweep.h5."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

import skyrelay
from conftest import assert_arrays_identical, run_cli

TINY = {
    "name": "tiny",
    "base": "default",
    "scenario": {"planner.schedule": "benchmark", "render.enabled": False,
                 "ground_nodes.count": 4, "area.side_m": 400},
    "monte_carlo": 2,
    "seed": 7,
    "grid": {"planner.algorithm": ["circle", "spiral"], "payload.antennas": [8, 12]},
}

# Wall times differ from run to run; everything else is deterministic.
CLOCK = {"wall_time_s", "wall_time_s_mean"}


@pytest.fixture(scope="module")
def cli_sweep(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    (d / "tiny.yaml").write_text(yaml.safe_dump(TINY, sort_keys=False))
    run_cli("sweep", str(d / "tiny.yaml"), "--out", str(d / "cli"), "--jobs", "2", "--quiet")
    return d / "tiny.yaml", skyrelay.read_sweep(d / "cli")


def assert_same_results(mine: skyrelay.SweepResult, theirs: skyrelay.SweepResult) -> None:
    assert mine.axes == theirs.axes
    for axis in mine.axes:
        assert_arrays_identical(mine.grid[axis], theirs.grid[axis], f"grid/{axis}")
    for group in ("stats", "instances"):
        a, b = getattr(mine, group), getattr(theirs, group)
        assert set(a) == set(b)
        for name in a:
            if name not in CLOCK:
                assert_arrays_identical(a[name], b[name], f"{group}/{name}")


def test_a_sweep_matches_the_cli_sweep(cli_sweep, tmp_path):
    file, theirs = cli_sweep
    mine = skyrelay.sweep(file, tmp_path, jobs=2)
    assert_same_results(mine, theirs)
    assert mine.shape == (2, 2)
    assert mine.stats["r_min_bits_mean"].shape == mine.shape
    assert mine.attrs["complete"] == 1


def test_a_sweep_given_as_a_dict_runs_the_same_instances(cli_sweep, tmp_path):
    _, theirs = cli_sweep
    mine = skyrelay.sweep(TINY, tmp_path, jobs=1)
    assert_same_results(mine, theirs)


def test_stat_selects_grid_values_by_name(cli_sweep):
    _, r = cli_sweep
    spiral = r.stat("r_min_bits_mean", **{"planner.algorithm": "spiral"})
    assert np.array_equal(spiral, r.stats["r_min_bits_mean"][1], equal_nan=True)
    with pytest.raises(KeyError):
        r.stat("r_min_bits_mean", nonsense=1)


def test_mc_overrides_the_monte_carlo_count(tmp_path):
    r = skyrelay.sweep(TINY, tmp_path, jobs=2, mc=1)
    assert r.attrs["monte_carlo"] == 1
    assert len(r.instances["r_min_bits"]) == 4


def test_a_bad_sweep_raises_the_message_the_cli_prints(tmp_path):
    bad = dict(TINY, grid={"payload.antenas": [8, 12]})
    file = tmp_path / "bad.yaml"
    file.write_text(yaml.safe_dump(bad, sort_keys=False))
    proc = run_cli("sweep", str(file), "--out", str(tmp_path / "out"), check=False)
    assert proc.returncode == 2
    with pytest.raises(skyrelay.SweepError) as e:
        skyrelay.sweep(file, tmp_path / "out")
    assert proc.stderr == f"skyrelay: error: {e.value}\n"
    assert (e.value.file, e.value.key) == (str(file), "payload.antenas")
    assert isinstance(e.value, skyrelay.ScenarioError)
