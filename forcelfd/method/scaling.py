"""Weighted per-magnitude min–max normalisation (paper §2.2.2).

Each magnitude (position, velocity, force, torque) is scaled with ONE range shared by all of its axes and
all training demonstrations, so its geometry is scaled isotropically, then multiplied by the magnitude's
weight: ``z = w * (x - min_m) / (max_m - min_m)``.  ``inverse_transform`` divides the weight out again.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ..core.errors import ForceLfDError
from ..data.types import magnitude_of

__all__ = ["MagnitudeScaler"]


class MagnitudeScaler:
    """Min–max scaling per magnitude with a shared range over its axes, times a weight per magnitude.

    Parameters
    ----------
    columns : sequence of str
        The column of each feature (``"x"``, ``"vy"``, ``"fz"``, ...); features are grouped by magnitude.
    weights : mapping of str to float, optional
        Weight per magnitude (default 1 for every magnitude).  Must be positive.

    Attributes
    ----------
    magnitudes_ : tuple of str
        The magnitudes present, in column order of first appearance.
    data_min_, data_max_ : ndarray, shape (n_magnitudes,)
        Global minimum and maximum of each magnitude over its axes and the fitting data, physical units.
    min_, scale_, weight_ : ndarray, shape (n_features,)
        Per-feature copies of the magnitude's minimum, range (1 where the range is zero) and weight.
    """

    def __init__(self, columns: Sequence[str], weights: Mapping[str, float] | None = None) -> None:
        self.columns = tuple(columns)
        self.weights = dict(weights or {})

    def _check(self) -> None:
        if not self.columns:
            raise ForceLfDError("MagnitudeScaler: columns is empty")
        mags = [magnitude_of(c) for c in self.columns]
        for m, w in self.weights.items():
            if isinstance(w, bool) or not isinstance(w, int | float | np.floating) or not np.isfinite(w) or w <= 0:
                raise ForceLfDError(f"weight of {m} must be a positive number, got {w!r}")
        self._mags = mags

    def fit(self, X: np.ndarray) -> MagnitudeScaler:
        """Learn each magnitude's global min and max.

        Parameters
        ----------
        X : ndarray, shape (n_samples, n_features)
            Samples of all training demonstrations stacked, in physical units.
        """
        self._check()
        X = self._as_2d(X)
        mags = self._mags
        self.magnitudes_ = tuple(dict.fromkeys(mags))
        lo = np.empty(len(self.magnitudes_))
        hi = np.empty(len(self.magnitudes_))
        for k, m in enumerate(self.magnitudes_):
            cols = [j for j, mm in enumerate(mags) if mm == m]
            lo[k], hi[k] = X[:, cols].min(), X[:, cols].max()
        return self._set_range(lo, hi)

    def _set_range(self, lo: np.ndarray, hi: np.ndarray) -> MagnitudeScaler:
        """Store the per-magnitude range and derive the per-feature arrays."""
        self.data_min_, self.data_max_ = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
        which = np.array([self.magnitudes_.index(m) for m in self._mags])
        rng = (self.data_max_ - self.data_min_)[which]
        self.min_ = self.data_min_[which]
        self.scale_ = np.where(rng > 0, rng, 1.0)
        self.weight_ = np.array([float(self.weights.get(m, 1.0)) for m in self._mags])
        return self

    def _as_2d(self, X: np.ndarray) -> np.ndarray:
        X = np.asarray(X, dtype=float)
        if X.ndim != 2 or X.shape[1] != len(self.columns):
            raise ForceLfDError(
                f"MagnitudeScaler: expected an array of shape (n_samples, {len(self.columns)}) "
                f"for columns {', '.join(self.columns)}, got {X.shape}"
            )
        if X.shape[0] == 0:
            raise ForceLfDError("MagnitudeScaler: no samples")
        if not np.all(np.isfinite(X)):
            raise ForceLfDError("MagnitudeScaler: NaN or inf in the data")
        return X

    def _fitted(self) -> None:
        if not hasattr(self, "min_"):
            raise ForceLfDError("MagnitudeScaler is not fitted: call fit first")

    def transform(self, X: np.ndarray) -> np.ndarray:
        """Scale to ``[0, weight]`` per magnitude (data outside the fitted range falls outside it).

        A magnitude with zero range maps to 0.  Shape (n_samples, n_features) in and out.
        """
        self._fitted()
        X = self._as_2d(X)
        return (X - self.min_) / self.scale_ * self.weight_

    def fit_transform(self, X: np.ndarray) -> np.ndarray:
        return self.fit(X).transform(X)

    def inverse_transform(self, Z: np.ndarray) -> np.ndarray:
        """Back to physical units: ``x = z / weight * range + min`` (weights divided out)."""
        self._fitted()
        Z = self._as_2d(Z)
        return Z / self.weight_ * self.scale_ + self.min_

    def to_dict(self) -> dict:
        self._fitted()
        return {
            "columns": list(self.columns),
            "weights": self.weights,
            "data_min": self.data_min_.tolist(),
            "data_max": self.data_max_.tolist(),
        }

    @classmethod
    def from_dict(cls, d: Mapping) -> MagnitudeScaler:
        self = cls(d["columns"], d["weights"])
        self._check()
        self.magnitudes_ = tuple(dict.fromkeys(self._mags))
        return self._set_range(d["data_min"], d["data_max"])
