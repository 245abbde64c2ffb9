"""An explicit memo of Douglas–Peucker results, shared across folds, configurations and learners.

Simplification is the expensive step of fitting the HMM pipeline (an N-D Douglas–Peucker pass over every
training trial) and its result depends only on the scaled trial, the tolerance and the simplifier: in
leave-one-out most folds share the scaler's global minimum and maximum, and configurations that differ only in
resolution, time groups or decoding share every simplification.  A :class:`KeypointCache` passed to
:meth:`forcelfd.method.pipeline.ForceLfD.fit` (and used by :func:`forcelfd.evaluation.cross_validate`) returns
exactly what :func:`forcelfd.method.simplify.simplify` would — its key is a hash of the scaled values themselves.
"""

from __future__ import annotations

import hashlib

import numpy as np

from .simplify import simplify

__all__ = ["KeypointCache"]


class KeypointCache:
    """Memoised :func:`forcelfd.method.simplify.simplify`.

    Parameters
    ----------
    max_entries : int
        The memo is cleared when it holds this many results (a bound on memory: each entry is one index
        array, a few hundred bytes for a typical trial).

    Attributes
    ----------
    hits, misses : int
        Lookups answered from the memo and computed.
    """

    def __init__(self, max_entries: int = 50_000) -> None:
        self.max_entries = int(max_entries)
        self.hits = 0
        self.misses = 0
        self._memo: dict[tuple, np.ndarray] = {}

    def __len__(self) -> int:
        return len(self._memo)

    def simplify(self, Z: np.ndarray, tolerance: float, method: str) -> np.ndarray:
        """The key-point indices of ``Z`` (shape (n_points, n_dims)), as :func:`forcelfd.method.simplify.simplify`."""
        Z = np.ascontiguousarray(Z, dtype=float)
        key = (hashlib.blake2b(Z.tobytes(), digest_size=16).digest(), Z.shape, float(tolerance), str(method))
        idx = self._memo.get(key)
        if idx is not None:
            self.hits += 1
            return idx
        self.misses += 1
        idx = simplify(Z, tolerance, method=method)
        idx.setflags(write=False)
        if len(self._memo) >= self.max_entries:
            self._memo.clear()
        self._memo[key] = idx
        return idx
