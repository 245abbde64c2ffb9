"""Robot-ready output: a dense, time-parameterised reference at the controller rate from decoded key points.

The HMM generates a few dozen key points (one per observation), irregular in time.  A position controller
needs set-points at its own rate.  :func:`dense_trajectory` interpolates every physical column with a
shape-preserving piecewise-cubic Hermite interpolant (PCHIP, :class:`scipy.interpolate.PchipInterpolator`)
over normalised time — it never overshoots between key points (between two key points each interpolated
value stays within their two values), unlike a cubic spline — and derives the velocity from the
interpolated position (its exact derivative with respect to time, in mm/s), so position and velocity
set-points are consistent.  Force and torque set-points are interpolated alongside.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
from scipy.interpolate import PchipInterpolator

from ..core.errors import ForceLfDError
from ..data.types import MAGNITUDES

__all__ = ["MAX_DENSE_SAMPLES", "dense_trajectory"]

#: Most samples a dense reference may have (rate x duration; 10 000 000 is an hour at ~2.8 kHz).  A sanity limit
#: that turns a typo (``--rate 1e9``) into a clear error instead of an allocation of tens of gigabytes.
MAX_DENSE_SAMPLES = 10_000_000

_PHYSICAL = tuple(c for cols in MAGNITUDES.values() for c in cols)
_POSITION = MAGNITUDES["position"]
_VELOCITY = MAGNITUDES["velocity"]


def _positive(name: str, value: object) -> float:
    ok = not isinstance(value, bool) and isinstance(value, int | float | np.integer | np.floating)
    if not ok or not np.isfinite(value) or value <= 0:
        raise ForceLfDError(f"{name} must be a positive finite number, got {value!r}")
    return float(value)


def _infer_duration(generated: pd.DataFrame) -> float:
    if "t" in generated.columns:
        tau = generated["tau"].to_numpy(dtype=float)
        t = generated["t"].to_numpy(dtype=float)
        k = int(np.argmax(tau))
        if tau[k] > 0 and np.isfinite(t[k]) and t[k] > 0:
            return float(t[k] / tau[k])
    raise ForceLfDError(
        "dense_trajectory: give duration_s (the generated frame has no usable 't' column to infer it from; "
        "use the model's train_duration_)"
    )


def dense_trajectory(
    generated: pd.DataFrame,
    rate_hz: float,
    duration_s: float | None = None,
    columns: Sequence[str] | None = None,
) -> pd.DataFrame:
    """Dense reference trajectory at a controller rate from generated key points.

    Parameters
    ----------
    generated : DataFrame
        Key points with a ``tau`` column (normalised time, 0-1) and physical columns (``x y z`` [mm],
        ``vx vy vz`` [mm/s], ``fx fy fz`` [N], ``tx ty tz`` [N·m]), e.g. :meth:`forcelfd.ForceLfD.generate`'s
        output; other columns (``t``, ``symbol``, ``state``) are ignored.  Rows with equal ``tau`` are
        averaged; rows need not be sorted.
    rate_hz : float
        Controller rate [Hz] (> 0); samples are ``1 / rate_hz`` seconds apart.
    duration_s : float, optional
        Duration of the movement [s]; default inferred from ``generated`` (``t / tau``, i.e. the model's mean
        training duration ``train_duration_`` for ForceLfD output).  It is rounded to a whole number of
        control periods (by at most half a period) so that the last sample lands on the last key point.
    columns : sequence of str, optional
        Physical columns to interpolate (default: all present).  Velocity is never interpolated: whenever
        position is output, ``vx, vy[, vz]`` are the time derivative of the interpolated position (replacing
        any decoded velocity); a velocity column named here is derived the same way.

    Returns
    -------
    DataFrame
        Columns ``t`` [s] (``0, 1/rate, ..., duration``), ``tau`` and the physical columns in canonical order
        (position, velocity, force, torque).  ``attrs``: ``rate_hz``, ``duration_s`` (after rounding),
        ``n_keypoints`` (distinct key-point times).  Outside the key points' time range the first/last value
        is held (velocity 0).

    Raises
    ------
    ForceLfDError
        Bad rate or duration, no ``tau`` column, fewer than 2 distinct key-point times, unknown or missing
        columns, or non-finite values.
    """
    if not isinstance(generated, pd.DataFrame):
        raise ForceLfDError(f"dense_trajectory expects a DataFrame of key points, got {type(generated).__name__}")
    rate = _positive("rate_hz", rate_hz)
    if "tau" not in generated.columns:
        raise ForceLfDError("dense_trajectory: the generated frame has no 'tau' (normalised time) column")
    if columns is None:
        cols = [c for c in _PHYSICAL if c in generated.columns]
    else:
        cols = [columns] if isinstance(columns, str) else list(columns)
        unknown = [c for c in cols if c not in _PHYSICAL]
        if unknown:
            raise ForceLfDError(f"dense_trajectory: unknown column(s) {', '.join(unknown)}; "
                                f"expected some of {', '.join(_PHYSICAL)}")
        missing = [c for c in cols if c not in generated.columns and c not in _VELOCITY]
        if missing:
            raise ForceLfDError(f"dense_trajectory: the generated frame lacks column(s) {', '.join(missing)}")
    pos = [c for c in _POSITION if c in cols]
    interp = [c for c in cols if c not in _VELOCITY]
    derive = [v for p, v in zip(_POSITION, _VELOCITY, strict=True) if p in pos]
    asked_vel = [c for c in cols if c in _VELOCITY]
    orphan = [v for v in asked_vel if v not in derive]
    if orphan:
        raise ForceLfDError(f"dense_trajectory: velocity {', '.join(orphan)} needs its position column")
    if not interp:
        raise ForceLfDError("dense_trajectory: no physical columns to interpolate")
    duration = _positive("duration_s", duration_s) if duration_s is not None else _infer_duration(generated)

    frame = generated[["tau", *interp]].astype(float)
    if not np.all(np.isfinite(frame.to_numpy())):
        raise ForceLfDError("dense_trajectory: NaN or inf in the key points")
    frame = frame.groupby("tau", sort=True).mean()  # average rows with repeated tau
    knots = frame.index.to_numpy(dtype=float)
    if knots.size < 2:
        raise ForceLfDError("dense_trajectory: needs key points at 2 or more distinct normalised times")
    pchip = PchipInterpolator(knots, frame.to_numpy(), axis=0, extrapolate=False)

    if duration * rate + 1 > MAX_DENSE_SAMPLES:
        raise ForceLfDError(f"dense_trajectory: rate_hz {rate:g} x duration_s {duration:g} gives "
                            f"{duration * rate:.3g} samples; at most {MAX_DENSE_SAMPLES:,} are allowed")
    n_periods = max(1, int(np.floor(duration * rate + 0.5)))
    t = np.arange(n_periods + 1) / rate
    duration = n_periods / rate
    tau = t / duration
    tau[-1] = 1.0
    tau_c = np.clip(tau, knots[0], knots[-1])
    values = pchip(tau_c)
    out = pd.DataFrame(values, columns=interp)
    if derive:
        inside = (tau >= knots[0]) & (tau <= knots[-1])
        dpos = pchip.derivative()(tau_c)[:, [interp.index(p) for p in pos]] / duration  # d/dt = d/dtau / T
        dpos[~inside] = 0.0
        for j, v in enumerate(derive):
            out[v] = dpos[:, j]
    order = [c for c in _PHYSICAL if c in out.columns]
    out = out[order]
    out.insert(0, "tau", tau)
    out.insert(0, "t", t)
    out.attrs.update({"rate_hz": rate, "duration_s": duration, "n_keypoints": int(knots.size)})
    return out
