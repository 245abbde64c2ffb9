"""Small analyses behind the notebooks 01–05: dataset statistics, task schematic, sensor axes, contact crop
check, key points per dimension set and tolerance, codebook size, jumps of a generated trajectory.

Every function takes package objects (demonstrations, configurations, fitted models) and returns plain numbers,
dicts or DataFrames, so that the notebooks only call, plot and explain.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import fields

import numpy as np
import pandas as pd

from .data import MAGNITUDES, Demonstration, RigidTransform
from .errors import ForceLfDError
from .pipeline import ForceLfD, PipelineConfig
from .preprocess import PreprocessConfig, preprocess
from .simplify import max_deviation, simplify

__all__ = [
    "DIMENSION_SETS",
    "closest_length_index",
    "codebook_report",
    "columns_of",
    "contact_crop_table",
    "crossing_times",
    "dataset_statistics",
    "filter_effect",
    "keypoint_table",
    "path_deviation",
    "path_direction",
    "path_jumps",
    "platform_schematic",
    "reduction_pct",
    "sensor_frame_report",
]

#: The four dimension sets of the paper's Fig. 3b, in order: label -> magnitudes.
DIMENSION_SETS: dict[str, tuple[str, ...]] = {
    "position (3-D)": ("position",),
    "+ velocity (6-D)": ("position", "velocity"),
    "+ force (9-D)": ("position", "velocity", "force"),
    "+ torque (12-D)": ("position", "velocity", "force", "torque"),
}


def columns_of(magnitudes: Sequence[str]) -> tuple[str, ...]:
    """The columns of some magnitudes, in canonical order: ``("position", "force")`` -> ``("x", ..., "fz")``."""
    if isinstance(magnitudes, str):
        magnitudes = (magnitudes,)
    bad = [m for m in magnitudes if m not in MAGNITUDES]
    if bad:
        raise ForceLfDError(f"unknown magnitude(s) {bad!r}; expected some of {', '.join(MAGNITUDES)}")
    return tuple(c for m in MAGNITUDES if m in magnitudes for c in MAGNITUDES[m])


# ------------------------------------------------------------------------------------------- §2.1 dataset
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
    from .simulate import SimulationConfig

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
        (keys the current simulator does not know are ignored); default :class:`~forcelfd.simulate.SimulationConfig`.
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
    from .simulate import _frames, _Geometry

    cfg = _simulation_config(config)
    geo = _Geometry(cfg)
    _, s2p = _frames(cfg, geo)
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
        e.g. :func:`forcelfd.simulate.load_ground_truth`.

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
def keypoint_table(
    points_by_set: Mapping[str, np.ndarray],
    tolerances: Sequence[float],
    method: str = "douglas-peucker",
) -> pd.DataFrame:
    """Key points kept by a simplifier for several dimension sets of one trajectory and several tolerances.

    Parameters
    ----------
    points_by_set : mapping of str to ndarray, shape (n_points, n_dims)
        Label -> the trajectory in those dimensions (normalised units), all with the same ``n_points``.
    tolerances : sequence of float
        Simplification tolerances (normalised units; an area for Visvalingam–Whyatt).
    method : str
        ``"douglas-peucker"`` or ``"visvalingam-whyatt"`` (see :func:`forcelfd.simplify.simplify`).

    Returns
    -------
    DataFrame
        One row per (set, tolerance): ``dimensions, n_dims, tolerance, n_points, n_kept, first_last_kept,
        max_deviation`` (largest distance of a dropped point to its bracketing kept points' line, normalised
        units, :func:`forcelfd.simplify.max_deviation`) and ``kept`` (the kept row indices, a list).
    """
    rows = []
    for label, X in points_by_set.items():
        X = np.asarray(X, dtype=float)
        for tol in tolerances:
            kept = simplify(X, float(tol), method=method)
            rows.append({
                "dimensions": label, "n_dims": int(X.shape[1]), "tolerance": float(tol), "n_points": int(X.shape[0]),
                "n_kept": int(kept.size), "first_last_kept": bool(kept[0] == 0 and kept[-1] == X.shape[0] - 1),
                "max_deviation": max_deviation(X, kept), "kept": kept.tolist(),
            })
    return pd.DataFrame(rows)


# ------------------------------------------------------------------------------------------- §2.4–2.6 model
def codebook_report(model: ForceLfD) -> dict:
    """Size of a fitted model's codebook beside the number of possible combinations (paper §2.4–2.5).

    Returns
    -------
    dict
        ``n_states`` (observed codes), ``n_possible`` (product of the resolutions, an exact int), ``log10_possible``,
        ``fraction_used`` (n_states / n_possible), ``n_training_keypoints``, ``keypoints_per_state`` (mean),
        ``singleton_states`` (states seen once in training), ``n_time_groups``, ``shortest_training_sequence``.
    """
    cb = model.codebook_
    res = [int(g) for g in np.asarray(cb.resolution)]
    n_possible = math.prod(res)
    n_kp = int(np.sum(cb.counts_))
    return {
        "n_states": cb.n_states_,
        "n_possible": n_possible,
        "log10_possible": math.log10(n_possible),
        "fraction_used": cb.n_states_ / n_possible,
        "n_training_keypoints": n_kp,
        "keypoints_per_state": n_kp / cb.n_states_,
        "singleton_states": int(np.sum(cb.counts_ == 1)),
        "n_time_groups": int(model.n_time_groups_),
        "shortest_training_sequence": int(np.min(model.keypoint_counts_)),
    }


# ------------------------------------------------------------------------------------------- §3 results
def path_jumps(points: np.ndarray, factor: float = 3.0) -> dict:
    """Step lengths of a point sequence and how many are "jumps" (longer than ``factor`` × the median step).

    Parameters
    ----------
    points : ndarray, shape (n, k)
        E.g. generated positions [mm], in generation order.
    factor : float
        A step is a jump when longer than ``factor`` times the median step.

    Returns
    -------
    dict
        ``median_step``, ``max_step`` (units of ``points``), ``n_jumps``, ``n_steps``, ``n_zero_steps``
        (consecutive identical points, e.g. the same state decoded twice).
    """
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[0] < 2:
        raise ForceLfDError("path_jumps: need an array of shape (n >= 2, k)")
    steps = np.linalg.norm(np.diff(p, axis=0), axis=1)
    med = float(np.median(steps))
    return {"median_step": med, "max_step": float(steps.max()), "n_jumps": int(np.sum(steps > factor * med)),
            "n_steps": int(steps.size), "n_zero_steps": int(np.sum(steps == 0))}


def reduction_pct(base: float, new: float) -> float:
    """Relative reduction from ``base`` to ``new`` in percent, ``100 (1 - new / base)`` (as the paper reports)."""
    if not base or not np.isfinite(base):
        raise ForceLfDError(f"reduction_pct: base must be a finite non-zero number, got {base!r}")
    return 100.0 * (1.0 - float(new) / float(base))


def reduction_from_pct(baseline, new):
    """Relative reduction from ``baseline`` to ``new`` in percent, ``100 (1 - new / baseline)``.

    The argument order is in the name: *from* the baseline *to* the new value (positive = ``new`` is lower, as
    the paper reports its RMSE reductions).  Scalars give a float; arrays or Series broadcast.
    """
    base = np.asarray(baseline, dtype=float)
    if np.any(~np.isfinite(base)) or np.any(base == 0):
        raise ForceLfDError(f"reduction_from_pct: baseline must be finite and non-zero, got {baseline!r}")
    out = 100.0 * (1.0 - np.asarray(new, dtype=float) / base)
    if isinstance(new, pd.Series):
        return pd.Series(out, index=new.index, name=new.name)
    return float(out) if np.ndim(out) == 0 else out
