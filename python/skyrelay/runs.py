"""Plans, flights and runs, from the C++ libraries or read back from a run log (run.h5)."""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any, Optional, Union

import numpy as np

from . import _core
from .scenario import Overrides, Scenario, as_scenario

ScenarioLike = Union[Scenario, Mapping[str, Any], str, os.PathLike, None]


class Group(Mapping):
    """One group of a run log: its datasets as numpy arrays (a mapping, also reachable as
    attributes: ``g.position_m``) and its attributes in ``summary``.

    Arrays computed in this process are read-only views into the C++ record (no copy; they
    keep it alive); use ``.copy()`` for a writable array.
    """

    def __init__(self, arrays: Mapping[str, np.ndarray], summary: Mapping[str, Any]) -> None:
        self._arrays = dict(arrays)
        self.summary: dict[str, Any] = dict(summary)

    def __getitem__(self, name: str) -> np.ndarray:
        return self._arrays[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._arrays)

    def __len__(self) -> int:
        return len(self._arrays)

    def __getattr__(self, name: str) -> np.ndarray:
        arrays = self.__dict__.get("_arrays", {})
        if name in arrays:
            return arrays[name]
        raise AttributeError(f"{type(self).__name__} has no array or attribute {name!r}")

    def __dir__(self) -> list[str]:
        return sorted(set(super().__dir__()) | set(self._arrays))

    def __repr__(self) -> str:
        return f"<skyrelay.{type(self).__name__} {', '.join(self._arrays)}>"

    # Identity, not Mapping's element-wise comparison (ambiguous for numpy arrays).
    __eq__ = object.__eq__
    __hash__ = object.__hash__


class Plan(Group):
    """A plan, as ``/plan`` of the log: ``position_m`` (N, 3) slot waypoints q[n], ``served_gn``
    (N,) GN served in slot n (-1 idle), ``slot_rate_bps``, ``slot_power_w``, ``slot_speed_mps``,
    ``slot_relay_power_w``, ``slot_snr_db`` (N,), ``gn_bits`` (K,) planned bits per GN, the
    search traces ``n_sweep_slots``/``n_sweep_r_min_bits`` and ``iterations_r_min_bits`` when
    the planner searched; ``summary`` holds ``r_min_bits``, ``energy_j``, ``slots``,
    ``algorithm``, ``termination``, ... (a planned plan also ``outage_gns``, ``init``,
    ``size_m``, ``sca_steps``, ``candidates``, which the log does not hold).
    """

    def __init__(self, arrays: Mapping[str, np.ndarray], summary: Mapping[str, Any],
                 handle: Optional[_core.Plan] = None) -> None:
        super().__init__(arrays, summary)
        self._handle = handle

    @property
    def r_min_bits(self) -> float:
        """Planned max-min bits: the least any GN receives."""
        return float(self.summary["r_min_bits"])

    @property
    def slots(self) -> int:
        """N."""
        return int(self.summary["slots"])


class Flight(Group):
    """A flight, as ``/sim`` and ``/radio`` of the log, sampled at ``physics.log_rate_hz``
    (T samples, the last one where the flight ended): ``time_s``, ``position_m`` (T, 3),
    ``velocity_mps``, ``reference_position_m``, ``power_w``, ``energy_j``; for a rigid body
    ``attitude_wxyz`` (T, 4), ``body_rate_radps``, ``motor_thrust_n``, ``motor_power_w`` (and
    BEMT rotor, battery columns); the radio's ``served_gn``, ``snr_db`` (NaN idle),
    ``rate_bps``, ``relay_power_w`` (T,) and ``gn_bits`` (K,) bits delivered. ``sim`` and
    ``radio`` are the two groups; ``summary`` joins their attributes (``outcome``,
    ``energy_j``, ``flight_time_s``, ``r_min_bits`` flown, ...).
    """

    def __init__(self, sim: Group, radio: Group) -> None:
        arrays = dict(radio)
        arrays.update(sim)
        summary = dict(radio.summary)
        summary.update(sim.summary)
        super().__init__(arrays, summary)
        self.sim = sim
        self.radio = radio

    @property
    def outcome(self) -> str:
        """completed, battery_depleted or crashed."""
        return str(self.summary["outcome"])

    @property
    def r_min_bits(self) -> float:
        """Flown max-min bits: the least any GN received."""
        return float(self.radio.summary["r_min_bits"])


class Run:
    """A run: ``plan``, ``flight``, ``validation`` (``/validation``: slot energies of the
    flight against the analytic model), ``layout`` (``/scenario``: ``gn_position_m``,
    ``bs_position_m``), ``attrs`` (root attributes), ``scenario`` and ``path`` (the log, if
    one was written or read)."""

    def __init__(self, plan: Plan, flight: Flight, validation: Group, layout: Group,
                 attrs: Mapping[str, Any], path: Optional[Path] = None,
                 record: Optional[_core.Record] = None) -> None:
        self.plan = plan
        self.flight = flight
        self.validation = validation
        self.layout = layout
        self.attrs = dict(attrs)
        self.path = path
        self._record = record

    @property
    def scenario(self) -> Scenario:
        """The resolved scenario the run was made with (the log's ``scenario`` attribute)."""
        return Scenario.from_yaml(str(self.attrs["scenario"]), "run.h5 scenario")

    def summary_text(self) -> str:
        """The summary ``skyrelay run`` prints (runs made in this process)."""
        if self._record is None:
            raise ValueError("summary_text: only for runs made in this process "
                             "(`skyrelay info RUN.h5` summarises a log)")
        return self._record.summary_text()

    @property
    def exit_code(self) -> int:
        """The CLI's exit code for the outcome: 0, or 3 if the flight crashed."""
        return 3 if self.flight.outcome == "crashed" else 0

    def __repr__(self) -> str:
        return (f"<skyrelay.Run r_min planned {self.plan.r_min_bits / 1e6:.3f} Mbit, flown "
                f"{self.flight.r_min_bits / 1e6:.3f} Mbit, {self.flight.outcome}>")


