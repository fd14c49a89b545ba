#!/usr/bin/env python3
"""Two Python threads planning at once against one thread planning twice (the GIL is released
while C++ plans). Reported as a ratio, with a reference workload that also releases the GIL
(hashlib), since both depend on what else the machine runs.

    PYTHONPATH=build/release/python python3 bench/python_gil_bench.py [--repeats 3]
"""

from __future__ import annotations

import argparse
import hashlib
import threading
import time

import skyrelay

# Algorithm 1 on a shrunk layout: about 1.5 s per plan.
ALG1_SMALL = {"render.enabled": False, "planner.algorithm": "alg1", "ground_nodes.count": 4,
              "area.side_m": 400}


def wall(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def parallel(fn) -> float:
    threads = [threading.Thread(target=fn) for _ in range(2)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return time.perf_counter() - t0


def ratio(fn, repeats: int) -> tuple[float, float, float]:
    """(two-thread wall / serial wall, serial s, parallel s), best of `repeats` each."""
    serial = min(wall(lambda: (fn(), fn())) for _ in range(repeats))
    both = min(parallel(fn) for _ in range(repeats))
    return both / serial, serial, both


def hash_work() -> None:
    buf = b"x" * (32 << 20)
    for _ in range(4):
        hashlib.sha256(buf).digest()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    s = skyrelay.Scenario.load(overrides=ALG1_SMALL)
    skyrelay.plan(s)  # warm up (vehicle tables, page faults)
    for name, fn in (("hashlib (reference)", hash_work), ("skyrelay.plan", lambda: skyrelay.plan(s))):
        r, serial, both = ratio(fn, args.repeats)
        print(f"{name:22s} two threads / serial = {r:.2f}  (serial {serial:.2f} s, "
              f"two threads {both:.2f} s)")


if __name__ == "__main__":
    main()
