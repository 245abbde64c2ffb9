"""Seconds per configuration: a papermill sweep of a real notebook vs the in-process grid, on the same grid.

Run:  python benchmarks/bench_sweep.py [--notebook notebooks/05_motion_only.ipynb] [--jobs 2] [--skip-notebook]
      [--skip-dask]

The grid is tolerance × number of time groups (2 × 2 points).  At every point the notebook
(05_motion_only, §3.1) fits and evaluates the motion-only model with two velocity resolutions (3.1a, 3.1b)
in two decoding variants ("paper", "forcelfd") on the paper's held-out trial, draws its figures and writes
its record; the in-process path evaluates the same four configurations per point with
``forcelfd.evaluation.grids.grid`` (no kernel, no figures).  The leave-one-out row shows what one configuration costs
with the 30-fold protocol of the sensitivity analysis (notebook 11).  The Dask rows run the same in-process grid
through joblib's dask backend on a local cluster of ``--jobs`` worker processes (cluster start-up excluded; it
is printed separately), when dask and distributed are installed.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from forcelfd import load_demonstrations
from forcelfd.core.paths import repo_root
from forcelfd.evaluation.experiments import EXPERIMENTS, VARIANTS
from forcelfd.evaluation.grids import grid
from forcelfd.tooling.sweep import notebook_sweep

GRID = {"tolerance": [0.005, 0.01], "n_time_groups": [None, 20]}


def _clear_cache() -> None:
    """Nothing to clear: every grid() call memoises key points in its own fresh KeypointCache."""


def _cold(scheduler: str | None) -> None:
    """Every measurement starts without memoised key points (no row profits from an earlier one): the cache of
    this process is cleared, joblib's worker processes are restarted, Dask workers clear theirs."""
    from joblib.externals.loky import get_reusable_executor

    _clear_cache()
    get_reusable_executor().shutdown(wait=True)
    if scheduler is not None:
        import distributed

        with distributed.Client(scheduler) as client:
            client.run(_clear_cache)


def in_process(demos, n_jobs: int, protocol: str = "paper", max_folds: int | None = None,
               scheduler: str | None = None) -> float:
    """Wall seconds for the grid × both 3.1 resolutions × both variants."""
    res = [EXPERIMENTS["3.1a"].config.resolution, EXPERIMENTS["3.1b"].config.resolution]
    _cold(scheduler)
    t0 = time.perf_counter()
    for variant in VARIANTS:
        base = EXPERIMENTS["3.1b"].config.replace(**VARIANTS[variant])
        df = grid(demos, {**GRID, "resolution": res}, base=base, protocol=protocol, n_jobs=n_jobs,
                  max_folds=max_folds, scheduler=scheduler)
        assert (df["status"] == "ok").all(), df[df["status"] != "ok"]
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--notebook", default=str(repo_root() / "notebooks" / "05_motion_only.ipynb"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--skip-notebook", action="store_true")
    ap.add_argument("--skip-dask", action="store_true")
    args = ap.parse_args()

    n_points = len(GRID["tolerance"]) * len(GRID["n_time_groups"])
    demos = load_demonstrations(repo_root() / "data" / "raw")
    rows: list[tuple[str, float]] = []
    if not args.skip_notebook:
        for jobs in sorted({1, args.jobs}):
            with tempfile.TemporaryDirectory() as tmp:
                t0 = time.perf_counter()
                df = notebook_sweep(args.notebook, GRID, Path(tmp) / "sweep", jobs=jobs, progress=False)
                wall = time.perf_counter() - t0
            if (df["status"] != "ok").any():
                raise SystemExit(f"notebook runs failed:\n{df[['run', 'status', 'ename', 'evalue']]}")
            rows.append((f"notebook sweep ({Path(args.notebook).stem}, jobs={jobs})", wall / n_points))
    for n_jobs in sorted({1, args.jobs}):
        rows.append((f"in-process grid, paper protocol (n_jobs={n_jobs})", in_process(demos, n_jobs) / n_points))
    for n_jobs in sorted({1, args.jobs}):
        rows.append((f"in-process grid, 30-fold leave-one-out (n_jobs={n_jobs})",
                     in_process(demos, n_jobs, "loo") / n_points))
    if not args.skip_dask:
        try:
            import distributed
        except ImportError:
            print("dask/distributed not installed: no Dask rows")
        else:
            t0 = time.perf_counter()
            with distributed.LocalCluster(n_workers=args.jobs, threads_per_worker=1, processes=True,
                                          dashboard_address=None) as cluster:
                print(f"local Dask cluster ({args.jobs} worker processes) started in {time.perf_counter() - t0:.1f} s")
                address = cluster.scheduler_address
                rows.append((f"in-process grid on Dask, paper protocol ({args.jobs} workers)",
                             in_process(demos, 1, scheduler=address) / n_points))
                rows.append((f"in-process grid on Dask, 30-fold leave-one-out ({args.jobs} workers)",
                             in_process(demos, 1, "loo", scheduler=address) / n_points))

    ref = min(s for c, s in rows if c.startswith("in-process grid, paper"))
    width = max(len(c) for c, _ in rows)
    print(f"grid: {GRID} ({n_points} points; each point = 2 resolutions x 2 variants)")
    print(f"{'case':<{width}}  s/grid point  ratio")
    for case, sec in rows:
        print(f"{case:<{width}}  {sec:12.3f}  {sec / ref:5.1f}x")


if __name__ == "__main__":
    main()
