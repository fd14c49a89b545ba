"""The Python tools read run logs through the exported layout and draw what they claim."""
import importlib.machinery
import importlib.util
import json
import os
import re
import subprocess
import sys

import h5py
import numpy as np
import pytest

SRC = os.environ.get("SKYRELAY_SOURCE_DIR",
                     os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
BIN = os.environ.get("SKYRELAY_BIN", os.path.join(SRC, "build", "release", "app", "skyrelay"))
TOOLS = os.path.join(SRC, "tools")
sys.path.insert(0, TOOLS)
import run_log  # noqa: E402

FAST = ["--set", "physics.engine=kinematic", "--set", "physics.step_s=0.01",
        "--set", "physics.log_rate_hz=10", "--set", "render.enabled=false",
        "--set", "planner.algorithm=hover"]


@pytest.fixture(scope="module")
def log(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    subprocess.run([BIN, "run", "-q", "--out", str(out)] + FAST, check=True)
    return str(out / "run.h5")


def test_exported_layout_is_the_binarys_layout():
    printed = subprocess.run([BIN, "info", "--layout"], check=True, capture_output=True,
                             text=True).stdout
    assert json.loads(printed) == run_log.LAYOUT


def test_every_dataset_of_a_run_log_is_a_layout_entry_with_its_units(log):
    by_path = {e["path"]: e for e in run_log.LAYOUT["entries"] if e["attribute"] is None}
    seen = []
    with h5py.File(log, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                e = by_path["/" + name]
                assert obj.attrs["units"] == e["units"], name
                assert obj.attrs["description"] == e["description"], name
                seen.append(name)
        f.visititems(visit)
        assert run_log.get(f, "plan_attr.algorithm") == "hover"
        assert run_log.get(f, "sim.position_m").shape[1] == 3
        with pytest.raises(KeyError):
            run_log.get(f, "sim.attitude_wxyz")  # a kinematic flight has no attitude
    assert len(seen) >= 20


def test_info_json_lists_every_dataset_and_the_headline_numbers(log):
    info = json.loads(subprocess.run([BIN, "info", log, "--json"], check=True,
                                     capture_output=True, text=True).stdout)
    assert info["run_log"] is True
    with h5py.File(log, "r") as f:
        assert info["attributes"]["plan_attr.slots"] == f["/plan"].attrs["slots"]
        assert info["attributes"]["radio_attr.r_min_bits"] == f["/radio"].attrs["r_min_bits"]
        paths = {d["path"]: d for d in info["datasets"]}
        assert list(paths["/sim/position_m"]["shape"]) == list(f["/sim/position_m"].shape)
        assert paths["/sim/position_m"]["units"] == "m"


def test_plot_run_draws_a_figure(log, tmp_path):
    out = tmp_path / "run.png"
    subprocess.run([sys.executable, os.path.join(TOOLS, "plot_run.py"), log, "--out", str(out)],
                   check=True, capture_output=True)
    assert out.stat().st_size > 20000


def run_sweep(tmp_path, text, *args):
    """Runs the sweep file `text` into tmp_path/out; returns the sweep.h5 path."""
    sweep = tmp_path / "s.yaml"
    sweep.write_text(text)
    subprocess.run([BIN, "sweep", str(sweep), "--out", str(tmp_path / "out")] + list(args),
                   check=True, capture_output=True)
    return tmp_path / "out" / "sweep.h5"


def test_plot_bands_never_go_below_zero(tmp_path):
    # Hover at -88 dBm with 8 antennas: one of four layouts has every GN in reach, three do
    # not, so the t-interval of the mean r_min reaches below zero; the plotted band must not.
    h5 = run_sweep(tmp_path, "name: bands\nscenario: {planner.algorithm: hover, "
                   "radio.noise_power_dbm: -88}\nmonte_carlo: 4\nseed: 3\n"
                   "grid:\n  payload.antennas: [8, 12]\n", "--jobs", "2")
    with h5py.File(h5, "r") as f:
        assert np.nanmin(f["/stats/r_min_bits_ci_low"][()]) < 0, "the case this test is for"
    table = subprocess.run([sys.executable, os.path.join(TOOLS, "plot"), str(h5), "--out",
                            str(tmp_path / "fig"), "--table"], check=True, capture_output=True,
                           text=True).stdout
    lows = [float(m) for m in re.findall(r"\[\s*(-?[0-9.]+),", table)]
    assert lows and min(lows) >= 0.0, table
    assert (tmp_path / "fig" / "bands.png").exists()


def test_plot_overrides_draw_a_flown_sweep_planned_against_flown(tmp_path):
    h5 = run_sweep(tmp_path, "name: flown\nscenario: {planner.algorithm: hover, "
                   "physics.engine: kinematic, physics.step_s: 0.01, physics.log_rate_hz: 10, "
                   "render.enabled: false}\nmonte_carlo: 2\nseed: 3\n"
                   "grid:\n  payload.antennas: [8, 12]\n", "--fly", "-q")
    plot = [sys.executable, os.path.join(TOOLS, "plot"), str(h5), "--out", str(tmp_path / "fig")]
    table = subprocess.run(plot + ["--table", "--plot", "kind=planned_flown", "--plot",
                                   "x=payload.antennas", "--name", "flown_vs_planned"],
                           check=True, capture_output=True, text=True).stdout
    assert "planned" in table and "flown" in table, table
    assert (tmp_path / "fig" / "flown_vs_planned.png").exists()
    bad = subprocess.run(plot + ["--plot", "kind"], capture_output=True, text=True)
    assert bad.returncode == 2 and "KEY=VALUE" in bad.stderr
