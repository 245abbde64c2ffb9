"""Analyses of the demonstrations themselves (notebooks 01, 02, 06): dataset statistics, the task schematic, the
spread between demonstrators, the sensor axes, the contact crop, the filter, the press and its timing.

Every function takes package objects (demonstrations, configurations) and returns plain numbers, dicts or
DataFrames, so that the notebooks only call, plot and explain.  Time is the normalised time ``tau``; units are the
data's (mm, mm/s, N, N·m).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import fields

import numpy as np
import pandas as pd

from ..core.errors import ForceLfDError
from ..data.types import MAGNITUDES, Demonstration, RigidTransform
from ..method.pipeline import ForceLfD, PipelineConfig
from ..method.preprocessing import PreprocessConfig, preprocess

__all__ = [
    "axis_spread",
    "closest_length_index",
    "contact_crop_table",
    "crossing_times",
    "dataset_statistics",
    "feature_columns",
    "filter_effect",
    "fraction_in_window",
    "path_deviation",
    "path_direction",
    "peak_times",
    "platform_schematic",
    "position_extent_mm",
    "sensor_frame_report",
]


def _stats(values: Sequence[float]) -> dict[str, float]:
    v = np.asarray(values, dtype=float)
    return {"min": float(v.min()), "mean": float(v.mean()), "max": float(v.max())}

def dataset_statistics(
    demos: Sequence[Demonstration],
    config: PipelineConfig | None = None,
    *,
    preprocessed: Sequence[Demonstration] | None = None,
) -> dict:
    """Statistics of a dataset, to set beside the paper's (§2.1, §3).

    Parameters
    ----------
    demos : sequence of Demonstration
        The raw demonstrations, as loaded.
    config : PipelineConfig, optional
        Preprocessing and simplification configuration for the key-point counts (default: 12-D, tolerance
        0.005, the paper's §3.4 configuration).  The scaler is fitted on all trials (as when the paper selects
        its test trial).
    preprocessed : sequence of Demonstration, optional
        The same demonstrations already preprocessed with ``config.preprocess`` (saves recomputing them).

    Returns
    -------
    dict
        ``n_trials``, ``n_users``; ``raw_samples``, ``contact_samples``, ``keypoints``, ``duration_s`` (contact
        segment) each a dict ``min / mean / max``; ``sampling_rate_hz`` (median of the inverse sample
        intervals); ``force_range_n`` and ``torque_range_nm``: per axis ``[min, max]`` of the filtered contact
        segments; ``keypoints_per_trial`` (list of int, trial order).
    """
    demos = list(demos)
    if not demos:
        raise ForceLfDError("dataset_statistics: no demonstrations")
    cfg = config or PipelineConfig(tolerance=0.005)
    pre = list(preprocessed) if preprocessed is not None else [preprocess(d, cfg.preprocess) for d in demos]
    if len(pre) != len(demos):
        raise ForceLfDError("dataset_statistics: preprocessed must hold one demonstration per raw one")
    model = ForceLfD(cfg).fit(pre)
    rates = np.concatenate([1.0 / np.diff(d.t) for d in demos if d.n_samples > 1])
    out: dict = {
        "n_trials": len(demos),
        "n_users": len({str(d.user) for d in demos}),
        "raw_samples": _stats([d.n_samples for d in demos]),
        "contact_samples": _stats([d.n_samples for d in pre]),
        "keypoints": _stats(model.keypoint_counts_),
        "keypoints_per_trial": [int(k) for k in model.keypoint_counts_],
        "duration_s": _stats([d.duration for d in pre]),
        "sampling_rate_hz": float(np.median(rates)),
    }
    for mag, key in (("force", "force_range_n"), ("torque", "torque_range_nm")):
        if all(d.axes(mag) for d in pre):
            vals = np.vstack([d.get(mag) for d in pre])
            out[key] = {c: [float(vals[:, j].min()), float(vals[:, j].max())] for j, c in enumerate(MAGNITUDES[mag])}
    return out

def closest_length_index(demos: Sequence[Demonstration], target: float) -> int:
    """Index of the demonstration whose number of samples is closest to ``target`` (the first on ties)."""
    n = np.array([d.n_samples for d in demos], dtype=float)
    if n.size == 0:
        raise ForceLfDError("closest_length_index: no demonstrations")
    return int(np.argmin(np.abs(n - float(target))))

def _simulation_config(config: Mapping | None):
    from ..data.simulate import SimulationConfig

    if config is None:
        return SimulationConfig()
    if isinstance(config, SimulationConfig):
        return config
    known = {f.name for f in fields(SimulationConfig)}
    return SimulationConfig.from_dict({k: v for k, v in dict(config).items() if k in known})

def platform_schematic(config: Mapping | None = None, n_points: int = 400) -> dict:
    """The simulated task's geometry (paper Fig. 2b) in the platform frame, from the simulator's constants.

    Parameters
    ----------
    config : mapping or SimulationConfig, optional
        The simulator's constants, e.g. ``metadata.extra["simulation"]["config"]`` of a simulated dataset
        (keys the current simulator does not know are ignored); default
        :class:`~forcelfd.data.simulate.SimulationConfig`.
    n_points : int
        Points of the sampled centre line.

    Returns
    -------
    dict
        ``path``: DataFrame ``s_mm, x, y, z`` [mm], the path's centre line on the surfaces (platform frame);
        ``landmarks``: DataFrame ``name, s_mm, x, y, z`` (Point 1, foot of the ascent, top edge, X, top edge,
        foot of the descent, Point 2); ``direction`` (3,) unit path direction in plan; ``lateral`` (3,) unit
        horizontal direction to the left of travel; ``sensor_origin_mm`` (3,); ``sensor_axes`` (3, 3) whose
        columns are the sensor x, y, z axes in the platform frame; ``length_mm`` and ``height_mm``.
    """
    from ..data.simulate import PlatformGeometry, platform_frames

    cfg = _simulation_config(config)
    geo = PlatformGeometry(cfg)
    _, s2p = platform_frames(cfg, geo)
    s = np.linspace(0.0, geo.length, int(n_points))
    p, _, _ = geo.surface(s, np.zeros_like(s))
    path = pd.DataFrame({"s_mm": s, "x": p[:, 0], "y": p[:, 1], "z": p[:, 2]})
    names = ["Point 1", "ascent foot", "top edge", "X (press)", "top edge", "descent foot", "Point 2"]
    q, _, _ = geo.surface(geo.s_corners, np.zeros(geo.s_corners.size))
    marks = pd.DataFrame({"name": names, "s_mm": geo.s_corners, "x": q[:, 0], "y": q[:, 1], "z": q[:, 2]})
    return {
        "path": path,
        "landmarks": marks,
        "direction": np.asarray(geo.d, dtype=float),
        "lateral": np.asarray(geo.lat, dtype=float),
        "sensor_origin_mm": np.asarray(s2p.translation_mm, dtype=float),
        "sensor_axes": np.asarray(s2p.rotation, dtype=float),
        "length_mm": float(geo.length),
        "height_mm": float(cfg.obstacle_height_mm),
    }

def path_direction(demos: Sequence[Demonstration]) -> np.ndarray:
    """Mean direction of travel in the platform plane, shape (3,) (unit, z = 0), from preprocessed demonstrations.

    Each trial contributes the unit plan vector from its first to its last position.
    """
    vecs = []
    for d in demos:
        p = d.get("position")
        v = np.array([p[-1, 0] - p[0, 0], p[-1, 1] - p[0, 1], 0.0])
        nv = np.linalg.norm(v)
        if nv > 0:
            vecs.append(v / nv)
    if not vecs:
        raise ForceLfDError("path_direction: no demonstration moves in the platform plane")
    m = np.mean(vecs, axis=0)
    return m / np.linalg.norm(m)

def path_deviation(demos: Sequence[Demonstration], schematic: Mapping) -> pd.DataFrame:
    """How far each preprocessed demonstration strays from the drawn path of :func:`platform_schematic`.

    Parameters
    ----------
    demos : sequence of Demonstration
        Preprocessed demonstrations (platform frame).
    schematic : mapping
        :func:`platform_schematic`'s output.

    Returns
    -------
    DataFrame
        One row per trial: ``max_lateral_mm`` and ``mean_lateral_mm`` (largest and mean absolute horizontal
        distance across the path line), ``max_height_mm`` (highest z), ``start_along_mm`` and ``end_along_mm``
        (first and last position projected on the path direction, from Point 1) [mm].
    """
    p1 = schematic["landmarks"][["x", "y", "z"]].to_numpy()[0]
    d = np.asarray(schematic["direction"], dtype=float)
    lat = np.asarray(schematic["lateral"], dtype=float)
    rows = []
    for demo in demos:
        rel = demo.get("position") - p1
        off = rel @ lat
        along = rel @ d
        rows.append({"trial": demo.name, "max_lateral_mm": float(np.abs(off).max()),
                     "mean_lateral_mm": float(np.abs(off).mean()), "max_height_mm": float(rel[:, 2].max()),
                     "start_along_mm": float(along[0]), "end_along_mm": float(along[-1])})
    return pd.DataFrame(rows)

def _angle_deg(u: np.ndarray, v: np.ndarray) -> float:
    c = float(np.dot(u, v) / (np.linalg.norm(u) * np.linalg.norm(v)))
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))

def sensor_frame_report(
    sensor_to_platform: RigidTransform, direction: np.ndarray, normal: Sequence[float] = (0.0, 0.0, 1.0)
) -> pd.DataFrame:
    """How the force/torque sensor's axes sit relative to the platform (paper §3.2, Fig. 2c).

    Parameters
    ----------
    sensor_to_platform : RigidTransform
        The calibration transform (its rotation's columns are the sensor axes in the platform frame).
    direction : ndarray, shape (3,)
        Direction of travel in the platform frame (e.g. :func:`path_direction`).
    normal : sequence of float, shape (3,)
        The platform's surface normal in the platform frame (z up).

    Returns
    -------
    DataFrame
        One row per sensor axis ``x_s, y_s, z_s``: its platform components ``px, py, pz``, the angle to the
        platform normal and the angle to the direction of travel [deg].  An axis parallel to the surface is
        at 90° from the normal.
    """
    R = np.asarray(sensor_to_platform.rotation, dtype=float)
    n = np.asarray(normal, dtype=float)
    d = np.asarray(direction, dtype=float)
    rows = []
    for j, name in enumerate(("x_s", "y_s", "z_s")):
        a = R[:, j]
        rows.append({"axis": name, "px": a[0], "py": a[1], "pz": a[2],
                     "angle_to_normal_deg": _angle_deg(a, n), "angle_to_path_deg": _angle_deg(a, d)})
    return pd.DataFrame(rows)


# ------------------------------------------------------------------------------------------- §2.2 cropping

def contact_crop_table(
    demos: Sequence[Demonstration],
    config: PreprocessConfig | None = None,
    ground_truth: Mapping[str, Mapping] | None = None,
) -> pd.DataFrame:
    """The contact segment that preprocessing finds in each raw demonstration, beside the ground truth.

    Parameters
    ----------
    demos : sequence of Demonstration
        Raw demonstrations (with force).
    config : PreprocessConfig, optional
        Filter window and hysteresis thresholds.
    ground_truth : mapping, optional
        Per trial name, a mapping with ``contact_start`` and ``contact_stop`` (sample indices, stop exclusive),
        e.g. :func:`forcelfd.data.simulate.load_ground_truth`.

    Returns
    -------
    DataFrame
        ``trial, raw_samples, start, stop, contact_samples, duration_s`` and, with ground truth,
        ``true_start, true_stop, start_error, stop_error`` (samples; positive = later than the truth).
    """
    cfg = config or PreprocessConfig()
    rows = []
    for d in demos:
        pre = preprocess(d, cfg)
        start, stop = int(pre.meta["contact_start"]), int(pre.meta["contact_stop"])
        row = {"trial": d.name, "raw_samples": d.n_samples, "start": start, "stop": stop,
               "contact_samples": stop - start, "duration_s": pre.duration}
        gt = (ground_truth or {}).get(d.name)
        if gt is not None:
            row.update({"true_start": int(gt["contact_start"]), "true_stop": int(gt["contact_stop"]),
                        "start_error": start - int(gt["contact_start"]),
                        "stop_error": stop - int(gt["contact_stop"])})
        rows.append(row)
    return pd.DataFrame(rows)

def filter_effect(raw: np.ndarray, filtered: np.ndarray, columns: Sequence[str]) -> pd.DataFrame:
    """What a smoothing filter removed from signals, per column.

    Parameters
    ----------
    raw, filtered : ndarray, shape (n_samples, n_columns)
        The signal before and after filtering (same units, e.g. N).
    columns : sequence of str
        Column names.

    Returns
    -------
    DataFrame
        One row per column: ``removed_rms`` (RMS of raw - filtered), ``roughness_raw`` and
        ``roughness_filtered`` (standard deviation of the sample-to-sample differences, a high-frequency
        measure) in the signal's units, and ``roughness_ratio`` (filtered / raw; < 1 = smoother).
    """
    r = np.asarray(raw, dtype=float)
    f = np.asarray(filtered, dtype=float)
    if r.shape != f.shape or r.ndim != 2 or r.shape[1] != len(columns) or r.shape[0] < 3:
        raise ForceLfDError("filter_effect: raw and filtered must have the same shape (n >= 3, len(columns))")
    rough_r = np.std(np.diff(r, axis=0), axis=0)
    rough_f = np.std(np.diff(f, axis=0), axis=0)
    return pd.DataFrame({
        "column": list(columns),
        "removed_rms": np.sqrt(np.mean((r - f) ** 2, axis=0)),
        "roughness_raw": rough_r,
        "roughness_filtered": rough_f,
        "roughness_ratio": np.where(rough_r > 0, rough_f / np.where(rough_r > 0, rough_r, 1.0), 1.0),
    })

def crossing_times(demos: Sequence[Demonstration], column: str, level: float) -> pd.DataFrame:
    """When each demonstration's ``column`` first rises above ``level``, in seconds and in normalised time.

    Parameters
    ----------
    demos : sequence of Demonstration
        Preprocessed (cropped) demonstrations.
    column : str
        E.g. ``"z"`` (height [mm]).
    level : float
        Threshold in the column's unit.

    Returns
    -------
    DataFrame
        ``trial, duration_s, t_s`` (seconds from the segment's first sample) and ``tau`` (normalised time) of
        the first sample above ``level`` (linearly interpolated between samples); NaN when never above.
    """
    rows = []
    for d in demos:
        v = d.get(column)[:, 0]
        above = np.flatnonzero(v > level)
        t_rel = d.t - d.t[0]
        if above.size == 0:
            t_x = float("nan")
        elif above[0] == 0:
            t_x = 0.0
        else:
            k = int(above[0])
            frac = (level - v[k - 1]) / (v[k] - v[k - 1])
            t_x = float(t_rel[k - 1] + frac * (t_rel[k] - t_rel[k - 1]))
        rows.append({"trial": d.name, "duration_s": d.duration, "t_s": t_x,
                     "tau": t_x / d.duration if d.duration > 0 else float("nan")})
    return pd.DataFrame(rows)


# ------------------------------------------------------------------------------------------- §2.3 key points

_UNITS = {"position": "mm", "velocity": "mm/s", "force": "N", "torque": "N·m"}


# ----------------------------------------------------------------------------------------------- helpers

def feature_columns(obj: Demonstration | pd.DataFrame, magnitude_or_columns: str | Sequence[str]) -> list[str]:
    """The columns of a magnitude present in ``obj`` (or the given columns, checked)."""
    have = list(obj.columns)
    if isinstance(magnitude_or_columns, str) and magnitude_or_columns in MAGNITUDES:
        cols = [c for c in MAGNITUDES[magnitude_or_columns] if c in have]
        if not cols:
            raise ForceLfDError(f"no {magnitude_or_columns} columns in the data")
        return cols
    cols = [magnitude_or_columns] if isinstance(magnitude_or_columns, str) else list(magnitude_or_columns)
    missing = [c for c in cols if c not in have]
    if missing:
        raise ForceLfDError(f"missing column(s) {', '.join(missing)}")
    return cols

def _tau_values(obj: Demonstration | pd.DataFrame, columns: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """``(tau, values)`` of a demonstration or a generated DataFrame; shapes (n,) and (n, len(columns))."""
    if isinstance(obj, Demonstration):
        return obj.tau, obj.get(list(columns))
    if isinstance(obj, pd.DataFrame):
        if "tau" not in obj.columns:
            raise ForceLfDError("a trajectory DataFrame needs a 'tau' column (normalised time)")
        return obj["tau"].to_numpy(dtype=float), obj[list(columns)].to_numpy(dtype=float)
    raise ForceLfDError(f"expected a Demonstration or a DataFrame, got {type(obj).__name__}")

def _name(obj: Demonstration | pd.DataFrame, i: int) -> str:
    return obj.name if isinstance(obj, Demonstration) and obj.name else str(i)


# ------------------------------------------------------------------------------------------- §3.2 press

def peak_times(
    trajectories: Iterable[Demonstration | pd.DataFrame], magnitude: str | Sequence[str] = "force"
) -> pd.DataFrame:
    """Where each trajectory's interaction peaks: the sample of largest vector norm of ``magnitude``.

    Parameters
    ----------
    trajectories : iterable of Demonstration or DataFrame
        Preprocessed demonstrations and/or generated trajectories (with a ``tau`` column).
    magnitude : str or sequence of str
        A magnitude (``"force"``: the norm ``|F|`` over its axes) or explicit columns (``["fx", "fy"]``).

    Returns
    -------
    DataFrame
        One row per trajectory: ``trial``, ``n_samples``, ``peak_index`` (row of the peak), ``peak_tau``
        (its normalised time, 0-1) and ``peak_value`` (the norm there, in the magnitude's unit).
    """
    rows = []
    for i, obj in enumerate(trajectories):
        cols = feature_columns(obj, magnitude)
        tau, vals = _tau_values(obj, cols)
        if tau.size == 0:
            raise ForceLfDError(f"{_name(obj, i)}: empty trajectory")
        norm = np.linalg.norm(vals, axis=1)
        k = int(np.argmax(norm))
        rows.append({"trial": _name(obj, i), "n_samples": int(tau.size), "peak_index": k,
                     "peak_tau": float(tau[k]), "peak_value": float(norm[k])})
    if not rows:
        raise ForceLfDError("no trajectories given")
    return pd.DataFrame(rows)

def fraction_in_window(tau: np.ndarray | Sequence[float], window: Sequence[float] = (1 / 3, 2 / 3)) -> float:
    """Fraction of the normalised times ``tau`` (shape (n,)) inside the closed ``window = (lo, hi)``."""
    tau = np.asarray(tau, dtype=float)
    lo, hi = (float(v) for v in window)
    if tau.size == 0:
        raise ForceLfDError("no times given")
    if not lo <= hi:
        raise ForceLfDError(f"window must be (lo, hi) with lo <= hi, got {tuple(window)}")
    return float(np.mean((tau >= lo) & (tau <= hi)))

def axis_spread(demos: Sequence[Demonstration], magnitude: str) -> pd.DataFrame:
    """How much each axis of a magnitude varies, over all the demonstrations.

    Returns
    -------
    DataFrame
        Indexed by axis column (e.g. ``fx, fy, fz``), with ``pooled_std`` (standard deviation over every sample
        of every trial), ``within_trial_std`` (mean over trials of each trial's standard deviation),
        ``within_trial_range`` (mean over trials of max - min) and ``unit``.  Values in the magnitude's unit.
    """
    if magnitude not in MAGNITUDES:
        raise ForceLfDError(f"unknown magnitude {magnitude!r}: expected one of {', '.join(MAGNITUDES)}")
    demos = list(demos)
    if not demos:
        raise ForceLfDError("no demonstrations given")
    cols = feature_columns(demos[0], magnitude)
    per = [d.get(cols) for d in demos]
    pooled = np.vstack(per)
    return pd.DataFrame(
        {
            "pooled_std": pooled.std(axis=0),
            "within_trial_std": np.mean([p.std(axis=0) for p in per], axis=0),
            "within_trial_range": np.mean([np.ptp(p, axis=0) for p in per], axis=0),
            "unit": _UNITS[magnitude],
        },
        index=pd.Index(cols, name="axis"),
    )


# ------------------------------------------------------------------------------- §3.4 key-point density

def position_extent_mm(demo: Demonstration) -> float:
    """Diagonal of a demonstration's position bounding box [mm] (a scale for judging a position RMSE)."""
    p = demo.get("position")
    return float(np.linalg.norm(np.ptp(p, axis=0)))
