"""Learners that commit to one demonstrated pattern instead of averaging across patterns.

An average of demonstrations that pass an obstacle on the left and on the right runs through the obstacle; a
learner that *commits* returns one demonstrated route.  Two simple baselines of that kind (the audit behind the
benchmark's second pass found that they match or beat every averaging learner on the paper's data):

* :class:`NearestTrajectory` — the training demonstration whose start is nearest to the measured start (the
  medoid without a start);
* :class:`KMeansTrajectory` — k-means over the time-normalised demonstrations, then the mean of the cluster
  whose start is nearest to the measured start (the largest cluster without a start).

Both are :class:`forcelfd.learners.baselines.TimeLearner` subclasses (raw or preprocessed demonstrations, every
magnitude in physical units, ``t = tau * train_duration_``).  Distances are in standardised units (each feature
divided by its standard deviation over the training samples); the start is compared on ``start_features``
(default ``"position"``: what a robot measures reliably at the start; ``"all"`` uses every learned feature).
Given a start, the chosen trajectory is shifted to begin there (:func:`forcelfd.method.learner.blend_start`).
Given an observed prefix (``given="prefix:F"``), they choose by the whole prefix instead: the candidate nearest
to the observed positions over the prefix's times.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..core.errors import ForceLfDError
from ..data.types import MAGNITUDES
from ..method.learner import blend_start
from ..method.preprocessing import PreprocessConfig
from .baselines import ALL_MAGNITUDES, TimeLearner, check_int, interp_columns

__all__ = ["KMeansTrajectory", "NearestTrajectory"]

START_FEATURES = ("position", "all")


class _Committing(TimeLearner):
    """Resampling on a common grid, the start distance and the blend; subclasses choose the trajectory."""

    def __init__(self, magnitudes: Sequence[str] = ALL_MAGNITUDES, n_grid: int = 100,
                 start_features: str = "position", preprocess_config: PreprocessConfig | None = None) -> None:
        super().__init__(magnitudes, preprocess_config)
        self.n_grid = n_grid
        self.start_features = start_features

    def _validate(self) -> None:
        check_int("n_grid", self.n_grid, 2)
        if self.start_features not in START_FEATURES:
            raise ForceLfDError(f"start_features must be one of {', '.join(START_FEATURES)}, "
                                f"got {self.start_features!r}")

    def _resample(self, taus, values) -> np.ndarray:
        """Standardised demonstrations on ``grid_``, shape (n_demos, n_grid, n_features)."""
        self._standardise_fit(np.concatenate(values))
        self.grid_ = np.linspace(0.0, 1.0, int(self.n_grid))
        return np.stack([interp_columns(self.grid_, tau, (X - self.mean_) / self.scale_)
                         for tau, X in zip(taus, values, strict=True)])

    def _start_mask(self) -> np.ndarray:
        if self.start_features == "all":
            return np.ones(len(self.columns_), dtype=bool)
        return np.array([c in MAGNITUDES["position"] for c in self.columns_])

    def _nearest(self, starts: np.ndarray, z0: np.ndarray) -> int:
        """Index of the row of ``starts`` (n, n_features) nearest to ``z0`` on the start features (first on ties)."""
        m = self._start_mask()
        return int(np.argmin(((starts[:, m] - z0[m]) ** 2).sum(axis=1)))

    def _chosen(self, z0: np.ndarray | None) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def _predict(self, tau: np.ndarray) -> np.ndarray:
        return interp_columns(tau, self.grid_, self._chosen(None))

    def _predict_given_start(self, tau: np.ndarray, z0: np.ndarray) -> np.ndarray:
        path = self._chosen(z0)
        return blend_start(tau, interp_columns(tau, self.grid_, path), path[0], z0)

    def _candidates(self) -> np.ndarray:  # pragma: no cover - abstract
        """The trajectories to choose from, standardised on ``grid_``, shape (n, n_grid, n_features)."""
        raise NotImplementedError

    def _complete(self, tau, obs_tau, z_obs, idx):
        """Commit by the whole prefix: the candidate (a training demonstration, or a cluster mean) whose
        observed features over the prefix's times are nearest to the observations (mean squared standardised
        distance), returned at ``tau`` (then shifted to meet the prefix's end)."""
        cand = self._candidates()
        at = np.stack([interp_columns(obs_tau, self.grid_, c[:, idx]) for c in cand])  # (n, k, P)
        best = int(np.argmin(((at - z_obs[None]) ** 2).mean(axis=(1, 2))))
        return interp_columns(tau, self.grid_, cand[best])


class NearestTrajectory(_Committing):
    """The training demonstration nearest to the measured start (standardised, on ``start_features``).

    Without a start it returns the medoid: the demonstration with the smallest mean squared distance to the
    others over the whole movement.  Deterministic; it never averages two routes.

    Parameters
    ----------
    magnitudes : sequence of str
    n_grid : int
        Points of the normalised-time grid the demonstrations are resampled on (default 100).
    start_features : {"position", "all"}
        The features the start distance uses.
    preprocess_config : PreprocessConfig, optional

    Attributes (after fit)
    ----------------------
    paths_ : ndarray, shape (n_demos, n_grid, n_features)
        The standardised demonstrations on ``grid_``.
    medoid_ : int
        Index of the medoid.
    """

    name = "nearest"

    def _fit(self, taus, values) -> None:
        self.paths_ = self._resample(taus, values)
        flat = self.paths_.reshape(len(self.paths_), -1)
        sq = (flat ** 2).sum(axis=1)
        d2 = np.maximum(sq[:, None] + sq[None, :] - 2.0 * flat @ flat.T, 0.0)
        self.medoid_ = int(np.argmin(d2.sum(axis=1)))

    def _candidates(self) -> np.ndarray:
        return self.paths_

    def _chosen(self, z0: np.ndarray | None) -> np.ndarray:
        if z0 is None:
            return self.paths_[self.medoid_]
        return self.paths_[self._nearest(self.paths_[:, 0, :], z0)]


class KMeansTrajectory(_Committing):
    """k-means over the time-normalised demonstrations; the mean of the cluster nearest to the measured start.

    The demonstrations, resampled on ``n_grid`` normalised times and standardised, are clustered as vectors
    (scikit-learn's :class:`~sklearn.cluster.KMeans`, ``n_init`` restarts from ``seed``).  Given a start, the
    cluster whose mean starts nearest to it (on ``start_features``) is chosen; without one, the largest cluster
    (the lowest index on ties).  With ``n_clusters = 1`` it is the time-normalised mean on a fixed grid.

    Parameters
    ----------
    magnitudes : sequence of str
    n_clusters : int
        Clusters (default 2: the audit's choice; at most the number of training demonstrations, fewer are used
        when there are fewer demonstrations).
    n_grid : int
    start_features : {"position", "all"}
    n_init : int
        k-means restarts (default 10).
    seed : int
        The k-means initialisation's random seed.
    preprocess_config : PreprocessConfig, optional

    Attributes (after fit)
    ----------------------
    centers_ : ndarray, shape (n_clusters_, n_grid, n_features)
        The cluster means, standardised.
    labels_ : ndarray, shape (n_demos,)
    sizes_ : ndarray, shape (n_clusters_,)
    """

    name = "kmeans"

    def __init__(self, magnitudes: Sequence[str] = ALL_MAGNITUDES, n_clusters: int = 2, n_grid: int = 100,
                 start_features: str = "position", n_init: int = 10, seed: int = 0,
                 preprocess_config: PreprocessConfig | None = None) -> None:
        super().__init__(magnitudes, n_grid, start_features, preprocess_config)
        self.n_clusters = n_clusters
        self.n_init = n_init
        self.seed = seed

    def _validate(self) -> None:
        super()._validate()
        check_int("n_clusters", self.n_clusters, 1)
        check_int("n_init", self.n_init, 1)
        if isinstance(self.seed, bool) or not isinstance(self.seed, int | np.integer) or not 0 <= self.seed < 2**32:
            raise ForceLfDError(f"seed must be an integer from 0 to 2**32 - 1, got {self.seed!r}")

    def _fit(self, taus, values) -> None:
        from sklearn.cluster import KMeans

        paths = self._resample(taus, values)
        k = min(int(self.n_clusters), len(paths))
        flat = paths.reshape(len(paths), -1)
        km = KMeans(n_clusters=k, n_init=int(self.n_init), random_state=int(self.seed)).fit(flat)
        self.labels_ = km.labels_.astype(int)
        self.sizes_ = np.bincount(self.labels_, minlength=k)
        self.centers_ = np.stack([paths[self.labels_ == j].mean(axis=0) for j in range(k)])

    def _candidates(self) -> np.ndarray:
        return self.centers_

    def _chosen(self, z0: np.ndarray | None) -> np.ndarray:
        if z0 is None:
            return self.centers_[int(np.argmax(self.sizes_))]
        return self.centers_[self._nearest(self.centers_[:, 0, :], z0)]
