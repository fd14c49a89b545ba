"""Shared fixtures of the Python tests: the built CLI, and comparing objects with logs.

ctest sets PYTHONPATH to the built module and SKYRELAY_BIN to the built `skyrelay`; run by
hand, the release build tree is used (PYTHONPATH=build/release/python python3 -m pytest
tests/python).
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]

#: The default scenario plans with Algorithm 1 and renders a video after `skyrelay run`; tests
#: compare logs only and pin the instant hover plan unless they set planner.algorithm.
QUICK = {"render.enabled": "false", "planner.algorithm": "hover"}


def cli_path() -> Path:
    path = Path(os.environ.get("SKYRELAY_BIN", ROOT / "build" / "release" / "app" / "skyrelay"))
    if not path.exists():
        pytest.skip(f"the skyrelay binary is not built ({path.name})")
    return path


@pytest.fixture(scope="session")
def skyrelay_cli() -> Path:
    return cli_path()


def run_cli(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    """Runs the built `skyrelay` with arguments; returns the completed process (text)."""
    proc = subprocess.run([str(cli_path()), *args], capture_output=True, text=True)
    if check and proc.returncode != 0:
        raise AssertionError(f"skyrelay {' '.join(args)} exited {proc.returncode}:\n{proc.stderr}")
    return proc


def set_args(overrides: dict) -> list[str]:
    """--set arguments for a dict of string overrides (the same strings the API gets)."""
    out = []
    for k, v in overrides.items():
        out += ["--set", f"{k}={v}"]
    return out


def assert_arrays_identical(mine, theirs, where: str) -> None:
    """Same dtype, shape and bits (NaN where NaN)."""
    mine, theirs = np.asarray(mine), np.asarray(theirs)
    assert mine.dtype == theirs.dtype, f"{where}: dtype {mine.dtype} != {theirs.dtype}"
    assert mine.shape == theirs.shape, f"{where}: shape {mine.shape} != {theirs.shape}"
    assert np.array_equal(mine, theirs, equal_nan=mine.dtype.kind == "f"), f"{where} differs"


def assert_group_matches_log(mine, logged, where: str, skip_attrs=("wall_time_s",)) -> None:
    """Every array and attribute the in-memory group has is in the log, identical."""
    missing = set(mine) - set(logged)
    assert not missing, f"{where}: not in the log: {sorted(missing)}"
    for name in mine:
        assert_arrays_identical(mine[name], logged[name], f"{where}/{name}")
    for key, value in mine.summary.items():
        if key in skip_attrs or key not in logged.summary:
            continue
        assert value == logged.summary[key], f"{where} attr {key}: {value!r} != {logged.summary[key]!r}"
