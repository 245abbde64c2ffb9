"""Statistics of paired differences over folds, with standard errors clustered by demonstrator or shape.

Folds are not independent: under leave-one-out the three trials of one user are held out in three folds that
share that user's style, and LASA's seven demonstrations of a shape share the shape.  The standard error of a
mean paired difference then has to treat each cluster (user, shape) as the unit: the cluster-robust (CR1)
estimator ``sqrt(G / (G - 1) * sum_g (sum_{i in g} (d_i - mean))^2) / n`` with ``G`` clusters and ``n`` folds,
which reduces to the usual ``sd / sqrt(n)`` when every fold is its own cluster.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..core.errors import ForceLfDError

__all__ = ["clustered_se", "paired_difference"]


def clustered_se(d: Sequence[float], clusters: Sequence[object]) -> float:
    """Cluster-robust (CR1) standard error of the mean of ``d``, NaN with fewer than 2 clusters.

    Parameters
    ----------
    d : sequence of float, shape (n,)
        The per-fold values (e.g. paired differences [mm]); finite.
    clusters : sequence, shape (n,)
        The cluster of each fold (a user id, a shape name); compared by value.
    """
    d = np.asarray(d, dtype=float)
    labels = np.asarray([str(c) for c in clusters])
    if d.ndim != 1 or labels.shape != d.shape:
        raise ForceLfDError(f"clustered_se: d and clusters must be 1-D of one length, got {d.shape} and {labels.shape}")
    if d.size and not np.all(np.isfinite(d)):
        raise ForceLfDError("clustered_se: d must be finite")
    _, inverse = np.unique(labels, return_inverse=True)
    g = int(inverse.max()) + 1 if d.size else 0
    if g < 2:
        return float("nan")
    sums = np.bincount(inverse, weights=d - d.mean(), minlength=g)
    return float(np.sqrt(g / (g - 1) * np.sum(sums ** 2)) / d.size)


def paired_difference(a: Sequence[float], b: Sequence[float], clusters: Sequence[object]) -> dict[str, float]:
    """The mean of ``a - b`` over folds with its naive and clustered standard errors and the folds ``a`` won.

    Returns
    -------
    dict
        ``diff`` (mean of a - b), ``se`` (sd / sqrt(n), ddof 1), ``se_clustered`` (:func:`clustered_se`),
        ``clusters`` (their number), ``won`` (folds where a < b), ``n``.
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    d = a - b
    n = int(d.size)
    return {"diff": float(d.mean()) if n else float("nan"),
            "se": float(d.std(ddof=1) / np.sqrt(n)) if n > 1 else float("nan"),
            "se_clustered": clustered_se(d, clusters) if n else float("nan"),
            "clusters": int(len(set(map(str, clusters)))), "won": int((d < 0).sum()), "n": n}
