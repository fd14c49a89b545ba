"""skyrelay from Python: plan, fly and log UAV-mounted RIS / full-duplex relay missions.

The functions call the C++ libraries that ``skyrelay`` (the CLI) runs, so a plan, a flight or
a log made here is the one the CLI makes for the same scenario::

    import skyrelay
    s = skyrelay.Scenario.load(overrides={"planner.algorithm": "alg1"})
    p = skyrelay.plan(s)                    # Plan: position_m (N, 3), served_gn, ...
    f = skyrelay.fly(s, p)                  # Flight: time_s, position_m, snr_db, ...
    r = skyrelay.run(s, out="out")          # both, and out/run.h5 as `skyrelay run`
    r = skyrelay.read_run("out/run.h5")     # the same objects from a log

Also :func:`sweep` (Monte Carlo sweeps -> :class:`SweepResult`), :func:`validate` (physics vs
the analytic power models) and :class:`skyrelay.env.RelayEnv` (a Gymnasium-style
environment). Planning, flights and sweeps release the GIL; Ctrl-C interrupts them. Errors:
:class:`Error`, :class:`ScenarioError` (``file``, ``line``, ``key``), :class:`PlanError`,
:class:`SweepError`. See docs/PYTHON.md.
"""

from ._core import Error, PlanError, ScenarioError, SweepError, version
from .runs import Flight, Group, Plan, Run, fly, plan, read_run, run
from .scenario import Scenario
from .sweep import SweepResult, read_sweep, sweep
from .validation import Validation, validate

__version__ = version()

__all__ = [
    "Error",
    "Flight",
    "Group",
    "Plan",
    "PlanError",
    "Run",
    "Scenario",
    "ScenarioError",
    "SweepError",
    "SweepResult",
    "Validation",
    "fly",
    "plan",
    "read_run",
    "read_sweep",
    "run",
    "sweep",
    "validate",
    "version",
]
