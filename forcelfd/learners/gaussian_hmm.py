"""Left-to-right Gaussian HMM and HSMM over ``[tau, features]`` with Gaussian mixture regression (Calinon's LfD).

The continuous HMM family as learning from demonstration uses it today (Calinon, *A tutorial on
task-parameterized movement learning and retrieval*, Intelligent Service Robotics 9, 2016; the pbdlib
library; Rozo, Silvério, Calinon & Caldwell, *Learning controllers for reactive and proactive behaviors in
human-robot collaboration*, Frontiers in Robotics and AI 3, 2016), in contrast to the paper's discrete HMM:

* every state ``k`` emits a full-covariance Gaussian over ``[tau, z]`` — normalised time and the standardised
  features of :class:`forcelfd.learners.baselines.TimeLearner`;
* left-to-right (Bakis) topology: the chain starts in state 1 and moves only ``k -> k`` or ``k -> k + 1``;
* initialisation by cutting normalised time into ``n_states`` equal segments (each state's Gaussian from its
  segment's samples, self-transition ``1 - 1 / (samples per segment)``), then EM (Baum-Welch): the forward-
  backward recursions in log space, vectorised over the demonstrations and the two allowed transitions, so
  a zero transition stays exactly zero;
* reproduction by Gaussian mixture regression (GMR): ``E[z | tau] = sum_k h_k(tau) (mu_z,k + S_zt,k / S_tt,k
  (tau - mu_t,k))``, the activations ``h_k`` from the states' time marginals (:class:`GaussianHMMTrajectory`)
  or from the HSMM forward variable with explicit state durations (:class:`HSMMTrajectory`).

**Start conditioning** (both; ``start_conditioning="regression"``, the default).  An HMM alone carries no
information from the start to the rest of the movement (emissions are independent given the state), so the
model is extended, with the same state posteriors, to the demonstration's start ``s_d`` (its first sample,
standardised, repeated over its samples): the EM posteriors ``gamma_t,k`` give each state the joint Gaussian
of ``[tau, z, s]`` (one more M-step over the augmented vector; the ``[tau, z]`` block is the HMM's own), and
GMR conditions each state on ``[tau, s]``:

``E[z | tau, s, k] = mu_z,k + [S_zt S_zs]_k [[S_tt, S_ts], [S_st, S_ss + ridge I]]_k^-1 [tau - mu_t,k; s - mu_s,k]``

(``start_ridge`` regularises the per-state start covariance, in units of the starts' across-demonstration
variance, as the start regression of :class:`~forcelfd.learners.baselines.MeanTrajectory`).  The activations still
come from time (or durations) only.  Each state thus learns how its part of the movement moves with the
start — a shift of the whole movement, or only of its beginning.  What remains between this conditional
at ``tau = 0`` and the measured start (mostly GMR's boundary bias: state 1's linear trend in ``tau``, fitted
over its whole segment, extrapolated to ``tau = 0``) belongs to state 1, so state 1's conditional mean is
shifted by ``r / h_1(0)``, ``r`` the remainder: the output starts exactly at the start and the correction
fades out with the first state's activation ``h_1(tau)``, instead of over the whole movement (a linear
:func:`~forcelfd.method.learner.blend_start` of that boundary bias made the fit worse even in-sample on data/raw).
``"blend"``: :func:`~forcelfd.method.learner.blend_start` alone.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..core.errors import ForceLfDError
from ..method.learner import check_tau
from ..method.preprocessing import PreprocessConfig
from .baselines import ALL_MAGNITUDES, TimeLearner, check_float, check_int, single_thread

__all__ = ["GaussianHMMTrajectory", "HSMMTrajectory", "fit_left_right_hmm", "hsmm_activations"]

_LOG2PI = np.log(2.0 * np.pi)


def _log_gaussians(X: np.ndarray, means: np.ndarray, covs: np.ndarray) -> np.ndarray:
    """Log densities of every sample under every Gaussian: X (N, D), means (K, D), covs (K, D, D) -> (N, K)."""
    K, D = means.shape
    chol = np.linalg.cholesky(covs)  # (K, D, D)
    inv_t = np.linalg.inv(chol).transpose(0, 2, 1)  # L^-T, (K, D, D)
    # whitened deviations (x - mu_k) L_k^-T of all samples and states in one matrix product, (N, K, D)
    sol = (X @ inv_t.transpose(1, 0, 2).reshape(D, K * D)).reshape(-1, K, D)
    sol -= np.einsum("kd,kde->ke", means, inv_t)[None]
    logdet = 2.0 * np.log(np.diagonal(chol, axis1=1, axis2=2)).sum(axis=1)
    return -0.5 * (np.einsum("nkd,nkd->nk", sol, sol) + logdet[None, :] + D * _LOG2PI)


def _weighted_moments(X: np.ndarray, w: np.ndarray, reg: float,
                      outer: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-state weight sums (K,), means (K, D) and covariances (K, D, D) + ``reg`` I of X (N, D), weights (N, K).

    ``outer``: ``(centre, XX)`` from :func:`_outer_products` of the same X, to reuse across EM iterations.
    """
    N, D = X.shape
    centre, XX = outer if outer is not None else _outer_products(X)
    nk = w.sum(axis=0)
    nk_safe = np.maximum(nk, 1e-12)
    mc = (w.T @ (X - centre)) / nk_safe[:, None]
    covs = (w.T @ XX).reshape(-1, D, D) / nk_safe[:, None, None] - mc[:, :, None] * mc[:, None, :]
    covs = 0.5 * (covs + covs.transpose(0, 2, 1)) + reg * np.eye(D)
    return nk, mc + centre, covs


