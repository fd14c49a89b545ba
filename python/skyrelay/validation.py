"""The physics against the analytic power models (``skyrelay validate``, docs/VALIDATION.md)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Optional, Union

from . import _core
from .scenario import Overrides, override_strings


class Validation:
    """What ``skyrelay validate`` computes.

    - ``manoeuvres``: one dict per canonical manoeuvre (hovers, winds, cruises, circle, square,
      climb): ``name``, ``energy_physics_j`` (the rigid-body flight), ``energy_paper_j``
      (eq. (14)), ``energy_kinematic_j``, ``energy_zeng_j``, ``rel_error_*``, per-slot energies,
      the flown ``time_s``/``position_m``, ...
    - ``speed_sweeps``: per vehicle, steady level flight 0-20 m/s: ``speed_mps`` and
      ``power_physics_w``, ``power_paper_w``, ``power_zeng_w``, ``power_kinematic_w``, ...
    - ``static_power``: per vehicle with a Table I fit, thrust against electrical power.
    - ``text``: the tables the CLI prints; ``path``: validation.h5 if written.
    """

    def __init__(self, report: _core.ValidationReport, path: Optional[Path]) -> None:
        self._report = report
        self.manoeuvres: list[dict[str, Any]] = report.manoeuvres()
        self.speed_sweeps: list[dict[str, Any]] = report.speed_sweeps()
        self.static_power: list[dict[str, Any]] = report.static_power()
        self.text: str = report.text()
        self.path = path

    def manoeuvre(self, name: str) -> dict[str, Any]:
        """The result of one manoeuvre by name."""
        for m in self.manoeuvres:
            if m["name"] == name:
                return m
        raise KeyError(name)

    def __repr__(self) -> str:
        return (f"<skyrelay.Validation {len(self.manoeuvres)} manoeuvres, "
                f"{len(self.speed_sweeps)} speed sweeps>")


def validate(out: Union[str, os.PathLike, None] = None, overrides: Overrides = None) -> Validation:
    """Flies the canonical manoeuvres and the level-flight speed sweeps in the rigid-body
    physics and compares the energy with the paper's, the kinematic and Zeng's power models,
    as ``skyrelay validate [--out OUT] [--set ...]``; with ``out``, writes ``out/validation.h5``
    as the CLI does. ``uav.vehicle`` among the overrides selects the swept vehicle only.
    Releases the GIL (a Ctrl-C is raised when the validation returns)."""
    report = _core.validate(override_strings(overrides))
    path = None
    if out is not None:
        path = Path(out) / "validation.h5"
        report.write_log(os.fspath(path))
    return Validation(report, path)
