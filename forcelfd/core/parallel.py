"""Parallel mapping for sweeps, grids and benchmarks: joblib processes, or a Dask cluster through joblib.

Results come back in task order whatever the backend, so the numbers never depend on the number of workers.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator, Sequence

from .errors import ForceLfDError

__all__ = ["DASK_CONNECT_TIMEOUT", "dask_client", "parallel_map"]

#: How long to try to reach a Dask scheduler given by address before giving up.
DASK_CONNECT_TIMEOUT = "10s"


@contextlib.contextmanager
def dask_client(scheduler: object = None, n_workers: int | None = None) -> Iterator[object]:
    """A ``distributed.Client``: ``scheduler`` (an address or a Client), the current one, or a local cluster."""
    try:
        import distributed
    except ImportError:
        raise ForceLfDError(
            "running on a Dask cluster needs dask and distributed: pip install 'dask[distributed]'"
        ) from None
    if isinstance(scheduler, distributed.Client):
        yield scheduler
        return
    if scheduler is not None:
        try:
            client = distributed.Client(str(scheduler), timeout=DASK_CONNECT_TIMEOUT)
        except OSError as exc:
            raise ForceLfDError(f"cannot connect to the Dask scheduler {scheduler}: {exc}") from None
        try:
            yield client
        finally:
            client.close()
        return
    try:
        current = distributed.get_client()
    except ValueError:  # no client yet
        current = None
    if current is not None:
        yield current
        return
    with distributed.LocalCluster(n_workers=n_workers or os.cpu_count() or 1, threads_per_worker=1,
                                  processes=True, dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        yield client


def parallel_map(func, tasks: Sequence[tuple], *, n_jobs: int, backend: str | None, scheduler: object,
                progress: bool, desc: str) -> Iterator:
    """``func(*task)`` for every task, in order, with joblib (a Dask cluster for backend 'dask' or a scheduler)."""
    from joblib import Parallel, delayed, parallel_config
    from tqdm import tqdm

    def run(parallel_kwargs: dict) -> Iterator:
        calls = (delayed(func)(*t) for t in tasks)
        results = Parallel(return_as="generator", **parallel_kwargs)(calls)
        yield from tqdm(results, total=len(tasks), desc=desc, disable=not progress)

    if backend == "dask" or scheduler is not None:
        with dask_client(scheduler, n_workers=n_jobs if n_jobs > 0 else None), parallel_config(backend="dask"):
            yield from run({"n_jobs": -1 if n_jobs in (1, None) else n_jobs})
    elif n_jobs == 1 and backend is None:
        yield from tqdm((func(*t) for t in tasks), total=len(tasks), desc=desc, disable=not progress)
    else:
        yield from run({"n_jobs": n_jobs, **({"backend": backend} if backend else {})})