def _outer_products(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The mean of X (N, D) and the outer products of its centred rows, (N, D * D) (less cancellation)."""
    centre = X.mean(axis=0)
    Xc = X - centre
    return centre, (Xc[:, :, None] * Xc[:, None, :]).reshape(X.shape[0], -1)


#: Floor of an emission density relative to the sample's most likely state (log): keeps the scaled forward
#: recursion from underflowing to 0 (an emission e^-700 times less likely than the best is 0 in any case).
_LOG_FLOOR = -700.0


def _forward_backward(b: np.ndarray, valid: np.ndarray, a_next: np.ndarray):
    """Scaled forward-backward of a left-to-right chain starting in state 0, vectorised over sequences.

    Parameters
    ----------
    b : ndarray, shape (M, Tmax, K)
        Emission densities, each sample's scaled by a constant; 1 beyond a sequence's length (the padding
        then leaves the scaled variables unchanged: ``c = 1``, ``beta = 1``).
    valid : ndarray of bool, shape (M, Tmax)
        The samples inside each sequence (a prefix of each row).
    a_next : ndarray, shape (K,)
        ``transmat[k, k + 1]`` (``a_next[-1] = 0``); ``transmat[k, k] = 1 - a_next[k]``.

    Returns
    -------
    alpha, beta : ndarray, shape (M, Tmax, K)
        Scaled variables: ``gamma = alpha * beta``.
    c : ndarray, shape (M, Tmax)
        Scaling factors (1 in the padding): a sequence's log-likelihood (of the scaled emissions) is
        ``sum_t log c_t``.
    """
    M, Tmax, K = b.shape
    A = np.diag(1.0 - a_next) + np.diag(a_next[:-1], 1)
    alpha = np.empty((M, Tmax, K))
    c = np.empty((M, Tmax, 1))
    a = np.zeros((M, K))
    a[:, 0] = b[:, 0, 0]
    c[:, 0, 0] = a[:, 0]
    alpha[:, 0] = a / c[:, 0]
    for t in range(1, Tmax):
        np.matmul(alpha[:, t - 1], A, out=a)
        a *= b[:, t]
        a.sum(axis=1, keepdims=True, out=c[:, t])
        np.divide(a, c[:, t], out=alpha[:, t])
    c = c[:, :, 0]
    c[~valid] = 1.0
    beta = np.empty((M, Tmax, K))
    beta[:, -1] = 1.0
    At = A.T.copy()
    for t in range(Tmax - 2, -1, -1):
        np.multiply(b[:, t + 1], beta[:, t + 1], out=a)
        np.matmul(a, At, out=beta[:, t])
        beta[:, t] /= c[:, t + 1 : t + 2]
    return alpha, beta, c


def fit_left_right_hmm(sequences: Sequence[np.ndarray], n_states: int, max_iter: int = 40, tol: float = 1e-3,
                       reg_covar: float = 1e-6) -> dict[str, np.ndarray | int | bool]:
    """EM for a left-to-right Gaussian HMM whose first observation column is normalised time.

    Parameters
    ----------
    sequences : sequence of ndarray, each shape (T_d, D)
        The observation sequences; column 0 is normalised time in [0, 1] (used for the initial segmentation).
    n_states : int
    max_iter : int
        Most EM iterations.
    tol : float
        Stop when the mean log-likelihood per sample improves by less than this.
    reg_covar : float
        Added to every covariance's diagonal.

    Returns
    -------
    dict
        ``means`` (K, D), ``covariances`` (K, D, D), ``self_prob`` (K,) (``transmat[k, k]``; ``transmat[k,
        k + 1] = 1 - self_prob[k]``, the last state absorbing), ``posteriors`` (N, K) — the state posteriors of
        every sample, sequences stacked, under the returned parameters —, ``log_likelihood`` (n_iter + 1,)
        per-sample means (the last under the returned parameters), ``n_iter``, ``converged``.
    """
    K = n_states
    lengths = np.array([len(s) for s in sequences])
    M, Tmax = len(sequences), int(lengths.max())
    X = np.vstack(sequences)
    N = X.shape[0]
    valid = np.arange(Tmax)[None, :] < lengths[:, None]  # padded layout (M, Tmax) <-> stacked rows
    rows = np.flatnonzero(valid.ravel())
    inner = (np.arange(Tmax - 1)[None, :] < (lengths - 1)[:, None])[:, :, None]  # transitions inside a sequence
    # initialisation: equal segments of normalised time
    seg = np.minimum((X[:, 0] * K).astype(int), K - 1)
    w = np.zeros((N, K))
    w[np.arange(N), seg] = 1.0
    outer = _outer_products(X)
    nk, means, covs = _weighted_moments(X, w, reg_covar, outer)
    if np.any(nk < 1):
        raise ForceLfDError(f"n_states={K}: some of the {K} equal segments of normalised time hold no training "
                            "sample (use fewer states or more samples)")
    a_next = np.full(K, min(K * M / N, 1.0 - 1e-12))  # 1 / (samples per segment)
    a_next[-1] = 0.0
    history: list[float] = []
    n_iter = 0
    while True:
        logb = _log_gaussians(X, means, covs)  # (N, K)
        # scaled emissions, padded to (M, Tmax, K) with 1
        top = logb.max(axis=1, keepdims=True)
        b = np.ones((M * Tmax, K))
        b[rows] = np.exp(np.maximum(logb - top, _LOG_FLOOR))
        b = b.reshape(M, Tmax, K)
        alpha, beta, c = _forward_backward(b, valid, a_next)
        history.append(float((np.log(c).sum() + top.sum()) / N))
        gamma = (alpha * beta).reshape(M * Tmax, K)[rows]
        if n_iter >= max_iter or (n_iter > 0 and history[-1] - history[-2] < tol):
            break
        # M-step: transitions from the expected k -> k + 1 counts, emissions from the posteriors
        xi = alpha[:, :-1, :-1] * a_next[:-1] * b[:, 1:, 1:] * beta[:, 1:, 1:] / c[:, 1:, None]
        occ = np.where(inner, alpha[:, :-1] * beta[:, :-1], 0.0).sum(axis=(0, 1))
        a_next = np.zeros(K)
        a_next[:-1] = np.clip(np.where(inner, xi, 0.0).sum(axis=(0, 1)) / np.maximum(occ[:-1], 1e-300),
                              0.0, 1.0 - 1e-12)
        _, means, covs = _weighted_moments(X, gamma, reg_covar, outer)
        n_iter += 1
    converged = n_iter > 0 and history[-1] - history[-2] < tol
    return {"means": means, "covariances": covs, "self_prob": 1.0 - a_next, "posteriors": gamma,
            "log_likelihood": np.asarray(history), "n_iter": n_iter, "converged": converged}


def hsmm_activations(n_steps: int, dur_mean: np.ndarray, dur_var: np.ndarray) -> np.ndarray:
    """State activations of a left-to-right HSMM from its durations alone (the forward variable, pbdlib style).

    The chain starts in state 1; each state ``k`` lasts ``d >= 1`` steps with probability proportional to
    ``N(d; dur_mean[k], dur_var[k])`` (``d = 1 .. n_steps``), then moves to ``k + 1``; the last state is
    re-entered.  ``alpha[k, r]`` is the probability of being in state ``k`` with ``r`` further steps to go;
    the activation is ``h[t, k] = sum_r alpha_t[k, r]``, normalised per step.

    Parameters
    ----------
    n_steps : int
    dur_mean, dur_var : ndarray, shape (K,)
        Duration mean and variance per state [steps, steps^2].

    Returns
    -------
    ndarray, shape (n_steps, K)
        Rows sum to 1.
    """
    K = dur_mean.size
    d = np.arange(1, n_steps + 1)
    logp = -0.5 * (d[None, :] - dur_mean[:, None]) ** 2 / dur_var[:, None]
    pd = np.exp(logp - logp.max(axis=1, keepdims=True))
    pd /= pd.sum(axis=1, keepdims=True)  # (K, D)
    h = np.empty((n_steps, K))
    alpha = np.zeros((K, n_steps))
    alpha[0] = pd[0]
    h[0] = alpha.sum(axis=1)
    for t in range(1, n_steps):
        ending = alpha[:, 0]  # mass whose state ends at t - 1
        enter = np.empty(K)
        enter[0] = 0.0
        enter[1:] = ending[:-1]
        enter[-1] += ending[-1]  # the last state is re-entered
        alpha = np.concatenate([alpha[:, 1:], np.zeros((K, 1))], axis=1) + enter[:, None] * pd
        h[t] = alpha.sum(axis=1)
    return h / h.sum(axis=1, keepdims=True)


class GaussianHMMTrajectory(TimeLearner):
    """Left-to-right Gaussian HMM over ``[tau, standardised features]``, reproduced by GMR over time.

    See the module docstring for the model, the EM and the start conditioning.  The activations of
    :meth:`responsibilities` are the states' time marginals weighted by their occupancy,
    ``h_k(tau) ∝ pi_k N(tau; mu_t,k, S_tt,k)`` with ``pi_k`` the fraction of training samples in state ``k``
    (the states read as a Gaussian mixture over time): independent of which times are asked for.

    Parameters
    ----------
    magnitudes : sequence of str
        Magnitudes to learn (position required).
    n_states : int
        Number of states (>= 1).  Default 10: a priori, the GMR baseline's 10 components.
    max_iter : int
        Most EM iterations (>= 0; 0 keeps the equal-segment initialisation).
    tol : float
        EM stops when the mean log-likelihood per sample improves by less than this (> 0; the GMR baseline's
        and scikit-learn's 1e-3).
    reg_covar : float
        Added to every covariance's diagonal (standardised units, > 0).
    start_conditioning : {"regression", "blend"}
    start_ridge : float
        Ridge of the per-state start covariance (>= 0, relative to the starts' variance).
    preprocess_config : PreprocessConfig, optional

    Attributes (after fit)
    ----------------------
    means_ : ndarray, shape (n_states, 1 + n_features)
        ``[tau, standardised features]``.
    covariances_ : ndarray, shape (n_states, 1 + n_features, 1 + n_features)
    transmat_ : ndarray, shape (n_states, n_states)
        Left-to-right: non-zero only on the diagonal and the first superdiagonal.
    weights_ : ndarray, shape (n_states,)
        Fraction of the training samples in each state (posterior occupancy).
    log_likelihood_ : ndarray
        Mean log-likelihood per sample before each EM update and at the end.
    n_iter_ : int
    converged_ : bool
    """

    name = "ghmm"

    def __init__(self, magnitudes: Sequence[str] = ALL_MAGNITUDES,
                 n_states: int = 10, max_iter: int = 40, tol: float = 1e-3,
                 reg_covar: float = 1e-6, start_conditioning: str = "regression", start_ridge: float = 0.1,
                 preprocess_config: PreprocessConfig | None = None) -> None:
        super().__init__(magnitudes, preprocess_config)
        self.n_states = n_states
        self.max_iter = max_iter
        self.tol = tol
        self.reg_covar = reg_covar
        self.start_conditioning = start_conditioning
        self.start_ridge = start_ridge

    def _validate(self) -> None:
        check_int("n_states", self.n_states, 1)
        check_int("max_iter", self.max_iter, 0)
        check_float("tol", self.tol, 0.0, strict=True)
        check_float("reg_covar", self.reg_covar, 0.0, strict=True)
        if self.start_conditioning not in ("regression", "blend"):
            raise ForceLfDError(f"start_conditioning must be 'regression' or 'blend', got {self.start_conditioning!r}")
        check_float("start_ridge", self.start_ridge, 0.0)

    def _fit(self, taus, values) -> None:
        Z = self._standardise_fit(np.vstack(values))
        lengths = [len(v) for v in values]
        if Z.shape[0] < self.n_states:
            raise ForceLfDError(f"n_states={self.n_states} exceeds the {Z.shape[0]} training samples")
        obs = np.column_stack([np.concatenate(taus), Z])
        seqs = np.split(obs, np.cumsum(lengths)[:-1])
        with single_thread():
            res = fit_left_right_hmm(seqs, self.n_states, self.max_iter, self.tol, self.reg_covar)
            gamma = res["posteriors"]
            F = Z.shape[1]
            # Augmented moments of [tau, z, s]: the demonstrations' starts, standardised over demonstrations.
            starts = np.stack([s[0, 1:] for s in seqs])
            self.start_mean_ = starts.mean(axis=0)
            s0 = starts.std(axis=0)
            self.start_scale_ = np.where(s0 > 0, s0, 1.0)
            S = np.repeat((starts - self.start_mean_) / self.start_scale_, lengths, axis=0)
            nk, mu, cov = _weighted_moments(np.column_stack([obs, S]), gamma, 0.0)
        D = 1 + F
        cov[:, :D, :D] += self.reg_covar * np.eye(D)
        cov[:, D:, D:] += self.start_ridge * np.eye(F)
        self.means_ = mu[:, :D]
        self.covariances_ = cov[:, :D, :D]
        self.weights_ = nk / nk.sum()
        self.transmat_ = np.diag(res["self_prob"]) + np.diag(1.0 - res["self_prob"][:-1], 1)
        self.log_likelihood_ = res["log_likelihood"]
        self.n_iter_ = int(res["n_iter"])
        self.converged_ = bool(res["converged"])
        self.posteriors_ = gamma
        # GMR gains: on tau alone (K, F), and on [tau, s] (K, F, 1 + F)
        self.time_gain_ = cov[:, 1:D, 0] / cov[:, 0, 0][:, None]
        self.start_means_ = mu[:, D:]
        iu = np.r_[0, np.arange(D, D + F)]
        S_zu = cov[:, 1:D][:, :, iu]
        S_uu = cov[:, iu][:, :, iu]
        self.joint_gain_ = np.linalg.solve(S_uu, S_zu.transpose(0, 2, 1)).transpose(0, 2, 1)
        self._fit_activations(taus, gamma, lengths)

    def _fit_activations(self, taus, gamma, lengths) -> None:
        """Hook for the state activations over time (HSMM: durations)."""

    def responsibilities(self, tau: np.ndarray) -> np.ndarray:
        """State activations ``h_k(tau)``, shape (n, n_states), rows summing to 1."""
        self._check_fitted()
        tau = check_tau(tau, "responsibilities")
        mu_t, s_tt = self.means_[:, 0], self.covariances_[:, 0, 0]
        logp = np.log(np.maximum(self.weights_, 1e-300)) - 0.5 * (np.log(s_tt) + (tau[:, None] - mu_t) ** 2 / s_tt)
        h = np.exp(logp - logp.max(axis=1, keepdims=True))
        return h / h.sum(axis=1, keepdims=True)

    def _predict(self, tau: np.ndarray) -> np.ndarray:
        h = self.responsibilities(tau)
        dt = tau[:, None] - self.means_[:, 0]  # (n, K)
        cond = self.means_[None, :, 1:] + dt[:, :, None] * self.time_gain_[None]  # (n, K, F)
        return np.einsum("nk,nkf->nf", h, cond)

    def _predict_given_start(self, tau: np.ndarray, z0: np.ndarray) -> np.ndarray:
        """Per-state GMR on ``[tau, start]``, the first state's mean shifted onto the start (module docstring)."""
        if self.start_conditioning == "blend":
            return super()._predict_given_start(tau, z0)
        ds = (z0 - self.start_mean_) / self.start_scale_
        t = np.concatenate([np.zeros(1), tau])
        h = self.responsibilities(t)  # (1 + n, K)
        u = np.concatenate([np.broadcast_to(t[:, None, None], (t.size, self.n_states, 1)) - self.means_[:, 0:1],
                            np.broadcast_to(ds - self.start_means_, (t.size, *self.start_means_.shape))], axis=2)
        x = self.means_[None, :, 1:] + np.einsum("kfu,nku->nkf", self.joint_gain_, u)  # (1 + n, K, F)
        X = np.einsum("nk,nkf->nf", h, x)
        # shift state 1's conditional mean by r / h_1(0): the output at tau = 0 is the start, and the shift
        # fades with the first state's activation
        shift = (z0 - X[0]) / max(h[0, 0], 1e-12)
        return X[1:] + h[1:, :1] * shift[None, :]


class HSMMTrajectory(GaussianHMMTrajectory):
    """The left-to-right Gaussian HMM with explicit state durations (hidden semi-Markov model), pbdlib style.

    The states' Gaussians and the start conditioning are those of :class:`GaussianHMMTrajectory` (the HMM's
    EM, as pbdlib learns an HSMM's emissions).  Durations: each state's occupancy in each training
    demonstration is its expected number of samples, ``sum_t gamma_t,k`` from the EM posteriors (a left-to-
    right state is visited once), as a fraction of the demonstration's samples; the state's duration is a
    Gaussian with the mean and variance of those fractions over demonstrations, expressed in steps of a
    ``n_steps`` grid over ``[0, 1]`` (``n_steps`` = the mean training sample count), the variance floored at
    ``dur_reg`` steps².  The activations ``h_k(tau)`` are the HSMM forward variable over that grid from the
    durations alone (:func:`hsmm_activations`; no observation is used at reproduction), interpolated
    linearly at the requested times; GMR then conditions each state on ``tau`` (and the start) as the HMM.

    Parameters
    ----------
    dur_reg : float
        Floor of every duration variance [steps², > 0].  Default 1 (one step of the grid).
    (the others as :class:`GaussianHMMTrajectory`)

    Attributes (after fit)
    ----------------------
    duration_mean_, duration_var_ : ndarray, shape (n_states,)
        Per state, in steps of the grid.
    grid_ : ndarray, shape (n_steps,)
    activations_ : ndarray, shape (n_steps, n_states)
        The forward variable on the grid.
    """

    name = "hsmm"

    def __init__(self, magnitudes: Sequence[str] = ALL_MAGNITUDES,
                 n_states: int = 10, max_iter: int = 40, tol: float = 1e-3,
                 reg_covar: float = 1e-6, start_conditioning: str = "regression", start_ridge: float = 0.1,
                 dur_reg: float = 1.0, preprocess_config: PreprocessConfig | None = None) -> None:
        super().__init__(magnitudes, n_states, max_iter, tol, reg_covar, start_conditioning, start_ridge,
                         preprocess_config)
        self.dur_reg = dur_reg

    def _validate(self) -> None:
        super()._validate()
        check_float("dur_reg", self.dur_reg, 0.0, strict=True)

    def _fit_activations(self, taus, gamma, lengths) -> None:
        n_steps = max(int(round(np.mean(lengths))), 2)
        seq = np.repeat(np.arange(len(lengths)), lengths)
        occ = np.stack([np.bincount(seq, weights=gamma[:, k], minlength=len(lengths)) for k in range(self.n_states)],
                       axis=1) / np.asarray(lengths, dtype=float)[:, None]  # (n_demos, K) fractions
        self.duration_mean_ = occ.mean(axis=0) * n_steps
        self.duration_var_ = np.maximum(occ.var(axis=0) * n_steps**2, self.dur_reg)
        self.grid_ = np.linspace(0.0, 1.0, n_steps)
        self.activations_ = hsmm_activations(n_steps, self.duration_mean_, self.duration_var_)

    def responsibilities(self, tau: np.ndarray) -> np.ndarray:
        """HSMM forward variable at the normalised times, shape (n, n_states), rows summing to 1."""
        self._check_fitted()
        tau = check_tau(tau, "responsibilities")
        pos = np.clip(tau * (self.grid_.size - 1), 0, self.grid_.size - 1)
        j = np.minimum(pos.astype(int), self.grid_.size - 2)
        w = (pos - j)[:, None]
        h = self.activations_[j] * (1 - w) + self.activations_[j + 1] * w
        return h / h.sum(axis=1, keepdims=True)