def _plan_from_handle(handle: _core.Plan) -> Plan:
    arrays, summary = handle.columns()
    return Plan(arrays, summary, handle)


def _flight_from_record(record: _core.Record) -> tuple[Flight, Group]:
    sim, radio, validation, sim_attrs, radio_attrs, validation_attrs = record.flight_columns()
    return Flight(Group(sim, sim_attrs), Group(radio, radio_attrs)), Group(validation,
                                                                           validation_attrs)


def _run_from_record(record: _core.Record, path: Optional[Path]) -> Run:
    arrays, summary = record.plan_columns()
    flight, validation = _flight_from_record(record)
    root, layout_arrays, layout_attrs = record.layout_columns()
    return Run(Plan(arrays, summary), flight, validation, Group(layout_arrays, layout_attrs), root,
               path, record)


def plan(scenario: ScenarioLike = None, overrides: Overrides = None, threads: int = 0) -> Plan:
    """Plans a scenario as ``skyrelay run`` does (``planner.algorithm``: hover, circle, rhombus,
    spiral or alg1), the search over the slot count on ``threads`` threads (0: all cores; the
    plan is the same for any count, ``skyrelay run --threads``). Releases the GIL; Ctrl-C
    interrupts (KeyboardInterrupt). Raises :class:`skyrelay.PlanError` when the request cannot
    be met, ValueError for a negative ``threads``."""
    s = as_scenario(scenario, overrides)
    return _plan_from_handle(_core.plan(s._core, threads))


def _plan_handle(s: Scenario, p: Plan) -> _core.Plan:
    if p._handle is not None:
        return p._handle
    # A plan read from a log or built by hand: its waypoints and schedule, priced again.
    return _core.plan_from_arrays(s._core, np.asarray(p["position_m"], dtype=np.float64),
                                  np.asarray(p["served_gn"], dtype=np.int32))


def fly(scenario: ScenarioLike, plan: Plan) -> Flight:
    """Flies a plan with the scenario's engine (``physics.engine``), the radio evaluated at
    every physics step, as ``skyrelay run`` flies its plan. A plan from :func:`plan` is flown
    as planned; any other (read from a log, or made of ``position_m`` and ``served_gn``) is
    priced again by the planner's model first. Releases the GIL; Ctrl-C interrupts."""
    s = as_scenario(scenario)
    record = _core.fly(s._core, _plan_handle(s, plan))
    flight, _ = _flight_from_record(record)
    return flight


def run(scenario: ScenarioLike = None, out: Union[str, os.PathLike, None] = None,
        overrides: Overrides = None, threads: int = 0) -> Run:
    """Plans and flies a scenario (the embedded default if None) and, with ``out``, writes
    ``out/run.h5`` by the code ``skyrelay run --out out`` uses (rendering, ``render.enabled``,
    is left to ``skyrelay render``); planner ``threads`` as :func:`plan`. Releases the GIL;
    Ctrl-C interrupts."""
    s = as_scenario(scenario, overrides)
    record = _core.run(s._core, threads)
    path = None
    if out is not None:
        path = Path(out) / "run.h5"
        record.write_log(os.fspath(path))
    return _run_from_record(record, path)


# ---- reading logs


def _decode(value: Any) -> Any:
    """h5py values as plain Python: bytes (fixed-length strings) as str, numpy scalars as
    Python numbers, string arrays as arrays of str."""
    if isinstance(value, bytes):
        return value.decode("utf-8")
    if isinstance(value, np.ndarray):
        if value.dtype.kind == "S":
            return np.char.decode(value, "utf-8")
        if value.dtype.kind == "O":
            return np.array([_decode(v) for v in value.ravel()], dtype=object).reshape(value.shape)
        return value
    if isinstance(value, np.generic):
        return value.item()
    return value


def read_group(h5: Any, name: str) -> Group:
    """Every dataset of an HDF5 group (h5py) as numpy arrays, its attributes as the summary.
    Datasets of subgroups are named ``sub/name``. An absent group is empty."""
    import h5py

    if name not in h5:
        return Group({}, {})
    group = h5[name]
    arrays: dict[str, np.ndarray] = {}

    def visit(path: str, obj: Any) -> None:
        if isinstance(obj, h5py.Dataset):
            value = _decode(obj[()])
            fill = obj.attrs.get("_FillValue")
            if fill is not None and isinstance(value, np.ndarray) and value.dtype.kind == "f":
                value = np.where(value == fill, np.nan, value)  # missing, as in memory
            arrays[path] = value

    group.visititems(visit)
    return Group(arrays, {k: _decode(v) for k, v in group.attrs.items()})


def read_run(path: Union[str, os.PathLike]) -> Run:
    """A run log (``run.h5`` of ``skyrelay run`` or :func:`run`) as the same objects
    :func:`run` returns: every dataset of ``/plan``, ``/sim``, ``/radio``, ``/validation`` and
    ``/scenario`` as numpy arrays, their attributes as summaries, strings as str."""
    import h5py

    with h5py.File(path, "r") as f:
        p = read_group(f, "/plan")
        sim = read_group(f, "/sim")
        radio = read_group(f, "/radio")
        validation = read_group(f, "/validation")
        layout = read_group(f, "/scenario")
        attrs = {k: _decode(v) for k, v in f.attrs.items()}
    return Run(Plan(p, p.summary), Flight(sim, radio), validation, layout, attrs, Path(path))
