"""Parallel mapping for sweeps, grids and benchmarks: joblib processes, or a Dask cluster through joblib.

Results come back in task order whatever the backend, so the numbers never depend on the number of workers.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator, Sequence

from .errors import ForceLfDError

__all__ = ["DASK_CONNECT_TIMEOUT", "SCHEDULER_SCHEMES", "check_scheduler_address", "dask_client", "parallel_map"]

#: The transports a Dask scheduler address may name (distributed's comm schemes over a network).
SCHEDULER_SCHEMES: tuple[str, ...] = ("tcp", "tls", "ws", "wss", "ucx")

#: How long to try to reach a Dask scheduler given by address before giving up.
DASK_CONNECT_TIMEOUT = "10s"


def check_scheduler_address(address: object) -> str:
    """A Dask scheduler address checked before any work: ``[SCHEME://]HOST:PORT`` with SCHEME one of
    :data:`SCHEDULER_SCHEMES` (default ``tcp``) and a port 1-65535, or an in-process ``inproc://...``; returns it
    as given.

    Raises
    ------
    ForceLfDError
        In one line, naming the address and what was expected (``not an address``, ``file:///etc/passwd``).
    """
    import re

    text = str(address).strip()
    if re.fullmatch(r"inproc://\S+", text):  # a cluster in this process (distributed's LocalCluster(processes=False))
        return text
    expected = (f"expected [SCHEME://]HOST:PORT with SCHEME one of {', '.join(SCHEDULER_SCHEMES)}, e.g. "
                "tcp://127.0.0.1:8786")
    m = re.fullmatch(r"(?:(?P<scheme>[a-z]+)://)?(?P<host>\[[0-9a-fA-F:.]+\]|[A-Za-z0-9_.-]+):(?P<port>[0-9]{1,5})",
                     text)
    if m is None:
        raise ForceLfDError(f"--scheduler {text!r}: not a scheduler address; {expected}")
    if m.group("scheme") and m.group("scheme") not in SCHEDULER_SCHEMES:
        raise ForceLfDError(f"--scheduler {text!r}: unknown scheme {m.group('scheme')!r}; {expected}")
    if not 1 <= int(m.group("port")) <= 65535:
        raise ForceLfDError(f"--scheduler {text!r}: port {m.group('port')} is not in 1-65535")
    return text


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
        address = check_scheduler_address(scheduler)
        try:
            client = distributed.Client(address, timeout=DASK_CONNECT_TIMEOUT)
        except (OSError, ValueError, TypeError, MemoryError, OverflowError) as exc:
            # an endpoint that answers but is not a Dask scheduler sends bytes the protocol reads as sizes:
            # distributed then tries to allocate them (MemoryError) or fails to decode them
            why = "the endpoint does not speak Dask's protocol" if isinstance(exc, MemoryError | OverflowError) \
                else str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise ForceLfDError(f"cannot connect to the Dask scheduler {address}: {why}") from None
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
