"""What every robot's playback reads of a reference: its columns, checked (private to forcelfd.playback)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..core.errors import ForceLfDError

#: A reference sample is in contact when its force magnitude exceeds this [N] (the preprocessing's contact_on).
CONTACT_ON_N = 1.0
#: An achieved sample is in contact when the tip touches with at least this normal force [N].
TOUCH_N = 0.05
#: Gravity [m/s^2].
G = 9.81


NEED = ["t", "x", "y", "z", "fx", "fy", "fz"]


def require_columns(frame: pd.DataFrame) -> None:
    """Refuse a reference without the columns playback needs (naming them)."""
    missing = [c for c in NEED if c not in frame.columns]
    if missing:
        raise ForceLfDError(f"playback: the reference lacks column(s) {', '.join(missing)} (it needs t [s], the "
                            "contact point x, y, z [mm] and the force fx, fy, fz [N])")


def columns_of(reference: pd.DataFrame) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(t - t[0] [s], positions (n, 3) [mm], forces (n, 3) [N])`` of a reference, checked."""
    require_columns(reference)
    t = reference["t"].to_numpy(float)
    p = reference[["x", "y", "z"]].to_numpy(float)
    f = reference[["fx", "fy", "fz"]].to_numpy(float)
    if len(t) < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise ForceLfDError("playback: the reference's t must be at least 2 finite, increasing times [s]")
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(f))):
        raise ForceLfDError("playback: the reference's positions and forces must be finite")
    return t - t[0], p, f
