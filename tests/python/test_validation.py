"""validate (python/skyrelay/validation.py) against `skyrelay validate`."""

from __future__ import annotations

import h5py
import numpy as np

import skyrelay
from conftest import assert_arrays_identical, run_cli

# The manoeuvres always fly; the speed sweep of one vehicle instead of three saves time.
ONE_VEHICLE = {"uav.vehicle": "at4130"}


def datasets(path):
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[()])
                     if isinstance(obj, h5py.Dataset) else None)
    return out


def test_validate_prints_and_logs_what_the_cli_does(tmp_path):
    proc = run_cli("validate", "--out", str(tmp_path / "cli"), "--set", "uav.vehicle=at4130")
    v = skyrelay.validate(out=tmp_path / "py", overrides=ONE_VEHICLE)
    cli_text = proc.stdout[: proc.stdout.rindex("log: ")]  # the last line is the wall time
    assert v.text == cli_text
    theirs, mine = datasets(tmp_path / "cli" / "validation.h5"), datasets(v.path)
    assert set(mine) == set(theirs)
    for name in mine:
        assert_arrays_identical(mine[name], theirs[name], name)
    assert [s["vehicle"] for s in v.speed_sweeps] == ["at4130"]
    hover = v.manoeuvre("hover_fdr_an12")
    assert hover["energy_physics_j"] > 0 and np.isfinite(hover["rel_error_paper"])
