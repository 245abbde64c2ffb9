"""Scores that reward the right route: the geometric obstacle check of a reference and its distance to the
nearest demonstrated route.

A time-paired RMSE rewards resemblance to the average, and the average of two lanes runs between them; these
scores look at the path itself.

* :func:`obstacle_scores` -- how deep a reference's path goes inside the workspace's solids (below the platform
  and obstacle surface, or into the divider between two lanes, :class:`forcelfd.data.workspace.Workspace`), with
  no physics: a path through the obstacle is flagged even when nothing is executed.  A *collision* is a
  penetration deeper than :data:`COLLISION_TOLERANCE_MM`.
* :func:`route_error` -- the symmetric mean closest-point distance between the reference's path and the
  nearest training demonstration's path [mm]: near 0 for a reference that follows one demonstrated route, about
  half the lanes' separation for one that runs between two.

Both take positions in the frame of the preprocessed demonstrations (the platform frame for the simulator's
data) in mm.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..core.errors import ForceLfDError
from ._arrays import _points

__all__ = ["COLLISION_TOLERANCE_MM", "ROUTE_METRICS", "obstacle_scores", "path_distance", "route_error"]

#: Penetration [mm] beyond which a path collides.  The simulated demonstrations themselves reach 1.16 mm inside
#: the surface (the tip's indentation under the press, 0.1 mm/N, and the logger's 0.1 s averaging at the convex
#: top edges; measured on all 120 trials of ``data/raw`` and its scenarios), so 2 mm flags only a path that cuts
#: into the solid.
COLLISION_TOLERANCE_MM = 2.0

#: The keys of this module's scores and their meaning (merged into :data:`forcelfd.metrics.scores.METRICS`).
ROUTE_METRICS: dict[str, str] = {
    "route_error_mm": "route error [mm]: symmetric mean closest-point distance between the generated path and the "
    "nearest training demonstration's path (near 0 on a demonstrated route; ~half the lanes' separation between "
    "two)",
    "penetration_mm": "deepest penetration of the reference path into the workspace's solids [mm] (below the "
    "platform/obstacle surface or inside the divider; simulated data; geometric, no physics)",
    "collision_pct": "collision [% of folds]: 100 when the path penetrates deeper than 2 mm (the demonstrations reach "
    "1.16 mm), else 0; its mean over folds is the percentage of folds whose reference collides",
    "divider_hit_pct": "divider hit [% of folds]: 100 when the path enters the divider between the two lanes, else 0 "
    "(lane scenarios)",
}


def _point_to_polyline(points: np.ndarray, path: np.ndarray, chunk: int = 4096) -> np.ndarray:
    """Distance [mm] of each of ``points`` (n, d) to the polyline ``path`` (m, d): its nearest segment."""
    if len(path) == 1:
        return np.linalg.norm(points - path[0], axis=1)
    a, b = path[:-1], path[1:]
    ab = b - a
    den = np.einsum("ij,ij->i", ab, ab)
    den = np.where(den > 0, den, 1.0)
    out = np.empty(len(points))
    for i in range(0, len(points), chunk):  # bounded memory: chunk x (m - 1) x d
        p = points[i:i + chunk]
        ap = p[:, None, :] - a[None, :, :]
        s = np.clip(np.einsum("ijk,jk->ij", ap, ab) / den, 0.0, 1.0)
        d = ap - s[..., None] * ab[None, :, :]
        out[i:i + chunk] = np.sqrt(np.einsum("ijk,ijk->ij", d, d).min(axis=1))
    return out


def path_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Symmetric mean closest-point distance between two paths (polylines) ``a`` (n, d) and ``b`` (m, d) [mm]:
    the mean of (mean distance of ``a``'s points to ``b``) and (mean distance of ``b``'s points to ``a``)."""
    a, b = _points(a, "a"), _points(b, "b")
    if a.shape[1] != b.shape[1]:
        raise ForceLfDError(f"paths of different dimensions: {a.shape[1]} and {b.shape[1]}")
    return float(0.5 * (_point_to_polyline(a, b).mean() + _point_to_polyline(b, a).mean()))


def route_error(generated: np.ndarray, demonstrations: Sequence[np.ndarray]) -> float:
    """Distance [mm] from a generated path (n, d) to the nearest of the demonstrated paths (each (m_i, d)):
    ``min_i path_distance(generated, demonstrations[i])``."""
    if not len(demonstrations):
        raise ForceLfDError("route_error: no demonstrations to compare with")
    gen = _points(generated, "generated")
    return min(path_distance(gen, d) for d in demonstrations)


def obstacle_scores(path: np.ndarray, workspace) -> dict[str, float]:
    """The geometric obstacle check of a reference path (n, 3) [mm, platform frame] in a ``workspace``.

    Returns
    -------
    dict
        ``penetration_mm`` (deepest point inside a solid, 0 when clear), ``collision_pct`` (100 when deeper than
        :data:`COLLISION_TOLERANCE_MM`, else 0: averaged over folds, the percentage of folds that collide) and,
        with a divider, ``divider_hit_pct`` (100 when any point is inside it, else 0).
    """
    p = _points(path, "path")
    if p.shape[1] != 3:
        raise ForceLfDError(f"obstacle_scores: the path must be 3-D positions (n, 3), got {p.shape}")
    depth = float(workspace.penetration(p).max())
    out = {"penetration_mm": depth, "collision_pct": 100.0 * (depth > COLLISION_TOLERANCE_MM)}
    if workspace.divider_box is not None:
        out["divider_hit_pct"] = 100.0 * workspace.in_divider(p).any()
    return out
