"""Observation and action spaces in the shape of gymnasium.spaces (Box, Dict), without Gymnasium."""

import numpy as np


class Box:
    """A box in R^n (gymnasium.spaces.Box): `low` <= x <= `high` elementwise, of one shape and dtype."""

    def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
        self.dtype = np.dtype(dtype)
        if shape is None:
            shape = np.shape(low) if np.ndim(low) else np.shape(high)
        self.shape = tuple(int(n) for n in shape)
        self.low = np.full(self.shape, low, dtype=self.dtype) if np.ndim(low) == 0 else np.asarray(low, self.dtype)
        self.high = np.full(self.shape, high, dtype=self.dtype) if np.ndim(high) == 0 else np.asarray(high, self.dtype)
        if self.low.shape != self.shape or self.high.shape != self.shape:
            raise ValueError(f"Box: low {self.low.shape} and high {self.high.shape} must have the shape {self.shape}")
        self._np_random = np.random.default_rng(seed)

    def seed(self, seed=None):
        """Re-seeds sample(); returns [seed] as Gymnasium does."""
        self._np_random = np.random.default_rng(seed)
        return [seed]

    @property
    def np_random(self):
        return self._np_random

    def sample(self):
        """A uniform draw (integers: uniform over the whole range; unbounded floats: standard normal)."""
        if np.issubdtype(self.dtype, np.integer):
            return self._np_random.integers(self.low, self.high, size=self.shape, endpoint=True).astype(self.dtype)
        low, high = self.low.astype(np.float64), self.high.astype(np.float64)
        bounded = np.isfinite(low) & np.isfinite(high)
        x = self._np_random.standard_normal(self.shape)
        x[bounded] = self._np_random.uniform(low[bounded], high[bounded])
        return x.astype(self.dtype)

    def contains(self, x):
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self.dtype)
            except (ValueError, TypeError):
                return False
        return bool(
            x.shape == self.shape
            and np.can_cast(x.dtype, self.dtype)
            and np.all(x >= self.low)
            and np.all(x <= self.high)
        )

    def __contains__(self, x):
        return self.contains(x)

    def __eq__(self, other):
        return (
            isinstance(other, Box)
            and self.shape == other.shape
            and self.dtype == other.dtype
            and np.array_equal(self.low, other.low)
            and np.array_equal(self.high, other.high)
        )

    def __repr__(self):
        lo, hi = np.min(self.low), np.max(self.high)
        return f"Box({lo!s}, {hi!s}, {self.shape}, {self.dtype})"


class Dict:
    """A dictionary of spaces (gymnasium.spaces.Dict): samples and observations are dicts of their values."""

    def __init__(self, spaces, seed=None):
        self.spaces = dict(spaces)
        self.shape = None
        self.dtype = None
        self.seed(seed)

    def seed(self, seed=None):
        """Seeds every sub-space from one generator; returns the seeds used."""
        rng = np.random.default_rng(seed)
        seeds = [int(s) for s in rng.integers(0, 2**63, size=len(self.spaces))]
        for space, s in zip(self.spaces.values(), seeds):
            space.seed(s)
        return seeds

    def sample(self):
        return {k: space.sample() for k, space in self.spaces.items()}

    def contains(self, x):
        return isinstance(x, dict) and x.keys() == self.spaces.keys() and all(
            self.spaces[k].contains(v) for k, v in x.items()
        )

    def __contains__(self, x):
        return self.contains(x)

    def __getitem__(self, key):
        return self.spaces[key]

    def keys(self):
        return self.spaces.keys()

    def items(self):
        return self.spaces.items()

    def __eq__(self, other):
        return isinstance(other, Dict) and self.spaces == other.spaces

    def __repr__(self):
        return "Dict(" + ", ".join(f"{k!r}: {v}" for k, v in self.spaces.items()) + ")"
