"""Scenarios: every parameter of a run, resolved and validated by the C++ loader."""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from typing import Any, Union

import yaml

from . import _core

#: Overrides as the CLI's ``--set``: a mapping ``{"planner.algorithm": "alg1"}`` or strings
#: ``["planner.algorithm=alg1"]``. A string value is passed as written (parsed as YAML, like
#: ``--set key=value``); any other value is written as YAML first.
Overrides = Union[Mapping[str, Any], Iterable[str], None]

#: Source name of a scenario built from a dict (it is dumped to YAML, then loaded): errors name
#: it with the line of that YAML.
DICT_SOURCE = "<dict>"


def _plain(value: Any) -> Any:
    """numpy scalars and arrays as Python numbers and lists (YAML cannot dump them)."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _flow_yaml(value: Any) -> str:
    """One-line YAML text of a value, as ``--set key=<text>`` takes it."""
    text = yaml.safe_dump(_plain(value), default_flow_style=True).strip()
    if text.endswith("\n..."):  # a plain scalar at the root ends the document explicitly
        text = text[: -len("\n...")].strip()
    return text


def override_strings(overrides: Overrides) -> list[str]:
    """Overrides as the ``key=value`` strings the C++ loader (and ``--set``) take."""
    if overrides is None:
        return []
    if isinstance(overrides, Mapping):
        out = []
        for key, value in overrides.items():
            text = value if isinstance(value, str) else _flow_yaml(value)
            out.append(f"{key}={text}")
        return out
    if isinstance(overrides, str):
        return [overrides]
    return [str(o) for o in overrides]


class Scenario:
    """A resolved, validated scenario: defaults (the paper's Tables I and II), then a file or
    dict, then overrides, checked as ``skyrelay run`` checks them.

    ``Scenario()`` is the embedded default scenario (the paper's Fig. 5 setting, as
    ``skyrelay run`` with no FILE); ``Scenario(d)`` builds one from a dict over the built-in
    defaults, like a scenario file holding ``d`` (nested sections or dotted keys); a
    ``Scenario`` is immutable, :meth:`replace` returns a changed copy.

    Raises :class:`skyrelay.ScenarioError` with the loader's message (``file:line: key:
    expected ..., got ...``) and its ``file``, ``line`` and ``key``.
    """

    __slots__ = ("_core",)

    def __init__(self, source: Union[Mapping[str, Any], "Scenario", None] = None,
                 overrides: Overrides = None) -> None:
        sets = override_strings(overrides)
        if source is None:
            core = _core.Scenario.load_default(sets)
        elif isinstance(source, Scenario):
            core = source._core if not sets else _core.Scenario.load_text(
                source.to_yaml(), "<scenario>", sets)
        elif isinstance(source, _core.Scenario):
            core = source if not sets else _core.Scenario.load_text(
                source.to_yaml(), "<scenario>", sets)
        elif isinstance(source, Mapping):
            text = yaml.safe_dump(_plain(source), sort_keys=False)
            core = _core.Scenario.load_text(text, DICT_SOURCE, sets)
        else:
            raise TypeError("Scenario(source): expected a dict, a Scenario or None, got "
                            f"{type(source).__name__}; use Scenario.load(path) for a file")
        self._core = core

    @classmethod
    def load(cls, path: Union[str, os.PathLike, None] = None,
             overrides: Overrides = None) -> "Scenario":
        """A scenario file (``skyrelay run FILE --set ...``), or with ``path=None`` the
        embedded default scenario, with ``overrides`` as ``--set``."""
        sets = override_strings(overrides)
        if path is None:
            return cls._wrap(_core.Scenario.load_default(sets))
        return cls._wrap(_core.Scenario.load_file(os.fspath(path), sets))

    @classmethod
    def from_yaml(cls, text: str, source: str = "<yaml>",
                  overrides: Overrides = None) -> "Scenario":
        """A scenario from YAML text over the built-in defaults; ``source`` names it in
        errors."""
        return cls._wrap(_core.Scenario.load_text(text, source, override_strings(overrides)))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], overrides: Overrides = None) -> "Scenario":
        """Same as ``Scenario(data, overrides)``."""
        return cls(data, overrides)

    @classmethod
    def _wrap(cls, core: "_core.Scenario") -> "Scenario":
        s = cls.__new__(cls)
        s._core = core
        return s

    def replace(self, overrides: Overrides) -> "Scenario":
        """A copy with ``overrides`` applied (as ``--set`` on this scenario's resolved YAML)."""
        return Scenario(self, overrides)

    def to_yaml(self) -> str:
        """The fully resolved YAML (every key, GN positions listed), as
        ``skyrelay scenario show`` prints it and the run log's root attribute ``scenario``
        holds. ``Scenario.from_yaml(s.to_yaml()) == s``."""
        return self._core.to_yaml()

    def to_dict(self) -> dict[str, Any]:
        """The resolved scenario as nested dicts (sections, then keys with units in their
        names). ``Scenario(s.to_dict()) == s``."""
        return yaml.safe_load(self.to_yaml())

    def __getitem__(self, key: str) -> Any:
        """A value by dotted key, e.g. ``s["uav.battery_wh"]``."""
        node: Any = self.to_dict()
        for part in key.split("."):
            if not isinstance(node, Mapping) or part not in node:
                raise KeyError(key)
            node = node[part]
        return node

    @property
    def model(self) -> dict[str, Any]:
        """What the planner derives from the scenario, in SI: ``gn_position_m`` (K, 3),
        ``bs_position_m`` (3,), ``altitude_m``, ``area_side_m``, ``battery_j`` (nominal),
        ``energy_budget_j`` (what a plan may use: less the reserve), ``slot_s``,
        ``max_speed_mps``, ``step_s``, ``engine``, ``payload``, ``min_slots`` and
        ``max_slots`` (N_min, N_max), ``hover_power_w``."""
        return self._core.model()

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Scenario) and self.to_yaml() == other.to_yaml()

    def __hash__(self) -> int:
        return hash(self.to_yaml())

    def __repr__(self) -> str:
        m = self.model
        return (f"<skyrelay.Scenario {m['payload']}, {len(m['gn_position_m'])} GNs, "
                f"algorithm {self['planner.algorithm']}, engine {m['engine']}>")


def as_scenario(scenario: Union[Scenario, Mapping[str, Any], str, os.PathLike, None],
                overrides: Overrides = None) -> Scenario:
    """A Scenario from what the functions of this package accept: a Scenario, a dict, a file
    path, or None (the embedded default), with overrides."""
    if isinstance(scenario, (str, os.PathLike)):
        return Scenario.load(scenario, overrides)
    if isinstance(scenario, Scenario) and overrides is None:
        return scenario
    return Scenario(scenario, overrides)
