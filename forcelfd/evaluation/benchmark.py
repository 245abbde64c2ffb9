"""The benchmark: every learner on every dataset and split, given what a robot knows, every metric at once.

Runs on the evaluation engine (:func:`forcelfd.evaluation.cross_validate`); the grid is datasets ×
splits × what is given × learners, and each cell is one engine run.

Datasets (:data:`forcelfd.data.registry.DATASETS`, loaded by :func:`forcelfd.data.registry.load_dataset`)
    ``paper`` — the embedded simulation of the paper's experiment (``data/raw``); ``timing``, ``two-routes``,
    ``independent-routes`` and ``dwell`` — the simulator's scenarios with strong timing variability, two routes
    (each user preferring one), two routes by a fair coin, and long dwells (``data/raw/scenarios/``,
    :mod:`forcelfd.data.simulate`); ``lasa`` — the LASA handwriting shapes
    (:mod:`forcelfd.data.lasa`), each shape its own dataset of 7 demonstrations, each demonstration reproduced
    from its own start point (``given="start"``) as in the dynamical-systems literature, but held out (that
    literature evaluates in sample, the split ``all``: :mod:`forcelfd.evaluation.literature`), with positions in the
    dataset's nominal mm.
Splits
    ``paper`` (the paper's single test trial), ``loo``, ``louo`` and ``all`` (in sample)
    (:data:`forcelfd.evaluation.SPLITS`); ``louo`` needs users, which LASA does not have (it is skipped there, and
    said so in the folds table).
Configurations
    The simulated datasets use the paper's §3.4 configuration (12-D, tolerance 0.005); LASA uses position only
    at the same tolerance and 100 groups per axis (:data:`LASA_CONFIG`).  The HMM learners apply their variant
    to it.  Nothing is tuned on the folds reported here.

Summaries (:func:`summarise`): per dataset × split × given × method, mean ± sd of every metric over folds, and
for each metric the paired difference to the best other method (mean, standard error over folds, folds won).
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from ..core.errors import ForceLfDError
from ..data.registry import DATASETS, SCENARIO_DATASETS, load_dataset
from ..data.types import Demonstration
from ..method.learner import check_given
from ..method.pipeline import PipelineConfig
from ..method.presets import SECTION_34_CONFIG, fit_to_data
from .engine import SPLITS, cross_validate, failed_mask

__all__ = [
    "HMM_FAMILY",
    "LASA_CONFIG",
    "REFERENCE_LEARNER",
    "PLAYBACK_ROBOTS",
    "SUMMARY_METRICS",
    "benchmark_metrics",
    "fold_references",
    "hmm_place",
    "learner_names",
    "learner_templates",
    "lasa_by_pattern",
    "over_seeds",
    "run_benchmark",
    "seed_datasets",
    "summarise",
    "summary_markdown",
    "write_benchmark",
]

#: The configuration of the LASA shapes (2-D position; tolerance and resolution as notebook 13).
LASA_CONFIG = PipelineConfig(magnitudes=("position",), tolerance=0.005, resolution={"position": 100})
#: Controller rate of the dense robot reference whose jerk is reported [Hz].
JERK_RATE_HZ = 100.0
#: Metrics of the summary tables, in order.
SUMMARY_METRICS: tuple[str, ...] = (
    "rmse_euclid_mm", "rmse_axis_mm", "dtw_mm", "frechet_mm", "endpoint_mm", "force_rmse_n", "force_dtw_rmse_n",
    "peak_force_err_n", "peak_time_err_pct", "press_width_err_pct", "jerk_rms_mm_s3", "swept_area_mm2",
    "velocity_err_mm_s", "speed_envelope_ratio", "accel_envelope_ratio", "reversing_steps_pct", "route_error_mm",
    "penetration_mm", "collision_pct", "divider_hit_pct", "energy_score_mm", "sample_rmse_euclid_mm", "sample_dtw_mm",
    "sample_route_error_mm", "sample_collision_pct", "sample_divider_hit_pct",
    "exec_contact_lost_pct", "exec_force_rmse_n", "exec_peak_err_n", "exec_tracking_mm", "exec_divider_contact_pct",
    "exec_divider_depth_mm",
)
#: Robots that ``playback=`` can execute every fold's output on (:mod:`forcelfd.playback`).
PLAYBACK_ROBOTS: tuple[str, ...] = ("stylus", "panda")


def seed_datasets(names: Sequence[str], seeds: Sequence[int]) -> dict[str, dict[str, list[Demonstration]]]:
    """The simulator's datasets re-simulated at other seeds, in memory, for :func:`run_benchmark`:
    ``{f"{name}@{seed}": {name: demonstrations}}`` (``paper`` or a scenario of :data:`SCENARIO_DATASETS`; seed 0
    is the committed folder's data).  A result that holds over seeds is not an accident of one draw."""
    from ..data.simulate import scenario_demonstrations

    bad = [n for n in names if n not in ("paper", *SCENARIO_DATASETS)]
    if bad:
        raise ForceLfDError(f"seed_datasets: {', '.join(map(repr, bad))} is not a simulated dataset; expected some of "
                            f"paper, {', '.join(SCENARIO_DATASETS)}")
    out = {}
    for name in names:
        for seed in seeds:
            if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or not 0 <= seed < 2**32:
                raise ForceLfDError(f"seed_datasets: seeds must be integers from 0 to 2**32 - 1, got {seed!r}")
            out[f"{name}@{int(seed)}"] = {name: scenario_demonstrations(name, seed=int(seed))}
    return out


def benchmark_metrics(lasa: bool, playback: str | None = None):
    """The metrics function of a dataset: :func:`forcelfd.metrics.trajectory_metrics` with the dense robot
    reference at :data:`JERK_RATE_HZ` (over the reference's duration), the route error against the fold's training
    demonstrations, the geometric obstacle check of the dense reference (simulated data) and, for LASA, the
    literature's measures; with ``playback="stylus"`` also the executed scores of the reference on the simulated
    stylus (:func:`forcelfd.playback.executed_metrics`, simulated data with force only)."""
    from ..method.trajectory import dense_trajectory
    from ..metrics.scores import trajectory_metrics

    def metrics(generated: pd.DataFrame, reference: Demonstration,
                train: Sequence[Demonstration] | None = None) -> dict[str, float]:
        dense = None
        if generated["tau"].nunique() >= 2:
            dense = dense_trajectory(generated, JERK_RATE_HZ, max(reference.duration, 2.0 / JERK_RATE_HZ))
        out = trajectory_metrics(generated, reference, dense=dense, lasa=lasa, train=train)
        if (playback is not None and dense is not None and reference.meta.get("scene") is not None
                and all(c in dense.columns for c in ("x", "y", "z", "fx", "fy", "fz"))):
            from ..playback import executed_metrics

            out.update(executed_metrics(dense, reference, robot=playback))
        return out

    return metrics


def _tasks(datasets: Mapping[str, Mapping[str, list[Demonstration]]], splits: Sequence[str],
           given: Sequence[str]) -> list[tuple]:
    tasks = []
    for ds, parts in datasets.items():
        lasa = ds == "lasa"
        for sub, demos in parts.items():
            # the embedded datasets have every magnitude at 10 Hz: fit_to_data leaves §3.4's configuration as it is
            cfg = LASA_CONFIG if lasa else fit_to_data(SECTION_34_CONFIG, demos)[0]
            for split in splits:
                if split == "louo" and any(d.user is None for d in demos):
                    continue  # no users (LASA): leave-one-user-out does not apply
                for g in given:
                    tasks.append((ds, sub, demos, split, g, cfg, lasa))
    return tasks


def learner_names(methods: Sequence[str] | None, where: str = "") -> list[str]:
    """``methods`` as a list, checked against :func:`forcelfd.learners.names` (None: every registered learner)."""
    from ..learners import registry as learners

    known = list(learners.names())
    names = list(methods) if methods is not None else known
    unknown = [m for m in names if m not in known]
    if unknown or not names:
        raise ForceLfDError(f"{where}unknown method(s) {', '.join(map(repr, unknown)) or '(none given)'}; expected "
                            f"some of {', '.join(known)}")
    return names


def learner_templates(methods: Sequence[str], cfg: PipelineConfig, seed: int) -> dict:
    """Unfitted learners by name on ``cfg``, those that take a seed given ``seed``."""
    from ..learners import registry as learners

    templates = {}
    for m in methods:
        est = learners.make(m, cfg)
        if "seed" in est.get_params():
            est.set_params(seed=seed)
        templates[m] = est
    return templates


def _run_task(task: tuple, methods: Sequence[str], seed: int, playback: str | None = None,
              n_samples: int = 0) -> pd.DataFrame:
    ds, sub, demos, split, given, cfg, lasa = task
    templates = learner_templates(methods, cfg, seed)
    df = cross_validate(templates, demos, split=split, given=given, metrics=benchmark_metrics(lasa, playback),
                        config=cfg, n_samples=n_samples, sample_seed=seed,
                        sample_metrics=benchmark_metrics(lasa) if n_samples and playback else None)
    df.insert(0, "subset", sub)
    df.insert(0, "dataset", ds)
    return df


def fold_references(demos: Sequence[Demonstration], methods: Sequence[str], test_index: int, *,
                    given: str = "start", seed: int = 0) -> tuple[Demonstration, dict[str, pd.DataFrame]]:
    """Every learner's dense robot reference for one leave-one-out fold, as the benchmark generates it.

    Parameters
    ----------
    demos : sequence of Demonstration
        A simulated dataset (raw, as loaded); the benchmark's configuration follows it (§3.4 via
        :func:`forcelfd.method.presets.fit_to_data`).
    methods : sequence of str
        Learner names.
    test_index : int
        The held-out demonstration; the others train.
    given : str
        What each learner receives (:data:`forcelfd.evaluation.GIVEN`).
    seed : int
        Seed of the learners that take one.

    Returns
    -------
    (Demonstration, dict)
        The preprocessed held-out demonstration and ``{method: dense reference}`` (``t`` [s] at
        :data:`JERK_RATE_HZ` over its duration and the learner's feature columns), for
        :func:`forcelfd.playback.play` via :func:`forcelfd.playback.reference_from`.
    """
    from ..method.preprocessing import ensure_preprocessed
    from ..method.trajectory import dense_trajectory
    from .engine import Fold

    cfg = fit_to_data(SECTION_34_CONFIG, demos)[0]
    if not 0 <= int(test_index) < len(demos):
        raise ForceLfDError(f"fold_references: test_index must be in 0..{len(demos) - 1}, got {test_index!r}")
    fold = Fold(index=0, test=int(test_index), train=tuple(i for i in range(len(demos)) if i != int(test_index)))
    templates = learner_templates(methods, cfg, seed)
    _, generated = cross_validate(templates, demos, split=[fold], given=given, config=cfg, errors="raise",
                                  metrics=lambda g, r: {}, return_generated=True)
    test = ensure_preprocessed([demos[int(test_index)]], cfg.preprocess)[0]
    dense = {m: dense_trajectory(generated[(m, 0)], JERK_RATE_HZ, max(test.duration, 2.0 / JERK_RATE_HZ))
             for m in methods}
    return test, dense


def run_benchmark(
    datasets: Sequence[str] | Mapping[str, Mapping[str, list[Demonstration]]] = tuple(DATASETS),
    methods: Sequence[str] | None = None,
    *,
    given: Sequence[str] = ("start",),
    splits: Sequence[str] = ("loo",),
    n_jobs: int = 1,
    seed: int = 0,
    progress: bool = False,
    lasa_shapes: Sequence[str] | None = None,
    playback: str | None = None,
    n_samples: int = 0,
    scheduler: object = None,
    max_trials: int | None = None,
) -> pd.DataFrame:
    """Run the benchmark grid; one row per dataset × split × given × method × fold.

    Parameters
    ----------
    datasets : sequence of str or mapping
        Names from :data:`forcelfd.data.registry.DATASETS` or folder paths, or ``{name: {subset: demonstrations}}``
        as :func:`forcelfd.data.registry.load_dataset` gives.
    methods : sequence of str, optional
        Learner names (:func:`forcelfd.learners.names`; default all).
    given, splits : sequence of str
        From :data:`forcelfd.evaluation.GIVEN` and :data:`~forcelfd.evaluation.SPLITS`.
    n_jobs : int
        Engine runs in parallel (joblib); the numbers are identical whatever the number.
    seed : int
        Seed of the learners that take one.
    progress : bool
        A tqdm progress bar over the grid's cells.
    lasa_shapes : sequence of str, optional
        Restrict LASA to these shapes.
    playback : {"stylus", "panda"}, optional
        Also execute every fold's output on this simulated robot and score the contact it achieves (simulated
        datasets; :func:`forcelfd.playback.executed_metrics`).
    n_samples : int
        Draws of every generative learner per fold (0: none): the energy score and a committed draw's scores
        (:func:`forcelfd.evaluation.cross_validate`'s ``n_samples``, seeded with ``seed``).
    scheduler : str or distributed.Client, optional
        A Dask scheduler's address (or a Client): the grid's units run on that cluster (joblib's Dask backend,
        :func:`forcelfd.core.parallel.parallel_map`, as ``sweep`` does), the rows identical to one process.
    max_trials : int, optional
        Only the first ``max_trials`` demonstrations of every (sub-)dataset (at least 2; default all): a quick
        look, or the notebooks' reduced runs under the test suite.

    Returns
    -------
    DataFrame
        ``dataset, subset`` and the engine's columns (:func:`forcelfd.evaluation.cross_validate`).
    """
    methods = learner_names(methods)
    for g in given:
        check_given(g)
    if playback is not None and playback not in PLAYBACK_ROBOTS:
        raise ForceLfDError(f"unknown playback robot {playback!r}; expected one of {', '.join(PLAYBACK_ROBOTS)}")
    for s in splits:
        if s not in SPLITS:
            raise ForceLfDError(f"unknown split {s!r}; expected one of {', '.join(SPLITS)}")
    if isinstance(datasets, Mapping):
        data = dict(datasets)
    else:
        bad = [d for d in datasets if d not in DATASETS and not Path(d).is_dir()]
        if bad or not datasets:
            raise ForceLfDError(f"unknown dataset(s) {', '.join(map(repr, bad)) or '(none given)'}; expected some "
                                f"of {', '.join(DATASETS)} or the path of a dataset folder")
        data = {d: load_dataset(d, shapes=lasa_shapes) for d in datasets}
    if max_trials is not None:
        if isinstance(max_trials, bool) or not isinstance(max_trials, int | np.integer) or max_trials < 2:
            raise ForceLfDError(f"max_trials must be an integer of at least 2 (one to hold out, one to train), "
                                f"got {max_trials!r}")
        data = {ds: {sub: list(demos)[:int(max_trials)] for sub, demos in parts.items()} for ds, parts in data.items()}
    tasks = _tasks(data, list(splits), list(given))
    if not tasks:  # e.g. LASA under leave-one-user-out only: LASA has no users
        raise ForceLfDError(f"nothing to run: split(s) {', '.join(splits)} on dataset(s) {', '.join(data)}; "
                            "leave-one-user-out needs users, which LASA does not have (use --split loo or paper)")
    if scheduler is not None:
        from ..core.parallel import check_scheduler_address

        if not hasattr(scheduler, "submit"):  # an address (a Client is taken as it is)
            check_scheduler_address(scheduler)
    t0 = time.perf_counter()
    if n_jobs == 1 and scheduler is None:
        it = tasks
        if progress:
            from tqdm.auto import tqdm

            it = tqdm(tasks, desc="benchmark", unit="cell")
        parts = [_run_task(t, methods, seed, playback, n_samples) for t in it]
    else:
        from joblib import Parallel, delayed

        # one unit of work per cell and learner, so that the workers stay busy when the cells are few (a learner's
        # rows do not depend on the others'); the rows are put back in the serial order: cell, fold, learner
        units = [(i, m) for i in range(len(tasks)) for m in methods]
        if scheduler is not None:
            from ..core.parallel import parallel_map

            per_unit = list(parallel_map(_run_task, [(tasks[i], [m], seed, playback, n_samples) for i, m in units],
                                         n_jobs=n_jobs, backend="dask", scheduler=scheduler, progress=progress,
                                         desc="benchmark"))
        else:
            gen = Parallel(n_jobs=n_jobs, return_as="generator")(
                delayed(_run_task)(tasks[i], [m], seed, playback, n_samples) for i, m in units)
            if progress:
                from tqdm.auto import tqdm

                gen = tqdm(gen, total=len(units), desc="benchmark", unit="cell x learner")
            per_unit = list(gen)
        rank = {m: j for j, m in enumerate(methods)}
        parts = []
        for i in range(len(tasks)):
            cell = pd.concat([per_unit[k] for k, (ti, _) in enumerate(units) if ti == i], ignore_index=True)
            order = np.lexsort((cell["method"].map(rank).to_numpy(), cell["fold"].to_numpy()))
            parts.append(cell.iloc[order].reset_index(drop=True))
    df = pd.concat(parts, ignore_index=True)
    df.attrs["seconds"] = time.perf_counter() - t0
    return df


#: The learner every other one is compared with in the summary tables, named before any run: the
#: time-normalised mean (the bound's learner: what any learner must beat).
REFERENCE_LEARNER = "mean"


def _clusters(df: pd.DataFrame) -> pd.Series:
    """The cluster of each fold row: its held-out user (simulated data), else its subset (a LASA shape)."""
    user = df["test_user"] if "test_user" in df else pd.Series(np.nan, index=df.index)
    return user.where(user.notna(), df["subset"]).astype(str)


def summarise(folds: pd.DataFrame, metrics: Sequence[str] = SUMMARY_METRICS,
              reference: str = REFERENCE_LEARNER) -> pd.DataFrame:
    """Per dataset × split × given × method: mean, sd and folds of every metric, and paired differences.

    Every learner of a group is compared **on the folds they all completed** (a learner that failed on every
    fold is left out of that set and gets NaN); ``failed`` counts each learner's failed folds and
    ``<metric>_n`` the common folds.  Paired differences, each with the naive standard error
    (``_se``: sd / sqrt(n)) and the one **clustered** by held-out user (simulated data) or shape (LASA)
    (``_se_cl``, :func:`forcelfd.evaluation.statistics.clustered_se`):

    * ``<metric>_ref`` — to ``reference`` (default :data:`REFERENCE_LEARNER`, named before the run), with
      ``<metric>_ref_se``, ``<metric>_ref_se_cl`` and ``<metric>_ref_won`` (folds strictly lower);
    * ``<metric>_diff`` — to the best *other* learner of the group (chosen after seeing the results: for the
      rank, not for inference), with ``_diff_se``, ``_diff_se_cl``, ``_won`` and ``_vs``;

    and ``<metric>_rank``.  LASA's shapes are pooled (their folds together).

    Returns
    -------
    DataFrame
        One row per (dataset, split, given, method), methods in the order of first appearance.
    """
    from .statistics import paired_difference

    need = {"dataset", "split", "given", "method", "subset", "fold", "error"}
    if not isinstance(folds, pd.DataFrame) or not need <= set(folds.columns):
        raise ForceLfDError(f"summarise expects the folds table of run_benchmark (columns {', '.join(sorted(need))})")
    metrics = [m for m in metrics if m in folds.columns]
    ok = folds[~failed_mask(folds)].copy()
    ok["key"] = ok["subset"].astype(str) + "#" + ok["fold"].astype(str)
    ok["cluster"] = _clusters(ok)
    rows = []
    order = list(dict.fromkeys(folds["method"]))
    nan = float("nan")
    for (ds, split, given), g in folds.groupby(["dataset", "split", "given"], sort=False):
        gok = ok[(ok["dataset"] == ds) & (ok["split"] == split) & (ok["given"] == given)]
        cluster_of = gok.drop_duplicates("key").set_index("key")["cluster"]
        present = [m for m in order if m in set(g["method"])]
        out = {m: {"dataset": ds, "split": split, "given": given, "method": m,
                   "n": int((g["method"] == m).sum()), "failed": int(failed_mask(g[g["method"] == m]).sum())}
               for m in present}
        for metric in metrics:
            wide = gok.pivot_table(index="key", columns="method", values=metric, aggfunc="first")
            ran = [m for m in present if m in wide and wide[m].notna().any()]
            common = wide[ran].dropna() if ran else wide.iloc[:0]
            means = {m: float(common[m].mean()) if m in ran and len(common) else nan for m in present}
            ranked = sorted((v, m) for m, v in means.items() if np.isfinite(v))
            rank = {m: i + 1 for i, (_, m) in enumerate(ranked)}
            clusters = cluster_of.reindex(common.index).to_numpy()
            for m in present:
                row = out[m]
                col = common[m] if m in ran else pd.Series(dtype=float)
                row[f"{metric}_mean"] = means[m]
                row[f"{metric}_std"] = float(col.std(ddof=1)) if col.notna().sum() > 1 else nan
                row[f"{metric}_n"] = int(len(common)) if m in ran else 0
                row[f"{metric}_rank"] = rank.get(m, nan)
                if np.isfinite(means[m]) and reference in ran and m != reference:
                    p = paired_difference(common[m], common[reference], clusters)
                    row.update({f"{metric}_ref": p["diff"], f"{metric}_ref_se": p["se"],
                                f"{metric}_ref_se_cl": p["se_clustered"], f"{metric}_ref_won": p["won"]})
                else:
                    row.update({f"{metric}_ref": nan, f"{metric}_ref_se": nan, f"{metric}_ref_se_cl": nan,
                                f"{metric}_ref_won": nan})
                others = [(v, o) for v, o in ranked if o != m]
                if not np.isfinite(means[m]) or not others:
                    row.update({f"{metric}_diff": nan, f"{metric}_diff_se": nan, f"{metric}_diff_se_cl": nan,
                                f"{metric}_won": nan, f"{metric}_vs": ""})
                    continue
                best_other = others[0][1]
                p = paired_difference(common[m], common[best_other], clusters)
                row.update({f"{metric}_diff": p["diff"], f"{metric}_diff_se": p["se"],
                            f"{metric}_diff_se_cl": p["se_clustered"], f"{metric}_won": p["won"],
                            f"{metric}_vs": best_other})
        rows.extend(out.values())
    return pd.DataFrame(rows)


#: The HMM family among the registered learners (the discrete HMMs and the Gaussian HMM / HSMM with GMR).
HMM_FAMILY: tuple[str, ...] = ("hmm-paper", "hmm", "hmm-routes", "ghmm", "hsmm")


def hmm_place(summary: pd.DataFrame, metrics: Sequence[str] = ("rmse_euclid_mm", "dtw_mm", "frechet_mm",
                                                                "endpoint_mm"),
              family: Sequence[str] = HMM_FAMILY) -> pd.DataFrame:
    """The HMM family's best learner against the first, per dataset × split × given × metric.

    Parameters
    ----------
    summary : DataFrame
        :func:`summarise`'s output.
    metrics : sequence of str
        Metrics to place (those absent or all-NaN in a group are skipped).
    family : sequence of str
        The learners counted as the HMM family.

    Returns
    -------
    DataFrame
        ``dataset, split, given, metric``, ``best HMM`` and ``its mean``, its ``rank``, ``first`` and ``first's
        mean``, ``Δ vs best other`` (the paired difference to the best other learner: the first, unless the
        HMM is first) with ``SE (clustered)`` and ``SE (naive)``, and ``within 1 SE of first`` (first, or a
        difference at most one clustered standard error).
    """
    place = []
    for (ds, split, given), g in summary.groupby(["dataset", "split", "given"], sort=False):
        g = g.set_index("method")
        for metric in metrics:
            col = f"{metric}_mean"
            if col not in g or g[col].isna().all():
                continue
            fam = g.loc[[m for m in family if m in g.index], col].dropna()
            if fam.empty:
                continue
            best_hmm = fam.idxmin()
            first = g[col].idxmin()
            diff, se = g.loc[best_hmm, f"{metric}_diff"], g.loc[best_hmm, f"{metric}_diff_se_cl"]
            place.append({"dataset": ds, "split": split, "given": given, "metric": metric, "best HMM": best_hmm,
                          "its mean": g.loc[best_hmm, col], "rank": int(g.loc[best_hmm, f"{metric}_rank"]),
                          "first": first, "first's mean": g.loc[first, col],
                          "Δ vs best other": diff, "SE (clustered)": se,
                          "SE (naive)": g.loc[best_hmm, f"{metric}_diff_se"],
                          "within 1 SE of first": bool(best_hmm == first or diff <= se)})
    return pd.DataFrame(place)


def lasa_by_pattern(folds: pd.DataFrame) -> pd.DataFrame:
    """LASA's fold rows with ``dataset`` relabelled ``lasa-single`` or ``lasa-multi`` by the shape (``subset``):
    the 26 single-pattern shapes and the 4 multi-pattern ones (:data:`forcelfd.data.lasa.LASA_MULTI_SHAPES`), for
    :func:`summarise` to report apart (rows of other datasets are dropped)."""
    from ..data.lasa import LASA_MULTI_SHAPES

    lasa = folds[folds["dataset"] == "lasa"].copy()
    shape = lasa["subset"].astype(str).str.rsplit(":", n=1).str[-1]  # subsets are "lasa:<shape>"
    multi = shape.isin(LASA_MULTI_SHAPES)
    lasa["dataset"] = np.where(multi, "lasa-multi", "lasa-single")
    return lasa


def over_seeds(summary: pd.DataFrame, metrics: Sequence[str]) -> pd.DataFrame:
    """Per-seed results pooled over simulator seeds: datasets named ``"<name>@<seed>"`` (:func:`seed_datasets`).

    Parameters
    ----------
    summary : DataFrame
        :func:`summarise` of a run on :func:`seed_datasets`' datasets.
    metrics : sequence of str
        Metrics to pool (their ``<metric>_mean`` columns).

    Returns
    -------
    DataFrame
        One row per (dataset name, split, given, method): ``n_seeds``, and per metric the mean over seeds of the
        per-seed means (``<metric>``), their standard deviation over seeds (``<metric>_sd``, ddof 1) and the
        seeds on which the learner is first (``<metric>_first``, ties counted for each).
    """
    if "dataset" not in summary or not summary["dataset"].astype(str).str.contains("@").all():
        raise ForceLfDError("over_seeds expects the summary of a run on seed_datasets (datasets named name@seed)")
    s = summary.copy()
    parts = s["dataset"].astype(str).str.rsplit("@", n=1)
    s["name"], s["seed"] = parts.str[0], parts.str[1].astype(int)
    rows = []
    for (name, split, given), g in s.groupby(["name", "split", "given"], sort=False):
        firsts = {}
        for m in metrics:
            col = f"{m}_mean"
            if col not in g:
                continue
            best = g.groupby("seed")[col].transform("min")
            firsts[m] = g.assign(first=np.isclose(g[col], best) & g[col].notna()).groupby("method")["first"].sum()
        for method, gm in g.groupby("method", sort=False):
            row = {"dataset": name, "split": split, "given": given, "method": method,
                   "n_seeds": int(gm["seed"].nunique())}
            for m in metrics:
                col = f"{m}_mean"
                if col not in gm:
                    continue
                v = gm[col].to_numpy(float)
                row[m] = float(np.nanmean(v)) if np.isfinite(v).any() else float("nan")
                row[f"{m}_sd"] = float(np.nanstd(v, ddof=1)) if np.isfinite(v).sum() > 1 else float("nan")
                row[f"{m}_first"] = int(firsts[m].get(method, 0))
            rows.append(row)
    return pd.DataFrame(rows)


def _fmt(v: float) -> str:
    if not np.isfinite(v):
        return "–"
    a = abs(v)
    return f"{v:.3g}" if a >= 100 or a == 0 else f"{v:.2f}" if a >= 1 else f"{v:.3f}"


def summary_markdown(summary: pd.DataFrame, metrics: Sequence[str] = ("rmse_euclid_mm", "dtw_mm", "frechet_mm",
                                                                        "endpoint_mm", "force_dtw_rmse_n",
                                                                        "peak_force_err_n")) -> str:
    """Markdown tables of a :func:`summarise` result: one per dataset × split × given, mean ± sd per metric,
    the best mean of each column in bold, and a paired-difference column for the first metric."""
    if summary.empty:
        return "(no results)\n"
    lines = []
    first = metrics[0]
    for (ds, split, given), g in summary.groupby(["dataset", "split", "given"], sort=False):
        cols = [m for m in metrics if f"{m}_mean" in g and g[f"{m}_mean"].notna().any()]
        lines.append(f"### {ds} · split {split} · given {given}\n")
        head = ["method", *cols]
        with_ref = REFERENCE_LEARNER in set(g["method"])
        if first in cols:
            head.append(f"Δ{first} vs {REFERENCE_LEARNER} (± SE clustered by "
                        f"{'shape' if str(ds) == 'lasa' else 'user'}, folds won)" if with_ref
                        else f"Δ{first} vs best other (± clustered SE, folds won)")
        lines.append("| " + " | ".join(head) + " |")
        lines.append("|" + "---|" * len(head))
        best = {m: g[f"{m}_mean"].min() for m in cols}
        for _, r in g.iterrows():
            cells = [str(r["method"]) + (f" ({int(r['failed'])} failed)" if r["failed"] else "")]
            for m in cols:
                txt = f"{_fmt(r[f'{m}_mean'])} ± {_fmt(r[f'{m}_std'])}"
                cells.append(f"**{txt}**" if np.isfinite(r[f"{m}_mean"]) and r[f"{m}_mean"] == best[m] else txt)
            if first in cols:
                n_common = int(r.get(f"{first}_n", 0))
                if with_ref:
                    d = r.get(f"{first}_ref", np.nan)
                    cells.append("(reference)" if r["method"] == REFERENCE_LEARNER else "–" if not np.isfinite(d)
                                 else f"{d:+.3f} ± {_fmt(r[f'{first}_ref_se_cl'])} "
                                      f"({int(r[f'{first}_ref_won'])}/{n_common})")
                else:
                    d = r.get(f"{first}_diff", np.nan)
                    cells.append("–" if not np.isfinite(d) else
                                 f"{d:+.3f} ± {_fmt(r[f'{first}_diff_se_cl'])} vs {r[f'{first}_vs']} "
                                 f"({int(r[f'{first}_won'])}/{n_common})")
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def write_benchmark(out: str | Path, folds: pd.DataFrame, summary: pd.DataFrame | None = None) -> list[Path]:
    """Write ``folds.csv``, ``summary.csv`` and ``summary.md`` into the folder ``out`` (atomically each)."""
    from ..core.atomic import atomic_write
    from ..core.outputs import spreadsheet_safe

    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ForceLfDError(f"{out}: exists and is not a folder (the benchmark writes three files into a folder)")
    out.mkdir(parents=True, exist_ok=True)
    summary = summarise(folds) if summary is None else summary
    paths = [out / "folds.csv", out / "summary.csv", out / "summary.md"]
    with atomic_write(paths[0], "w", newline="", encoding="utf-8") as fh:
        spreadsheet_safe(folds).to_csv(fh, index=False, float_format="%.6g")
    with atomic_write(paths[1], "w", newline="", encoding="utf-8") as fh:
        spreadsheet_safe(summary).to_csv(fh, index=False, float_format="%.6g")
    with atomic_write(paths[2], "w", encoding="utf-8") as fh:
        fh.write(summary_markdown(summary))
    return paths
