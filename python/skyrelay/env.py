"""A Gymnasium-style environment: fly the relay one TDMA slot at a time.

:class:`RelayEnv` follows the Gymnasium API (``reset(seed, options) -> (obs, info)``,
``step(action) -> (obs, reward, terminated, truncated, info)``, ``observation_space``,
``action_space``) without needing gymnasium. With gymnasium installed it subclasses
``gymnasium.Env``, uses ``gymnasium.spaces`` and is registered as ``skyrelay/RelayEnv-v0``
(``gymnasium.make("skyrelay/RelayEnv-v0")``); without it, :mod:`skyrelay.spaces` supplies
minimal Box, Discrete and Dict spaces.

Each step flies one slot through ``cosim::FlightSession``: the same flight engines
(``physics.engine``), the same radio evaluation at every physics step and the same
bookkeeping as ``skyrelay run``; docs/PYTHON.md describes the spaces and the reward.
"""

from __future__ import annotations

import threading
from typing import Any, Optional

import numpy as np

from . import _core
from .runs import Run, _run_from_record
from .scenario import Overrides, as_scenario

try:  # gymnasium is optional: its spaces and base class when present
    import gymnasium
    from gymnasium import spaces as _spaces

    _EnvBase: type = gymnasium.Env
except ImportError:  # pragma: no cover - exercised where gymnasium is absent
    gymnasium = None
    from . import spaces as _spaces

    _EnvBase = object

#: The id under which the environment is registered with gymnasium.
ENV_ID = "skyrelay/RelayEnv-v0"


