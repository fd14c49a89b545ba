#!/usr/bin/python3
"""Plot a skyrelay run log: top view of the flight and the link over time.

usage: tools/plot_run.py RUN.h5 [--out FIGURE.png]
Reads only h5py and matplotlib (Debian's python3-h5py, python3-matplotlib).
"""
import argparse
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def text(value):
    """skyrelay writes fixed-length strings, which h5py returns as bytes."""
    return value.decode() if isinstance(value, (bytes, np.bytes_)) else str(value)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log")
    ap.add_argument("--out", default=None, help="PNG (or PDF) path; default: next to the log")
    args = ap.parse_args()
    out = args.out or args.log.rsplit(".", 1)[0] + ".png"

    with h5py.File(args.log, "r") as f:
        gn = f["/scenario/gn_position_m"][()]
        bs = f["/scenario/bs_position_m"][()]
        q = f["/plan/position_m"][()]
        t = f["/sim/time_s"][()]
        p = f["/sim/position_m"][()]
        snr = f["/radio/snr_db"][()]
        served = f["/radio/served_gn"][()]
        bits = f["/radio/gn_bits"][()]
        plan = f["/plan"].attrs
        title = "%s, %s / %s schedule, N = %d, r_min = %.2f Mbit" % (
            text(f.attrs["payload"]), text(plan["algorithm"]), text(plan["schedule"]), plan["slots"],
            f["/radio"].attrs["r_min_bits"] / 1e6)
        side = f["/scenario"].attrs["area_side_m"]

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 5.2), gridspec_kw={"width_ratios": [1, 1.3]})
    if side:
        h = side / 2
        ax.plot([-h, h, h, -h, -h], [-h, -h, h, h, -h], color="0.6", lw=1)
    ax.plot(q[:, 0], q[:, 1], "--", color="tab:blue", lw=1, label="planned q[n]")
    ax.plot(p[:, 0], p[:, 1], color="tab:orange", lw=1.5, label="flown")
    ax.scatter(gn[:, 0], gn[:, 1], c=bits / 1e6, cmap="viridis", s=60, edgecolor="k", zorder=3,
               label="ground nodes (colour: Mbit)")
    for k, (x, y, _) in enumerate(gn):
        ax.annotate(str(k), (x, y), textcoords="offset points", xytext=(5, 5), fontsize=8)
    ax.scatter([bs[0]], [bs[1]], marker="^", s=120, color="tab:red", zorder=4, label="base station")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="upper right", fontsize=7)
    ax.set_title("top view")

    ax2.plot(t, snr, lw=1, color="tab:green")
    ax2.set_xlabel("time [s]")
    ax2.set_ylabel("SNR of the served GN [dB]")
    ax3 = ax2.twinx()
    ax3.step(t, np.where(served >= 0, served, np.nan), where="post", color="0.4", lw=0.8)
    ax3.set_ylabel("served GN")
    ax2.set_title("link over the flight")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    sys.exit(main())
