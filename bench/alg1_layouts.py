#!/usr/bin/env python3
"""Algorithm 1 under its acceleration limit against the same plan without it, on many layouts.

The heavy form of tests/cosim/alg1_layouts_test.cpp (which plans 100 layouts on a 15 Wh pack in
CI): every layout at the defaults as `skyrelay run` plans it (45 Wh, the vehicle's own power,
kinematic playback), once as is and once with `uav.max_accel_mps2=none` and the flight
reference's limit lifted. Prints one line per layout and a summary: layouts where the limited
plan is 0 but the unlimited one is not, the worst and mean ratio, the plan times.

    bench/alg1_layouts.py --layouts 1000 [--first 1] [--bin build/release/app/skyrelay]
        [--jobs 2] [--set key=value ...] [--out results.tsv]

With `--set planner.power_model=paper` it measures the paper's model under the limit instead.
"""

import argparse
import concurrent.futures
import json
import os
import subprocess
import sys
import tempfile


def plan(binary, seed, sets, unlimited):
    args = [binary, "run", "--json", "--threads", "1", "--set", f"seed={seed}",
            "--set", "physics.engine=kinematic", "--set", "render.enabled=false"]
    for s in sets:
        args += ["--set", s]
    if unlimited:
        args += ["--set", "uav.max_accel_mps2=none",
                 "--set", "physics.max_reference_accel_mps2=100"]
    with tempfile.TemporaryDirectory() as out:
        r = subprocess.run(args + ["--out", out], capture_output=True, text=True)
    if r.returncode != 0:
        return {"error": r.stderr.strip().splitlines()[-1] if r.stderr else str(r.returncode)}
    return json.loads(r.stdout)


def layout(binary, seed, sets):
    return seed, plan(binary, seed, sets, False), plan(binary, seed, sets, True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--layouts", type=int, default=1000)
    ap.add_argument("--first", type=int, default=1)
    ap.add_argument("--bin", default="build/release/app/skyrelay")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--set", action="append", default=[], dest="sets")
    ap.add_argument("--out", help="also write one tab-separated line per layout here")
    a = ap.parse_args()
    seeds = range(a.first, a.first + a.layouts)
    rows = []
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        for seed, lim, unl in pool.map(lambda s: layout(a.bin, s, a.sets), seeds):
            if "error" in lim or "error" in unl:
                print(f"{seed}\terror\t{lim.get('error', '')}\t{unl.get('error', '')}")
                rows.append((seed, None, None, 0.0, 0.0))
                continue
            r, u = lim["r_min_bits"], unl["r_min_bits"]
            ratio = r / u if u > 0 else 1.0
            print(f"{seed}\t{r / 1e6:.3f}\t{u / 1e6:.3f}\t{ratio:.4f}\t{lim['slots']}\t"
                  f"{unl['slots']}\t{lim['wall_time_plan_s']:.2f}\t{unl['wall_time_plan_s']:.2f}",
                  flush=True)
            rows.append((seed, r, u, lim["wall_time_plan_s"], unl["wall_time_plan_s"]))
    ok = [x for x in rows if x[1] is not None]
    ratios = [x[1] / x[2] if x[2] > 0 else 1.0 for x in ok]
    collapsed = [x[0] for x in ok if x[1] == 0 and x[2] > 0]
    if a.out:
        with open(a.out, "w") as f:
            f.write("seed\tr_min_limited_bits\tr_min_unlimited_bits\tplan_s\tplan_unlimited_s\n")
            for x in rows:
                f.write("\t".join(str(v) for v in x) + "\n")
    if not ratios:
        sys.exit("no layout planned")
    worst = min(range(len(ratios)), key=lambda i: ratios[i])
    print(f"layouts {len(ok)} ({len(rows) - len(ok)} failed); collapsed to 0: {len(collapsed)} "
          f"{collapsed}; ratio mean {sum(ratios) / len(ratios):.4f}, worst {ratios[worst]:.4f} "
          f"(seed {ok[worst][0]}), below 0.85: {sum(r < 0.85 for r in ratios)}; plan time mean "
          f"{sum(x[3] for x in ok) / len(ok):.2f} s limited, {sum(x[4] for x in ok) / len(ok):.2f} s "
          f"unlimited")


if __name__ == "__main__":
    main()
