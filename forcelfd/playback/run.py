"""Execute a reference on the simulated stylus and measure what it achieves.

:func:`play` takes a reference in the project's format — ``t`` [s], the contact point ``x, y, z`` [mm] and the
force the tool exerts on the platform ``fx, fy, fz`` [N], both in the platform frame — and follows it with the
stylus of :mod:`forcelfd.playback.scene`: the stylus first holds the reference's first state for
``settle_s`` (0.2 s); then the impedance's target is the tip centre over the reference point (the point plus
the tip radius along the surface normal), the reference force is fed forward, and the tip's weight is
compensated.  The achieved run comes back in the same format, at the reference's own times, so the
demonstration's metrics apply to it; :func:`scores` compares it with the reference.
"""

from __future__ import annotations

import time
from collections.abc import Mapping

import numpy as np
import pandas as pd

from ..core.errors import ForceLfDError
from .scene import SceneConfig, scene_xml, surface_normal

__all__ = ["CONTACT_ON_N", "play", "reference_from", "scores"]

#: A reference sample is in contact when its force magnitude exceeds this [N] (the preprocessing's contact_on).
CONTACT_ON_N = 1.0
#: An achieved sample is in contact when the tip touches with at least this normal force [N].
TOUCH_N = 0.05
_G = 9.81


_NEED = ["t", "x", "y", "z", "fx", "fy", "fz"]


def _require_columns(frame: pd.DataFrame) -> None:
    missing = [c for c in _NEED if c not in frame.columns]
    if missing:
        raise ForceLfDError(f"playback: the reference lacks column(s) {', '.join(missing)} (it needs t [s], the "
                            "contact point x, y, z [mm] and the force fx, fy, fz [N])")


def _columns(reference: pd.DataFrame) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    _require_columns(reference)
    t = reference["t"].to_numpy(float)
    p = reference[["x", "y", "z"]].to_numpy(float)
    f = reference[["fx", "fy", "fz"]].to_numpy(float)
    if len(t) < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise ForceLfDError("playback: the reference's t must be at least 2 finite, increasing times [s]")
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(f))):
        raise ForceLfDError("playback: the reference's positions and forces must be finite")
    return t - t[0], p, f


def reference_from(frame: pd.DataFrame, sensor_to_platform=None) -> pd.DataFrame:
    """A playback reference from a demonstration-format frame (a preprocessed demonstration's ``t``, position
    and force columns, or what ``forcelfd generate`` writes): positions as they are (platform frame), force
    rotated from the sensor frame to the platform frame with ``sensor_to_platform`` (a
    :class:`forcelfd.data.types.RigidTransform`; None: the force is in the platform frame already).

    The simulator's sensor measures the force the tool exerts on the platform, which is what the stylus feeds
    forward."""
    _require_columns(frame)
    out = frame[_NEED].astype(float).reset_index(drop=True)
    if sensor_to_platform is not None:
        rot = np.asarray(getattr(sensor_to_platform, "rotation", sensor_to_platform), dtype=float)
        if rot.shape != (3, 3):
            raise ForceLfDError(f"playback: sensor_to_platform must be a 3x3 rotation, got shape {rot.shape}")
        out[["fx", "fy", "fz"]] = out[["fx", "fy", "fz"]].to_numpy() @ rot.T
    return out


