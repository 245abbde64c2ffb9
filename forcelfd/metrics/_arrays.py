"""The array check every point metric shares (private to forcelfd.metrics)."""

from __future__ import annotations

import numpy as np

from ..core.errors import ForceLfDError


def _points(a: object, name: str, *, min_points: int = 1) -> np.ndarray:
    """``a`` as a finite float array of shape (n, d), n >= ``min_points``; a 1-D array becomes (n, 1)."""
    try:
        arr = np.asarray(a, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ForceLfDError(f"{name} must be a numeric array of shape (n, d): {exc}") from None
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2:
        raise ForceLfDError(f"{name} must have shape (n, d) (or (n,)), got shape {arr.shape}")
    if arr.shape[0] == 0:
        raise ForceLfDError(f"{name} is empty: no points (shape {arr.shape})")
    if arr.shape[1] == 0:
        raise ForceLfDError(f"{name} has no coordinates (shape {arr.shape})")
    if arr.shape[0] < min_points:
        raise ForceLfDError(f"{name} needs at least {min_points} points, got {arr.shape[0]}")
    bad = ~np.isfinite(arr)
    if bad.any():
        row = int(np.flatnonzero(bad.any(axis=1))[0])
        raise ForceLfDError(f"{name} contains NaN or inf (first at row {row})")
    return arr
