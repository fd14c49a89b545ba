"""tools/matlab/read_run.m gives MATLAB users samples along rows, 1-based GN ids and NaN for
missing values. MATLAB is not available here; the test runs read_run.m under GNU Octave with
stand-ins for MATLAB's h5info and h5read (matlab_shim/) that reproduce MATLAB's documented
conventions: h5read returns dimensions reversed (a (T, 3) dataset as 3 x T) in the stored
class, and a variable-length string attribute as a 1 x 1 cell. What is tested is therefore
read_run.m's own logic on those conventions, not MATLAB itself."""
import os
import shutil
import subprocess

import h5py
import numpy as np
import pytest

SRC = os.environ.get("SKYRELAY_SOURCE_DIR",
                     os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
BIN = os.environ.get("SKYRELAY_BIN", os.path.join(SRC, "build", "release", "app", "skyrelay"))
SHIM = os.path.join(SRC, "tests", "tools", "matlab_shim")
READER = os.path.join(SRC, "tools", "matlab")


@pytest.fixture(scope="module")
def log(tmp_path_factory):
    # Rigid body (attitude T x 4), an idle sample (SNR missing) and in-flight replans (a
    # subgroup with its own GN ids).
    out = tmp_path_factory.mktemp("run")
    subprocess.run([BIN, "run", "-q", "--out", str(out), "--set", "physics.log_rate_hz=10",
                    "--set", "render.enabled=false", "--set", "planner.algorithm=hover",
                    "--set", "radio.noise_power_dbm=-84",
                    "--set", "planner.replan_every_slots=50"], check=True)
    return str(out / "run.h5")


@pytest.fixture(scope="module")
def octave_out(log, tmp_path_factory):
    octave = shutil.which("octave-cli")
    assert octave, "octave-cli not found: scripts/install-deps installs it (Debian octave)"
    out = str(tmp_path_factory.mktemp("octave"))
    script = f"""
addpath('{SHIM}'); addpath('{READER}');
r = read_run('{log}');
w = @(name, x) dlmwrite(fullfile('{out}', [name '.csv']), x, 'precision', '%.17g');
w('position', r.sim.position_m);
w('attitude', r.sim.attitude_wxyz);
w('plan_served', r.plan.served_gn);
w('radio_served', r.radio.served_gn);
w('replans_served', r.plan.replans.served_gn);
w('snr', r.radio.snr_db);
w('gn', r.scenario.gn_position_m);
s = r.plan.served_gn;
w('served_positions', r.scenario.gn_position_m(s(s > 0), :));
fid = fopen(fullfile('{out}', 'facts.txt'), 'w');
fprintf(fid, 'payload=%s\\n', r.attributes.payload);
fprintf(fid, 'payload_class=%s\\n', class(r.attributes.payload));
fprintf(fid, 'position_class=%s\\n', class(r.sim.position_m));
fprintf(fid, 'r_min_bits=%.17g\\n', r.plan.attributes.r_min_bits);
fprintf(fid, 'units=%s\\n', r.sim.units.position_m);
fprintf(fid, 'description=%s\\n', r.sim.description.position_m);
fprintf(fid, 'groups=%s\\n', strjoin(sort(fieldnames(r))', ','));
fprintf(fid, 'replans_every=%d\\n', r.plan.replans.attributes.every_slots);
fclose(fid);
"""
    env = dict(os.environ, SKYRELAY_PYTHON3="/usr/bin/python3")
    done = subprocess.run([octave, "-q", "--no-init-file", "--eval", script], env=env,
                          capture_output=True, text=True, timeout=240)
    assert done.returncode == 0, done.stdout + done.stderr
    facts = dict(line.split("=", 1) for line in
                 open(os.path.join(out, "facts.txt")).read().splitlines())
    csv = {name[:-4]: np.loadtxt(os.path.join(out, name), delimiter=",", ndmin=2)
           for name in os.listdir(out) if name.endswith(".csv")}
    return facts, csv


def test_arrays_have_samples_along_rows_with_the_logs_values(log, octave_out):
    _, csv = octave_out
    with h5py.File(log, "r") as f:
        position = f["sim/position_m"][()]
        attitude = f["sim/attitude_wxyz"][()]
        gn = f["scenario/gn_position_m"][()]
    assert csv["position"].shape == position.shape and position.shape[1] == 3
    assert np.array_equal(csv["position"], position)
    assert csv["attitude"].shape == attitude.shape and attitude.shape[1] == 4
    assert np.array_equal(csv["attitude"], attitude)
    assert np.array_equal(csv["gn"], gn)


def test_gn_ids_are_one_based_rows_with_zero_for_idle(log, octave_out):
    _, csv = octave_out
    with h5py.File(log, "r") as f:
        plan = f["plan/served_gn"][()]
        radio = f["radio/served_gn"][()]
        replans = f["plan/replans/served_gn"][()]
        gn = f["scenario/gn_position_m"][()]
    assert (radio == -1).any(), "the fixture should hold an idle sample"
    assert np.array_equal(csv["plan_served"].ravel(), plan + 1)
    assert np.array_equal(csv["radio_served"].ravel(), radio + 1)
    assert csv["radio_served"].min() == 0
    assert csv["replans_served"].shape == replans.shape
    assert np.array_equal(csv["replans_served"], replans + 1)
    # Indexing the GN table with the ids picks the GN each slot serves.
    assert np.array_equal(csv["served_positions"], gn[plan[plan >= 0]])


def test_missing_values_arrive_as_nan_and_only_there(log, octave_out):
    _, csv = octave_out
    with h5py.File(log, "r") as f:
        snr = f["radio/snr_db"]
        stored = snr[()]
        fill = snr.attrs["_FillValue"]
    missing = stored == fill
    assert missing.any()
    got = csv["snr"].ravel()
    assert np.array_equal(np.isnan(got), missing)
    assert np.array_equal(got[~missing], stored[~missing])


def test_attributes_units_and_descriptions_are_plain_text_and_numbers(log, octave_out):
    facts, _ = octave_out
    with h5py.File(log, "r") as f:
        assert facts["payload"] == f.attrs["payload"]
        assert float(facts["r_min_bits"]) == f["plan"].attrs["r_min_bits"]
        assert facts["units"] == f["sim/position_m"].attrs["units"]
        assert facts["description"] == f["sim/position_m"].attrs["description"]
        assert int(facts["replans_every"]) == f["plan/replans"].attrs["every_slots"]
        groups = sorted(["attributes", "file"] + list(f.keys()))
    assert facts["payload_class"] == "char"
    assert facts["position_class"] == "double"
    assert facts["groups"].split(",") == groups
