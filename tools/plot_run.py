#!/usr/bin/python3
"""Plot a skyrelay run log: top view of the flight, the link and the served GN over time.

usage: tools/plot_run.py RUN.h5 [--out FIGURE.png]
Reads only h5py and matplotlib (Debian's python3-h5py, python3-matplotlib); entries are
named by the run log's layout (tools/run_log_layout.json, read through run_log.py).
"""
import argparse
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import run_log  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log")
    ap.add_argument("--out", default=None, help="PNG (or PDF) path; default: next to the log")
    args = ap.parse_args()
    out = args.out or args.log.rsplit(".", 1)[0] + ".png"

    with h5py.File(args.log, "r") as f:
        if not run_log.is_run_log(f):
            sys.exit("%s: not a skyrelay run log" % args.log)
        get = lambda key: run_log.get(f, key)  # noqa: E731
        gn = get("scenario.gn_position_m")
        bs = get("scenario.bs_position_m")
        q = get("plan.position_m")
        t = get("sim.time_s")
        p = get("sim.position_m")
        snr = get("radio.snr_db")
        served = get("radio.served_gn")
        bits = get("radio.gn_bits")
        idle = get("gn_id_attr.radio_idle")
        title = "%s, %s / %s schedule, N = %d, r_min = %.2f Mbit flown" % (
            get("root_attr.payload"), get("plan_attr.algorithm"), get("plan_attr.schedule"),
            get("plan_attr.slots"), get("radio_attr.r_min_bits") / 1e6)
        side = get("scenario_attr.area_side_m")

    fig = plt.figure(figsize=(13, 5.6))
    grid = fig.add_gridspec(2, 2, width_ratios=[1, 1.3], height_ratios=[1.4, 1])
    ax = fig.add_subplot(grid[:, 0])
    ax_snr = fig.add_subplot(grid[0, 1])
    ax_gn = fig.add_subplot(grid[1, 1], sharex=ax_snr)

    if side:
        h = side / 2
        ax.plot([-h, h, h, -h, -h], [-h, -h, h, h, -h], color="0.6", lw=1)
    ax.plot(q[:, 0], q[:, 1], "--", color="tab:blue", lw=1, label="planned q[n]")
    ax.plot(p[:, 0], p[:, 1], color="tab:orange", lw=1.5, label="flown")
    dots = ax.scatter(gn[:, 0], gn[:, 1], c=bits / 1e6, cmap="viridis", s=60, edgecolor="k",
                      zorder=3, label="ground nodes")
    fig.colorbar(dots, ax=ax, shrink=0.8, label="bits delivered [Mbit]")
    for k, (x, y, _) in enumerate(gn):
        ax.annotate("GN%d" % k, (x, y), textcoords="offset points", xytext=(5, 5), fontsize=8)
    ax.scatter([bs[0]], [bs[1]], marker="^", s=120, color="tab:red", zorder=4, label="base station")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="upper right", fontsize=7)
    ax.set_title("top view")

    ax_snr.plot(t, snr, lw=1, color="tab:green")
    ax_snr.set_ylabel("SNR of the served GN [dB]")
    ax_snr.set_title("link over the flight")
    plt.setp(ax_snr.get_xticklabels(), visible=False)

    # The served GN on its own axis: one row per GN, idle samples left blank.
    ax_gn.step(t, np.where(served != idle, served, np.nan), where="post", color="0.3", lw=0.9)
    ax_gn.set_yticks(range(len(gn)))
    ax_gn.set_yticklabels(["GN%d" % k for k in range(len(gn))], fontsize=7)
    ax_gn.set_ylim(-0.5, len(gn) - 0.5)
    ax_gn.set_ylabel("served GN")
    ax_gn.set_xlabel("time [s]")
    ax_gn.grid(axis="y", color="0.9")

    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    sys.exit(main())