def play(reference: pd.DataFrame, config: SceneConfig | None = None) -> pd.DataFrame:
    """Follow ``reference`` with the stylus; the achieved run at the reference's times.

    Parameters
    ----------
    reference : DataFrame
        ``t`` [s], ``x, y, z`` [mm] (contact point) and ``fx, fy, fz`` [N] (force of the tool on the platform),
        platform frame.
    config : SceneConfig, optional

    Returns
    -------
    DataFrame
        ``t``, the achieved contact point ``x, y, z`` [mm] (tip centre minus the radius along the surface
        normal), the contact force of the tool on the platform ``fx, fy, fz`` [N], ``normal_n`` (its component
        into the surface, >= 0) and ``contact`` (bool).  ``attrs["seconds"]`` is the wall-clock time and
        ``attrs["steps"]`` the physics steps.
    """
    import mujoco

    c = config or SceneConfig()
    t, p, f = _columns(reference)
    normal = surface_normal(p[:, :2], c.obstacle)
    centre = p + c.tip_radius_mm * normal  # [mm]
    start = centre[0]
    model = mujoco.MjModel.from_xml_string(scene_xml(c, start))
    data = mujoco.MjData(model)
    dt = model.opt.timestep
    settle = int(round(c.settle_s / dt))  # steps holding the first state before the reference's clock starts
    steps = settle + int(np.ceil(t[-1] / dt)) + 1
    ts = np.maximum(np.arange(steps) - settle, 0) * dt
    target = np.column_stack([np.interp(ts, t, centre[:, j]) for j in range(3)]) - start  # joint coordinates [mm]
    ff = np.column_stack([np.interp(ts, t, f[:, j]) for j in range(3)])
    ff[:, 2] += c.tip_mass_kg * _G  # weight compensation
    ctrl = np.hstack([target / 1000.0, ff])
    tip = model.geom("tip").id
    # the achieved run is sampled at the reference's times: the step nearest to each
    record_at = np.minimum(settle + np.round(t / dt).astype(int), steps - 1)
    rec = np.zeros((len(t), 7))
    force6 = np.zeros(6)
    j = 0
    w0 = time.perf_counter()
    for k in range(steps):
        data.ctrl[:] = ctrl[k]
        mujoco.mj_step(model, data)
        while j < len(t) and record_at[j] == k:
            total = np.zeros(3)
            for i in range(data.ncon):
                con = data.contact[i]
                if tip not in (con.geom1, con.geom2):
                    continue
                mujoco.mj_contactForce(model, data, i, force6)
                world = con.frame.reshape(3, 3).T @ force6[:3]  # the force on geom2, in world coordinates
                total += world if con.geom2 == tip else -world  # the force of the surface on the tip
            rec[j, :3] = data.qpos[:3] * 1000.0 + start
            rec[j, 3:6] = -total  # the tool's force on the platform
            j += 1
    seconds = time.perf_counter() - w0
    n_now = surface_normal(rec[:, :2], c.obstacle)
    point = rec[:, :3] - c.tip_radius_mm * n_now
    normal_n = np.maximum(-(rec[:, 3:6] * n_now).sum(axis=1), 0.0)
    out = pd.DataFrame({"t": t, "x": point[:, 0], "y": point[:, 1], "z": point[:, 2],
                        "fx": rec[:, 3], "fy": rec[:, 4], "fz": rec[:, 5], "normal_n": normal_n,
                        "contact": normal_n > TOUCH_N})
    out.attrs.update(seconds=seconds, steps=steps)
    return out


def scores(achieved: pd.DataFrame, reference: pd.DataFrame, config: SceneConfig | None = None
           ) -> Mapping[str, float]:
    """What an executed run achieved against its reference (both at the same times, as :func:`play` returns).

    Returns
    -------
    dict
        ``contact_kept_pct`` (of the reference's contact samples, |F| > :data:`CONTACT_ON_N`, the share in
        contact), ``normal_force_rmse_n`` (achieved normal force against the reference's component into the
        surface, over the reference's contact samples), ``press_peak_err_n`` (achieved minus demonstrated peak
        normal force), ``tracking_rmse_mm`` (Euclidean distance between the achieved and the reference contact
        points, RMS over all samples) and ``n_contact_samples``.
    """
    c = config or SceneConfig()
    _, p, f = _columns(reference)
    if len(achieved) != len(p):
        raise ForceLfDError(f"scores: the achieved run has {len(achieved)} samples, the reference {len(p)}")
    n = surface_normal(p[:, :2], c.obstacle)
    ref_normal = -(f * n).sum(axis=1)
    on = np.linalg.norm(f, axis=1) > CONTACT_ON_N
    got = achieved["normal_n"].to_numpy(float)
    track = np.linalg.norm(achieved[["x", "y", "z"]].to_numpy(float) - p, axis=1)
    return {
        "contact_kept_pct": float(100.0 * achieved["contact"].to_numpy(bool)[on].mean()) if on.any() else np.nan,
        "normal_force_rmse_n": float(np.sqrt(np.mean((got[on] - ref_normal[on]) ** 2))) if on.any() else np.nan,
        "press_peak_err_n": float(got[on].max() - ref_normal[on].max()) if on.any() else np.nan,
        "tracking_rmse_mm": float(np.sqrt(np.mean(track ** 2))),
        "n_contact_samples": int(on.sum()),
    }