class RelayEnv(_EnvBase):
    """The UAV relay as an environment: an episode is one flight from rest above the base
    station, one step is one slot of ``planner.slot_s``.

    Action (Dict):
      ``offset_m`` Box(-v_max dt, v_max dt, (2,)): the next slot's waypoint, relative to the
      previous waypoint, horizontal (the altitude stays ``uav.altitude_m``); longer offsets are
      scaled to v_max dt (the planner's speed limit) and waypoints are kept inside the area.
      ``gn`` Discrete(K + 1, start=-1): the GN served during the slot, -1 for none.

    Observation (Dict):
      ``position_m`` (3,) and ``velocity_mps`` (3,) of the flown vehicle (world frame),
      ``energy_left_j`` (1,) battery energy not yet drawn, ``gn_bits`` (K,) bits delivered to
      each GN so far.

    Reward: the increase of the minimum over GNs of the delivered bits during the slot (the
    max-min objective of the paper, made incremental), times ``reward_scale``.

    Terminated when the flight ends: battery depleted (the rigid body's battery cut-off, or
    for ``physics.engine: kinematic`` the energy drawn reaching the battery) or a crash.
    Truncated after ``max_slots`` slots (default N_max: the slots the battery lasts hovering).

    The flight: with ``physics.engine: kinematic`` a slot is the straight line to its waypoint
    in exactly ``slot_s``; the rigid body (``bullet``, the default) cannot look ahead, so it
    flies each slot rest to rest to its waypoint, and a long move lasts longer than ``slot_s``
    (1 m takes 1.7 s, 15 m 6.7 s at the default 4 m/s^2), the GN served all along. A slot that
    does not move is an exact hover.

    Args:
      scenario: a Scenario, dict, scenario file, or None for the embedded default.
      overrides: as ``--set``.
      max_slots: the episode length limit in slots.
      reward_scale: multiplies the reward (1: bits; 1e-6: Mbit).
      position_margin_m: how far outside the area (and above the altitude) the flown position
        may be within ``observation_space`` (the rigid body does not follow its reference
        exactly); default max(10 m, 5 % of the area's side).
    """

    metadata: dict[str, Any] = {"render_modes": []}
    render_mode = None

    def __init__(self, scenario: Any = None, *, overrides: Overrides = None,
                 max_slots: Optional[int] = None, reward_scale: float = 1.0,
                 position_margin_m: Optional[float] = None) -> None:
        self.scenario = as_scenario(scenario, overrides)
        m = self.scenario.model
        self.gn_count = int(len(m["gn_position_m"]))
        self.slot_s = float(m["slot_s"])
        self.max_step_m = float(m["max_speed_mps"]) * self.slot_s
        self.area_side_m = float(m["area_side_m"])
        self.altitude_m = float(m["altitude_m"])
        self.battery_j = float(m["battery_j"])
        self.max_slots = int(max_slots if max_slots is not None else m["max_slots"])
        if self.max_slots < 1:
            raise ValueError(f"max_slots: expected >= 1, got {self.max_slots}")
        self.reward_scale = float(reward_scale)
        half = 0.5 * self.area_side_m
        margin = (float(position_margin_m) if position_margin_m is not None
                  else max(10.0, 0.05 * self.area_side_m))
        f8 = np.float64
        self.action_space = _spaces.Dict({
            "offset_m": _spaces.Box(-self.max_step_m, self.max_step_m, shape=(2,), dtype=f8),
            "gn": _spaces.Discrete(self.gn_count + 1, start=-1),
        })
        self.observation_space = _spaces.Dict({
            "position_m": _spaces.Box(np.array([-half - margin, -half - margin, 0.0]),
                                      np.array([half + margin, half + margin,
                                                self.altitude_m + margin]), dtype=f8),
            "velocity_mps": _spaces.Box(-np.inf, np.inf, shape=(3,), dtype=f8),
            "energy_left_j": _spaces.Box(0.0, self.battery_j, shape=(1,), dtype=f8),
            "gn_bits": _spaces.Box(0.0, np.inf, shape=(self.gn_count,), dtype=f8),
        })
        self._session: Optional[_core.Session] = None
        self._record: Optional[_core.Record] = None
        self._waypoint = np.zeros(3)
        self._done = True
        self._closed = False
        # One step (its state reads, the slot flown, the waypoint kept) is one unit: threads
        # sharing an environment take turns, so no step sees half of another.
        self._lock = threading.RLock()
        if gymnasium is None:
            self._np_random = np.random.default_rng()

    if gymnasium is None:  # pragma: no cover - gymnasium.Env provides np_random otherwise
        @property
        def np_random(self) -> np.random.Generator:
            """The environment's random generator (seeded by ``reset(seed=...)``)."""
            return self._np_random

    def close(self) -> None:
        """Releases the flight; reset(), step() and episode() then raise RuntimeError."""
        with self._lock:
            if self._session is not None:
                self._session.close()
            self._closed = True

    def _check_open(self, what: str) -> None:
        if self._closed:
            raise RuntimeError(f"{what}: the environment is closed")

    # ---- Gymnasium API

    def reset(self, *, seed: Optional[int] = None,
              options: Optional[dict[str, Any]] = None) -> tuple[dict[str, np.ndarray], dict]:
        """Starts a new flight at rest above the base station.

        ``seed`` seeds ``np_random`` and the action space's sampling; the flight itself is
        deterministic (its randomness, GN layout, gusts and fading, comes from the scenario's
        ``seed``). ``options={"overrides": {...}}`` changes the scenario for this and later
        episodes (e.g. ``{"seed": 7}`` for another GN layout); the GN count must not change.
        """
        with self._lock:
            return self._reset(seed, options)

    def _reset(self, seed: Optional[int], options: Optional[dict[str, Any]]
               ) -> tuple[dict[str, np.ndarray], dict]:
        self._check_open("reset")
        if gymnasium is not None:
            super().reset(seed=seed)
        elif seed is not None:
            self._np_random = np.random.default_rng(seed)
        if seed is not None:
            self.action_space.seed(seed)
        if options and options.get("overrides"):
            scenario = self.scenario.replace(options["overrides"])
            if len(scenario.model["gn_position_m"]) != self.gn_count:
                raise ValueError("reset: the overrides change the number of GNs; make a new "
                                 "RelayEnv for that")
            self.scenario = scenario
        self._session = _core.Session(self.scenario._core)
        self._record = None
        self._waypoint = np.array(self._session.start_m, dtype=np.float64)
        self._done = False
        state = self._session.state()
        return self._observation(state), self._info(state, served_gn=-1)

    def step(self, action: dict[str, Any]) -> tuple[dict[str, np.ndarray], float, bool, bool,
                                                    dict]:
        """Flies one slot: to the previous waypoint plus ``action["offset_m"]``, serving
        ``action["gn"]``."""
        with self._lock:
            return self._step(action)

    def _step(self, action: dict[str, Any]) -> tuple[dict[str, np.ndarray], float, bool, bool,
                                                     dict]:
        self._check_open("step")
        if self._session is None or self._done:
            raise RuntimeError("step: the episode has ended (or not started); call reset()")
        offset = np.asarray(action["offset_m"], dtype=np.float64).reshape(2)
        if not np.all(np.isfinite(offset)):
            raise ValueError(f"step: offset_m must be finite, got {offset}")
        norm = float(np.hypot(offset[0], offset[1]))
        if norm > self.max_step_m:  # the speed limit v_max over one slot
            offset = offset * (self.max_step_m / norm)
        served_gn = int(action["gn"])
        if not -1 <= served_gn < self.gn_count:
            raise ValueError(f"step: gn must be -1 (idle) or 0..{self.gn_count - 1}, "
                             f"got {served_gn}")
        half = 0.5 * self.area_side_m
        waypoint = np.array([*np.clip(self._waypoint[:2] + offset, -half, half), self.altitude_m])

        before = self._session.state()
        r_min_before = float(np.min(before["gn_bits"])) if self.gn_count else 0.0
        self._session.fly_slot(waypoint, served_gn)
        self._waypoint = waypoint
        state = self._session.state()
        r_min = float(np.min(state["gn_bits"])) if self.gn_count else 0.0
        terminated = bool(state["ended"])
        truncated = not terminated and int(state["slots"]) >= self.max_slots
        self._done = terminated or truncated
        reward = (r_min - r_min_before) * self.reward_scale
        return (self._observation(state), reward, terminated, truncated,
                self._info(state, served_gn))

    # ---- after an episode

    def episode(self) -> Run:
        """The episode's flight as a :class:`skyrelay.Run` (plan: the waypoints and GNs the
        actions chose; flight: its trace), ending the flight if it still runs. ``.plan``,
        ``.flight``; write it with :meth:`write_log`."""
        with self._lock:
            self._check_open("episode")
            return self._episode()

    def _episode(self) -> Run:
        if self._session is None:
            raise RuntimeError("episode: no episode yet; call reset()")
        if self._record is None:
            self._record = self._session.finish()
            self._done = True
        return _run_from_record(self._record, None)

    def write_log(self, path: str) -> None:
        """Writes the episode as a run log (the layout of ``run.h5``)."""
        with self._lock:
            self.episode()
            assert self._record is not None
            self._record.write_log(str(path))

    # ---- helpers

    def _observation(self, state: dict[str, Any]) -> dict[str, np.ndarray]:
        left = max(self.battery_j - float(state["energy_j"]), 0.0)
        return {
            "position_m": np.array(state["position_m"], dtype=np.float64),
            "velocity_mps": np.array(state["velocity_mps"], dtype=np.float64),
            "energy_left_j": np.array([left], dtype=np.float64),
            "gn_bits": np.array(state["gn_bits"], dtype=np.float64),
        }

    def _info(self, state: dict[str, Any], served_gn: int) -> dict[str, Any]:
        bits = np.asarray(state["gn_bits"])
        return {
            "t_s": float(state["t_s"]),
            "slot": int(state["slots"]),
            "waypoint_m": self._waypoint.copy(),
            "served_gn": served_gn,
            "energy_j": float(state["energy_j"]),
            "power_w": float(state["power_w"]),
            "battery_j": self.battery_j,
            "r_min_bits": float(bits.min()) if bits.size else 0.0,
            "outcome": str(state["outcome"]),
        }


if gymnasium is not None and ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="skyrelay.env:RelayEnv")
