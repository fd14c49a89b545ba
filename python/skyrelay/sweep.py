"""Monte Carlo parameter sweeps: run by the C++ sweep engine, read back from sweep.h5."""

from __future__ import annotations

import os
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Optional, Union

import numpy as np
import yaml

from . import _core
from .runs import _decode, read_group
from .scenario import Overrides, _plain, override_strings

#: Source name of a sweep given as a dict: errors name it; a relative ``base`` is relative to
#: the current folder.
DICT_SOURCE = "<dict>"


class SweepResult:
    """``sweep.h5`` as numpy arrays with axis names.

    - ``axes``: the grid's axis names in order (scenario keys such as ``payload.elements``, or
      case axes such as ``method``); ``grid[axis]`` their values (numbers, or str labels).
    - ``stats[name]``: per grid point, shape ``tuple(len(grid[a]) for a in axes)``:
      ``r_min_bits_mean``, ``r_min_bits_std``, ``r_min_bits_ci_low``/``_ci_high`` (Student-t 95 %
      of the mean), ``outage_fraction``, ``n_done``, ``n_ok``, ``slots_mean``, ... (flown sweeps
      also ``flown_r_min_bits_*``, ``energy_error_rel_*``).
    - ``instances[name]``: per instance i = g * M + m (M = ``attrs["monte_carlo"]``):
      ``grid_index``, ``mc_index``, ``seed``, ``status``, ``r_min_bits``, ``energy_j``, ...
    - ``attrs``: the root attributes (``sweep_name``, ``monte_carlo``, ``complete``, ...).
    """

    def __init__(self, path: Path, attrs: Mapping[str, Any], axes: list[str],
                 grid: Mapping[str, np.ndarray], stats: Mapping[str, np.ndarray],
                 instances: Mapping[str, np.ndarray], grid_extra: Mapping[str, np.ndarray]) -> None:
        self.path = path
        self.attrs = dict(attrs)
        self.axes = list(axes)
        self.grid = dict(grid)
        self.stats = dict(stats)
        self.instances = dict(instances)
        #: ``point_index`` (G, D), ``overrides`` (G,) and each case axis's ``<axis>.set``.
        self.grid_extra = dict(grid_extra)

    @property
    def shape(self) -> tuple[int, ...]:
        """Points per axis: the shape of every ``stats`` array."""
        return tuple(len(self.grid[a]) for a in self.axes)

    def stat(self, name: str, **select: Any) -> np.ndarray:
        """``stats[name]`` with some axes fixed by value, e.g.
        ``r.stat("r_min_bits_mean", **{"area.side_m": 750})``; the remaining axes keep their
        order. Keys with dots go through ``**{...}``."""
        values = self.stats[name]
        index: list[Any] = []
        for axis in self.axes:
            if axis in select:
                matches = np.flatnonzero(np.asarray(self.grid[axis]) == select.pop(axis))
                if matches.size == 0:
                    raise KeyError(f"{axis}: no grid value equal to the one selected")
                index.append(int(matches[0]))
            else:
                index.append(slice(None))
        if select:
            raise KeyError(f"not an axis of this sweep: {', '.join(select)}")
        return values[tuple(index)]

    def __repr__(self) -> str:
        dims = ", ".join(f"{a}: {n}" for a, n in zip(self.axes, self.shape))
        return (f"<skyrelay.SweepResult {self.attrs.get('sweep_name')} ({dims}) x "
                f"{self.attrs.get('monte_carlo')} Monte Carlo>")


def read_sweep(path: Union[str, os.PathLike]) -> SweepResult:
    """A ``sweep.h5`` (of ``skyrelay sweep`` or :func:`sweep`), or the folder holding it."""
    import h5py

    path = Path(path)
    if path.is_dir():
        path = path / "sweep.h5"
    with h5py.File(path, "r") as f:
        attrs = {k: _decode(v) for k, v in f.attrs.items()}
        grid_group = read_group(f, "/grid")
        axis_pos: dict[str, int] = {}
        if "grid" in f:
            for name, ds in f["grid"].items():
                if "axis" in ds.attrs:
                    axis_pos[name] = int(ds.attrs["axis"])
        axes = sorted(axis_pos, key=axis_pos.__getitem__)
        grid = {a: grid_group[a] for a in axes}
        extra = {k: v for k, v in grid_group.items() if k not in axis_pos}
        stats = dict(read_group(f, "/stats"))
        instances = dict(read_group(f, "/instances"))
    return SweepResult(path, attrs, axes, grid, stats, instances, extra)


def sweep(sweep_file: Union[str, os.PathLike, Mapping[str, Any]],
          out: Union[str, os.PathLike], jobs: int = 0, mc: Optional[int] = None,
          fly: bool = False, overrides: Overrides = None, progress: bool = False) -> SweepResult:
    """Runs (or resumes) a sweep into ``out`` as ``skyrelay sweep FILE --out OUT --jobs JOBS
    --mc MC [--fly] [--set ...]`` does, and reads ``out/sweep.h5`` back.

    ``sweep_file`` is a sweep YAML file or the same content as a dict (``grid``,
    ``monte_carlo``, ``scenario``, ...: see ``scenarios/paper/*.yaml``). ``jobs`` 0 uses every
    core. The whole sweep is checked before anything runs (:class:`skyrelay.SweepError`).
    Releases the GIL; the first Ctrl-C lets the instances in flight finish, writes sweep.h5 and
    raises KeyboardInterrupt (rerunning resumes from the journal). Warnings the CLI prints
    (valid but probably unintended settings) are issued as :class:`UserWarning`.
    """
    sets = override_strings(overrides)
    if isinstance(sweep_file, Mapping):
        text = yaml.safe_dump(_plain(sweep_file), sort_keys=False)
        spec = _core.SweepSpec.parse(text, DICT_SOURCE, sets)
    else:
        spec = _core.SweepSpec.load_file(os.fspath(sweep_file), sets)
    if mc is not None:
        spec.set_monte_carlo(int(mc))
    if fly:
        spec.fly = True
    for w in spec.warnings():
        warnings.warn(w, UserWarning, stacklevel=2)
    outcome = _core.run_sweep(spec, os.fspath(out), int(jobs), bool(progress))
    return read_sweep(outcome["h5_path"])
