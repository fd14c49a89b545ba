"""Minimal Box, Discrete and Dict spaces with the Gymnasium API (``sample``, ``contains``,
``seed``, ``shape``, ``dtype``), used by :class:`skyrelay.env.RelayEnv` when gymnasium is not
installed; with gymnasium installed the env uses ``gymnasium.spaces`` instead."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Optional, Union

import numpy as np


class Space:
    """Base of the spaces: a seeded numpy Generator for ``sample``."""

    def __init__(self, shape: Optional[tuple[int, ...]], dtype: Any,
                 seed: Optional[int] = None) -> None:
        self.shape = shape
        self.dtype = None if dtype is None else np.dtype(dtype)
        self._rng = np.random.default_rng(seed)

    @property
    def np_random(self) -> np.random.Generator:
        return self._rng

    def seed(self, seed: Optional[int] = None) -> list[Optional[int]]:
        """Reseeds ``sample``."""
        self._rng = np.random.default_rng(seed)
        return [seed]

    def sample(self) -> Any:  # pragma: no cover - overridden
        raise NotImplementedError

    def contains(self, x: Any) -> bool:  # pragma: no cover - overridden
        raise NotImplementedError

    def __contains__(self, x: Any) -> bool:
        return self.contains(x)


class Box(Space):
    """An n-dimensional box [low, high] (bounds may be infinite)."""

    def __init__(self, low: Union[float, np.ndarray], high: Union[float, np.ndarray],
                 shape: Optional[tuple[int, ...]] = None, dtype: Any = np.float64,
                 seed: Optional[int] = None) -> None:
        if shape is None:
            shape = np.broadcast(np.asarray(low), np.asarray(high)).shape
        self.low = np.broadcast_to(np.asarray(low, dtype=dtype), shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=dtype), shape).copy()
        super().__init__(tuple(shape), dtype, seed)

    def sample(self) -> np.ndarray:
        """Uniform where both bounds are finite, else normal / exponential (as gymnasium)."""
        low, high = self.low.astype(np.float64), self.high.astype(np.float64)
        out = np.empty(self.shape)
        lo_ok, hi_ok = np.isfinite(low), np.isfinite(high)
        both = lo_ok & hi_ok
        out[both] = self._rng.uniform(low[both], high[both])
        only_lo = lo_ok & ~hi_ok
        out[only_lo] = low[only_lo] + self._rng.exponential(size=int(only_lo.sum()))
        only_hi = ~lo_ok & hi_ok
        out[only_hi] = high[only_hi] - self._rng.exponential(size=int(only_hi.sum()))
        neither = ~lo_ok & ~hi_ok
        out[neither] = self._rng.normal(size=int(neither.sum()))
        return out.astype(self.dtype)

    def contains(self, x: Any) -> bool:
        a = np.asarray(x)
        return (a.shape == self.shape and bool(np.all(a >= self.low))
                and bool(np.all(a <= self.high)))

    def __repr__(self) -> str:
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


class Discrete(Space):
    """The integers start, start + 1, ..., start + n - 1."""

    def __init__(self, n: int, seed: Optional[int] = None, start: int = 0) -> None:
        self.n = int(n)
        self.start = int(start)
        super().__init__((), np.int64, seed)

    def sample(self) -> np.int64:
        return np.int64(self.start + self._rng.integers(self.n))

    def contains(self, x: Any) -> bool:
        a = np.asarray(x)
        if a.shape != () or a.dtype.kind not in "iu":
            return False
        return self.start <= int(a) < self.start + self.n

    def __repr__(self) -> str:
        return f"Discrete({self.n}, start={self.start})"


class Dict(Space):
    """A dict of named spaces."""

    def __init__(self, spaces: Mapping[str, Space], seed: Optional[int] = None) -> None:
        self.spaces = dict(spaces)
        super().__init__(None, None, seed)
        self.seed(seed)

    def seed(self, seed: Optional[int] = None) -> list[Optional[int]]:
        """Seeds every subspace from one seed (their own streams)."""
        self._rng = np.random.default_rng(seed)
        seeds = np.random.SeedSequence(seed).spawn(len(self.spaces)) if seed is not None else None
        for i, space in enumerate(self.spaces.values()):
            space.seed(None if seeds is None else int(seeds[i].generate_state(1)[0]))
        return [seed]

    def sample(self) -> dict[str, Any]:
        return {k: s.sample() for k, s in self.spaces.items()}

    def contains(self, x: Any) -> bool:
        return (isinstance(x, Mapping) and set(x) == set(self.spaces)
                and all(s.contains(x[k]) for k, s in self.spaces.items()))

    def __getitem__(self, key: str) -> Space:
        return self.spaces[key]

    def __repr__(self) -> str:
        return "Dict(" + ", ".join(f"{k}: {s!r}" for k, s in self.spaces.items()) + ")"
