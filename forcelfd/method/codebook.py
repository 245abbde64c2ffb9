"""Codebook formation (paper §2.4) and de-codification (§2.6).

Every normalised key point is quantised per dimension into ``resolution[j]`` groups over that dimension's
range ``[low_j, high_j]`` (for forcelfd's pipeline ``[0, weight]``, the scaler's output range).  A hidden
state is one *observed* combination of groups (a row of the codebook); the paper speaks of "all possible
combinations", but only observed ones can be estimated, so the codebook holds exactly those, sorted
lexicographically (state 0 is the smallest code, as in the authors' code).

Decoding maps a state back to a point: ``"center"`` is the paper's bin centre
``low + (q + 0.5) * (high - low) / G``; ``"centroid"`` is the mean of the training points that fell in that
cell, which removes the half-bin quantisation error for cells with data.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..core.errors import ForceLfDError

__all__ = ["Codebook", "quantize"]

DECODE_MODES = ("center", "centroid")


def quantize(
    X: np.ndarray,
    resolution: np.ndarray,
    low: np.ndarray | float = 0.0,
    high: np.ndarray | float = 1.0,
    round_decimals: int | None = None,
) -> np.ndarray:
    """Group index of every value, per dimension.

    ``q = floor(u * G)`` with ``u = (x - low) / (high - low)``, clipped to ``0 .. G-1`` (so ``u = 1`` falls in
    the last group, not in an extra one, and test data outside the training range falls in the edge groups).
    ``round_decimals=2`` first rounds ``u`` to two decimals, as the authors' code does (it caps the
    effective resolution at 100 levels).

    Parameters
    ----------
    X : ndarray, shape (n_points, n_dims)
    resolution : ndarray of int, shape (n_dims,)
    low, high : float or ndarray, shape (n_dims,)

    Returns
    -------
    ndarray of int32, shape (n_points, n_dims)
    """
    X = np.asarray(X, dtype=float)
    G = np.asarray(resolution)
    span = np.asarray(high, dtype=float) - np.asarray(low, dtype=float)
    u = (X - low) / np.where(span > 0, span, 1.0)
    if round_decimals is not None:
        u = np.round(u, round_decimals)
    q = np.floor(u * G)
    return np.clip(q, 0, G - 1).astype(np.int32)


class Codebook:
    """Observed-only codebook: quantise, encode to state indices, decode back.

    Parameters
    ----------
    resolution : sequence of int
        Number of groups per dimension (>= 1).
    low, high : float or sequence of float
        The range quantised in each dimension (default 0 and 1).
    decode : {"center", "centroid"}
        How :meth:`decode` maps a state to a point.
    round_decimals : int or None
        The authors' rounding of normalised values before quantisation (``2`` in their code); off by default.

    Attributes
    ----------
    codes_ : ndarray of int32, shape (n_states, n_dims)
        The observed group combinations, lexicographically sorted; row ``i`` is hidden state ``i``.
    counts_ : ndarray of int64, shape (n_states,)
        Training points per state.
    centroids_ : ndarray, shape (n_states, n_dims)
        Mean of the training points of each state.
    labels_ : ndarray of int64, shape (n_points,)
        The state of each training point.
    """

    def __init__(
        self,
        resolution: Sequence[int],
        low: float | Sequence[float] = 0.0,
        high: float | Sequence[float] = 1.0,
        decode: str = "center",
        round_decimals: int | None = None,
    ) -> None:
        self.resolution = resolution
        self.low = low
        self.high = high
        self.decode_mode = decode
        self.round_decimals = round_decimals

    # ------------------------------------------------------------------ checks
    def _params(self, n_dims: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        G = np.asarray(self.resolution)
        if G.ndim != 1 or G.size != n_dims:
            raise ForceLfDError(f"codebook resolution must give one group count per dimension ({n_dims}), got {G.size}")
        if not np.issubdtype(G.dtype, np.integer) or np.any(G < 1):
            raise ForceLfDError(f"codebook resolution must be positive integers, got {G.tolist()}")
        lo = np.broadcast_to(np.asarray(self.low, dtype=float), (n_dims,))
        hi = np.broadcast_to(np.asarray(self.high, dtype=float), (n_dims,))
        if np.any(hi < lo):
            raise ForceLfDError("codebook high must not be below low")
        if self.decode_mode not in DECODE_MODES:
            raise ForceLfDError(f"codebook decode must be one of {', '.join(DECODE_MODES)}, got {self.decode_mode!r}")
        return G.astype(np.int64), lo, hi

    def _check_X(self, X: np.ndarray) -> np.ndarray:
        X = np.asarray(X, dtype=float)
        if X.ndim != 2:
            raise ForceLfDError(f"codebook input must have shape (n_points, n_dims), got {X.shape}")
        if hasattr(self, "codes_") and X.shape[1] != self.codes_.shape[1]:
            raise ForceLfDError(f"codebook was fitted on {self.codes_.shape[1]} dimensions, got {X.shape[1]}")
        if not np.all(np.isfinite(X)):
            raise ForceLfDError("codebook input contains NaN or inf")
        return X

    # -------------------------------------------------------------------- API
    def quantize(self, X: np.ndarray) -> np.ndarray:
        """Group indices, shape (n_points, n_dims) (see :func:`quantize`)."""
        X = self._check_X(X)
        G, lo, hi = self._params(X.shape[1])
        return quantize(X, G, lo, hi, self.round_decimals)

    def fit(self, X: np.ndarray) -> Codebook:
        """Build the codebook from training points, shape (n_points, n_dims)."""
        X = self._check_X(X)
        if X.shape[0] == 0:
            raise ForceLfDError("codebook: no training points")
        codes = self.quantize(X)
        self.codes_, inverse, self.counts_ = np.unique(codes, axis=0, return_inverse=True, return_counts=True)
        self.labels_ = inverse.reshape(-1).astype(np.int64)
        sums = np.zeros((self.codes_.shape[0], X.shape[1]))
        np.add.at(sums, self.labels_, X)
        self.centroids_ = sums / self.counts_[:, None]
        self._keys = _row_keys(self.codes_)
        return self

    def fit_encode(self, X: np.ndarray) -> np.ndarray:
        return self.fit(X).labels_

    @property
    def n_states_(self) -> int:
        """Number of hidden states (observed codes)."""
        return int(self.codes_.shape[0])

    def encode(self, X: np.ndarray, strict: bool = False) -> np.ndarray:
        """State index of every point, shape (n_points,); ``-1`` for a code never seen in training.

        With ``strict=True`` an unseen code is an error naming the first such point.
        """
        self._fitted()
        return self.lookup(self.quantize(X), strict=strict)

    def lookup(self, codes: np.ndarray, strict: bool = False) -> np.ndarray:
        """State index of every code row, shape (n_points,), ``-1`` where absent."""
        self._fitted()
        keys = _row_keys(np.asarray(codes, dtype=np.int32))
        pos = np.searchsorted(self._keys, keys)
        pos_c = np.minimum(pos, self._keys.size - 1)
        found = self._keys[pos_c] == keys
        out = np.where(found, pos_c, -1).astype(np.int64)
        if strict and not found.all():
            k = int(np.flatnonzero(~found)[0])
            raise ForceLfDError(f"point {k} falls in a codebook cell never seen in training: {codes[k].tolist()}")
        return out

    def decode(self, states: np.ndarray, mode: str | None = None) -> np.ndarray:
        """Points of states, shape (n,) -> (n, n_dims), in the quantised (normalised) space."""
        self._fitted()
        states = np.asarray(states)
        if states.ndim != 1 or (states.size and (states.min() < 0 or states.max() >= self.n_states_)):
            raise ForceLfDError(f"states must be a 1-D array of indices in 0..{self.n_states_ - 1}")
        mode = mode or self.decode_mode
        if mode == "centroid":
            return self.centroids_[states]
        if mode != "center":
            raise ForceLfDError(f"decode mode must be one of {', '.join(DECODE_MODES)}, got {mode!r}")
        G, lo, hi = self._params(self.codes_.shape[1])
        return lo + (self.codes_[states] + 0.5) * (hi - lo) / G

    def _fitted(self) -> None:
        if not hasattr(self, "codes_"):
            raise ForceLfDError("Codebook is not fitted: call fit first")

    def set_fitted(self, codes: np.ndarray, counts: np.ndarray, centroids: np.ndarray) -> Codebook:
        """Restore a fitted codebook from saved arrays (used by model loading)."""
        self.codes_ = np.asarray(codes, dtype=np.int32)
        self.counts_ = np.asarray(counts, dtype=np.int64)
        self.centroids_ = np.asarray(centroids, dtype=float)
        self._params(self.codes_.shape[1])
        self._keys = _row_keys(self.codes_)
        return self


def _row_keys(codes: np.ndarray) -> np.ndarray:
    """One sortable key per code row: its big-endian bytes, whose byte order is the rows' lexicographic order
    for non-negative integers (so the keys of ``np.unique(axis=0)`` output are already sorted)."""
    c = np.ascontiguousarray(codes, dtype=">i4")
    return c.view(np.dtype((np.void, c.dtype.itemsize * c.shape[1]))).reshape(-1)
