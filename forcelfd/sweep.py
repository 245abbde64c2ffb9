"""Parameter sweeps: every combination of a grid, through a notebook (papermill) or through the package.

The paper tuned its tolerances and resolutions "empirically" and leaves a formal sensitivity analysis as
future work.  Two ways to sweep:

* :func:`notebook_sweep` runs a parameterised notebook once per combination of a grid with papermill.  The
  grid's names must be assigned in the notebook's cell tagged ``parameters``; every run gets its own output
  notebook ``<out>/<stem>__name=value__....ipynb`` and its own folder ``<out>/<stem>__name=value__.../`` that
  it receives as its ``out_dir`` (so its ``record.json`` lands there) and, below it, ``figures/`` as its
  ``figures_dir`` (a sweep never overwrites the repository's figures).  Runs go in parallel over ``jobs``
  processes; a failed run is recorded with its error and does not stop the others; each run ends by writing
  ``status.json`` in its folder (atomically), so re-running the same sweep skips what is done and an
  interrupted sweep resumes.  The numbers each run recorded are collected into ``<out>/summary.csv``.
* :func:`grid` evaluates every combination of :class:`~forcelfd.pipeline.PipelineConfig` parameters in
  process (thousands of configurations), on the paper's held-out trial or leave-one-out, in parallel with
  joblib, optionally on a Dask cluster (``scheduler="tcp://host:8786"``).

Grid keys of :func:`grid` are configuration fields (``"tolerance"``, ``"n_time_groups"``, ...) or dotted
keys for one magnitude's value: ``"weights.force"``, ``"resolution.position"``, ``"resolution.velocity.z"``
(one axis), ``"preprocess.filter_window"``.

>>> from forcelfd import load_demonstrations
>>> from forcelfd.sweep import grid
>>> demos = load_demonstrations("data/raw")
>>> df = grid(demos, {"tolerance": [0.005, 0.01], "resolution.position": [50, 100]}, protocol="loo",
...           aggregate=True, n_jobs=2)                                              # doctest: +SKIP
"""

from __future__ import annotations

import ast
import contextlib
import copy
import hashlib
import itertools
import json
import math
import os
import re
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import fields
from pathlib import Path

import numpy as np
import pandas as pd

from . import _json
from ._atomic import atomic_write
from .cache import KeypointCache
from .data import MAGNITUDES, Demonstration
from .errors import ForceLfDError
from .evaluation import Fold, cross_validate, paper_split
from .pipeline import ForceLfD, PipelineConfig
from .preprocess import PreprocessConfig, ensure_preprocessed
from .presets import EXPERIMENTS

__all__ = [
    "expand_grid",
    "grid",
    "main_sweep",
    "notebook_parameters",
    "notebook_sweep",
    "oat_summary",
    "one_at_a_time",
    "parameter_effects",
    "plot_heatmap",
    "plot_oat",
    "read_grid",
    "run_name",
]

#: Parameters a notebook sweep sets itself for every run (each run's own folders).
RESERVED_PARAMETERS = ("out_dir", "figures_dir")
STATUS_FILE = "status.json"
#: How long to try to reach a Dask scheduler given by address before giving up.
DASK_CONNECT_TIMEOUT = "10s"
SUMMARY_FILE = "summary.csv"
_MAX_NAME = 180
#: Most combinations a grid may have (counted before any is built: 1000 x 1000 x 1000 values once took 5.7 GB
#: before failing).  Every combination is a notebook run or a full evaluation, seconds to minutes each, so this
#: is far beyond a useful sweep; split a larger one, or use :func:`one_at_a_time` (its runs add, not multiply).
MAX_GRID_RUNS = 10_000


# ----------------------------------------------------------------------------------------------------------
# shared helpers
# ----------------------------------------------------------------------------------------------------------


def _check_grid(grid: Mapping[str, Sequence], cartesian: bool = True) -> dict[str, list]:
    """The grid as ``{name: list of values}``; with ``cartesian``, refuse more than MAX_GRID_RUNS combinations."""
    if not isinstance(grid, Mapping):
        raise ForceLfDError(f"a grid must map parameter names to lists of values, got {type(grid).__name__}")
    out = {}
    for k, v in grid.items():
        if not isinstance(k, str) or not k:
            raise ForceLfDError(f"grid: parameter names must be non-empty strings, got {k!r}")
        if isinstance(v, str | bytes) or not isinstance(v, Sequence):
            raise ForceLfDError(f"grid: {k} must be a list of values, got {v!r}")
        if len(v) == 0:
            raise ForceLfDError(f"grid: {k} has no values")
        if cartesian and len(v) > MAX_GRID_RUNS:
            raise ForceLfDError(f"grid: {k} has {len(v):,} values; a grid may have at most {MAX_GRID_RUNS:,} "
                                "combinations")
        out[k] = list(v)
    n_runs = math.prod(len(v) for v in out.values())
    if cartesian and n_runs > MAX_GRID_RUNS:
        sizes = " x ".join(f"{len(v):,}" for v in out.values())
        raise ForceLfDError(f"grid: {sizes} = {n_runs:,} combinations; at most {MAX_GRID_RUNS:,} are allowed "
                            "(split the sweep, or vary one parameter at a time)")
    return out


def _combinations(grid: Mapping[str, list]) -> list[dict]:
    keys = list(grid)
    return [dict(zip(keys, values, strict=True)) for values in itertools.product(*(grid[k] for k in keys))]


def _jsonable(v: object) -> object:
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.floating):
        return float(v)
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, Mapping):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_jsonable(x) for x in v]
    return v


def _is_scalar(v: object) -> bool:
    return v is None or isinstance(v, bool | int | float | str | np.integer | np.floating | np.bool_)


def _cell_value(v: object) -> object:
    """A parameter value as a DataFrame cell: scalars as they are, anything else as compact JSON."""
    return v if _is_scalar(v) else json.dumps(_jsonable(v), separators=(",", ":"))


def _value_text(v: object) -> str:
    if isinstance(v, float | np.floating):
        return repr(float(v))
    if _is_scalar(v):
        return str(v)
    return json.dumps(_jsonable(v), separators=(",", ":"))


def run_name(stem: str, parameters: Mapping[str, object]) -> str:
    """The file-name-safe name of one run, e.g. ``05_motion_only__tolerance=0.01__vel_res=20``.

    Characters other than letters, digits and ``._=+-`` become ``_``; a name longer than 180 characters is
    cut and ends with a hash of the exact parameters, so it stays unique.
    """
    parts = [stem] + [f"{k}={_value_text(v)}" for k, v in parameters.items()]
    name = re.sub(r"[^A-Za-z0-9._=+-]+", "_", "__".join(parts)).lstrip(".") or "run"
    if len(name) > _MAX_NAME:
        digest = hashlib.sha1(json.dumps(_jsonable(dict(parameters)), sort_keys=True).encode()).hexdigest()[:10]
        name = f"{name[: _MAX_NAME - 12]}__{digest}"
    return name


def _flatten(record: Mapping, prefix: str = "") -> dict[str, object]:
    """Scalar entries of a (nested) record, nested keys joined with dots; lists and other values skipped."""
    out: dict[str, object] = {}
    for k, v in record.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(_flatten(v, key + "."))
        elif _is_scalar(v):
            out[key] = v
    return out


def _write_json(path: Path, data: Mapping) -> None:
    with atomic_write(path, "w", encoding="utf-8") as fh:
        json.dump(_jsonable(data), fh, indent=2, sort_keys=True)
        fh.write("\n")


def _write_csv(df: pd.DataFrame, path: Path) -> None:
    with atomic_write(path, "w", newline="", encoding="utf-8") as fh:
        df.to_csv(fh, index=False)


@contextlib.contextmanager
def _dask_client(scheduler: object = None, n_workers: int | None = None) -> Iterator[object]:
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


def _joblib_map(func, tasks: Sequence[tuple], *, n_jobs: int, backend: str | None, scheduler: object,
                progress: bool, desc: str) -> Iterator:
    """``func(*task)`` for every task, in order, with joblib (a Dask cluster for backend 'dask' or a scheduler)."""
    from joblib import Parallel, delayed, parallel_config
    from tqdm import tqdm

    def run(parallel_kwargs: dict) -> Iterator:
        calls = (delayed(func)(*t) for t in tasks)
        results = Parallel(return_as="generator", **parallel_kwargs)(calls)
        yield from tqdm(results, total=len(tasks), desc=desc, disable=not progress)

    if backend == "dask" or scheduler is not None:
        with _dask_client(scheduler, n_workers=n_jobs if n_jobs > 0 else None), parallel_config(backend="dask"):
            yield from run({"n_jobs": -1 if n_jobs in (1, None) else n_jobs})
    elif n_jobs == 1 and backend is None:
        yield from tqdm((func(*t) for t in tasks), total=len(tasks), desc=desc, disable=not progress)
    else:
        yield from run({"n_jobs": n_jobs, **({"backend": backend} if backend else {})})


# ----------------------------------------------------------------------------------------------------------
# notebook sweeps (papermill)
# ----------------------------------------------------------------------------------------------------------


def _read_notebook(notebook: str | os.PathLike[str]):
    import nbformat

    path = Path(notebook)
    if not path.is_file():
        raise ForceLfDError(f"{path}: notebook not found")
    try:
        return nbformat.read(path, as_version=4)
    except Exception as exc:  # nbformat/json errors of a damaged file: one clear message
        raise ForceLfDError(f"{path}: not a readable notebook ({type(exc).__name__}: {exc})") from None


def notebook_parameters(notebook: str | os.PathLike[str]) -> dict[str, object]:
    """The names assigned in a notebook's cell tagged ``parameters``, with their default values.

    The cell is parsed with :mod:`ast` (IPython magics and shell lines are ignored); a default that is not a
    literal is given as its source text.

    Raises
    ------
    ForceLfDError
        No cell is tagged ``parameters``, or it is not valid Python.
    """
    nb = _read_notebook(notebook)
    cells = [c for c in nb.cells if c.cell_type == "code" and "parameters" in c.get("metadata", {}).get("tags", [])]
    if not cells:
        raise ForceLfDError(f"{notebook}: no code cell is tagged 'parameters'")
    out: dict[str, object] = {}
    for cell in cells:
        source = "\n".join("" if line.lstrip().startswith(("%", "!")) else line for line in cell.source.splitlines())
        try:
            tree = ast.parse(source)
        except SyntaxError as exc:
            raise ForceLfDError(f"{notebook}: the parameters cell is not valid Python (line {exc.lineno})") from None
        for node in tree.body:
            if isinstance(node, ast.Assign):
                targets, value = node.targets, node.value
            elif isinstance(node, ast.AnnAssign) and node.value is not None:
                targets, value = [node.target], node.value
            else:
                continue
            for t in targets:
                if isinstance(t, ast.Name):
                    out[t.id] = _default(source, value)
                elif isinstance(t, ast.Tuple | ast.List):  # a, b = 1, 2
                    values = value.elts if isinstance(value, ast.Tuple | ast.List) else []
                    for i, e in enumerate(t.elts):
                        if isinstance(e, ast.Name):
                            out[e.id] = _default(source, values[i]) if len(values) == len(t.elts) else None
    return out


def _default(source: str, node: ast.AST) -> object:
    try:
        return ast.literal_eval(node)
    except (ValueError, SyntaxError, TypeError):
        return ast.get_source_segment(source, node)


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _params_key(parameters: Mapping) -> str:
    return json.dumps(_jsonable(dict(parameters)), sort_keys=True)


@contextlib.contextmanager
def _quiet_papermill() -> Iterator[None]:
    """Silence papermill's warnings during a run: the sweep has checked the parameter names itself (with
    :mod:`ast`), while papermill's own line parser warns "Unable to parse line" / "Passed unknown parameter"
    for valid assignments whose comments hold quotes.  Errors still reach the log."""
    import logging

    loggers = [logging.getLogger(n) for n in ("papermill", "papermill.translators")]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.ERROR)
    try:
        yield
    finally:
        for lg, level in zip(loggers, levels, strict=True):
            lg.setLevel(level)


def _in_own_thread(func, *args, **kwargs):
    """``func(*args, **kwargs)`` in a new thread with its own asyncio event loop; its result or its exception.

    papermill (nbclient) runs the kernel's coroutines on the calling thread's event loop.  The worker threads of
    a Dask worker may share or inherit a loop that is already running ("This event loop is already running"),
    so off the main thread every run gets a fresh thread and a fresh loop.
    """
    import asyncio
    import threading
    import uuid

    outcome: dict[str, object] = {}

    def target() -> None:
        loop = asyncio.new_event_loop()
        asyncio.set_event_loop(loop)
        try:
            outcome["value"] = func(*args, **kwargs)
        except BaseException as exc:  # re-raised in the calling thread
            outcome["error"] = exc
        finally:
            asyncio.set_event_loop(None)
            loop.close()

    thread = threading.Thread(target=target, name=f"forcelfd-sweep-{uuid.uuid4().hex[:8]}", daemon=True)
    thread.start()
    thread.join()
    if "error" in outcome:
        raise outcome["error"]
    return outcome.get("value")


def _run_notebook(task: Mapping) -> dict:
    """Execute one run of a notebook sweep and write its status file (also when it fails)."""
    import threading

    import papermill as pm
    from papermill.exceptions import PapermillExecutionError

    run_dir = Path(task["run_dir"])
    run_dir.mkdir(parents=True, exist_ok=True)
    status = {
        "run": task["run"],
        "notebook": task["notebook"],
        "notebook_sha256": task["notebook_sha256"],
        "output": task["output"],
        "parameters": task["parameters"],
        "key": task["key"],
        "started": time.strftime("%Y-%m-%dT%H:%M:%S"),
        "ename": None,
        "evalue": None,
        "cell": None,
    }
    t0 = time.perf_counter()
    try:
        run = pm.execute_notebook if threading.current_thread() is threading.main_thread() else \
            (lambda *a, **k: _in_own_thread(pm.execute_notebook, *a, **k))
        with _quiet_papermill():
            run(task["notebook"], task["output"], parameters=task["injected"], cwd=str(Path(task["notebook"]).parent),
                progress_bar=False, kernel_name=task.get("kernel_name"), log_output=False)
        status["status"] = "ok"
    except PapermillExecutionError as exc:
        from .reproduce import _source_cell_index  # the source notebook's index, as forcelfd reproduce and nbval

        status.update(status="failed", ename=exc.ename, evalue=str(exc.evalue),
                      cell=_source_cell_index(Path(task["output"]), int(exc.cell_index)))
    except Exception as exc:  # a kernel that died or never started: record it, let the other runs go on
        status.update(status="failed", ename=type(exc).__name__, evalue=str(exc))
    status["seconds"] = time.perf_counter() - t0
    _write_json(run_dir / STATUS_FILE, status)
    return status


def _read_status(path: Path) -> dict | None:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def notebook_sweep(
    notebook: str | os.PathLike[str],
    grid: Mapping[str, Sequence],
    out_dir: str | os.PathLike[str],
    jobs: int = 1,
    progress: bool = True,
    *,
    parameters: Mapping[str, object] | None = None,
    scheduler: object = None,
    kernel_name: str | None = None,
    record: str = "record.json",
    force: bool = False,
) -> pd.DataFrame:
    """Run a notebook once per combination of a grid with papermill; collect the runs' records.

    Parameters
    ----------
    notebook : path-like
        A notebook with a code cell tagged ``parameters``.
    grid : mapping of str to list
        Parameter name → values; every combination is one run.  Names must be assigned in the parameters
        cell; ``out_dir`` and ``figures_dir`` are set by the sweep and cannot be swept.
    out_dir : path-like
        The sweep's folder: ``<run>.ipynb`` (executed notebooks), ``<run>/`` (each run's ``out_dir``, with its
        ``record.json``, ``status.json`` and ``figures/``) and ``summary.csv``.
    jobs : int
        Runs in parallel (processes; each run also starts its own kernel).
    progress : bool
        A tqdm progress bar.
    parameters : mapping, optional
        Fixed parameters given to every run (also checked against the parameters cell).
    scheduler : str or distributed.Client, optional
        Run on a Dask cluster instead (its workers must see the same file system).
    kernel_name : str, optional
        Jupyter kernel (default: the notebook's).
    record : str
        The JSON file each run writes in its ``out_dir`` whose scalars are collected.
    force : bool
        Re-run every combination, including those completed before.

    Returns
    -------
    DataFrame
        One row per run, in grid order: ``run``, the swept parameters, ``status`` (``"ok"``/``"failed"``),
        ``seconds``, ``resumed`` (completed by an earlier call and skipped), ``ename``, ``evalue``, ``cell``
        (the failing cell's index), the record's scalars (nested keys joined with dots; a key equal to a
        parameter's or to one of these columns is prefixed ``record.``) and ``output`` (the executed notebook).
        The same table is written to ``<out_dir>/summary.csv``.

    Raises
    ------
    ForceLfDError
        Before anything runs: the notebook is missing or has no parameters cell, the grid names a parameter
        the notebook does not define (the message lists the valid ones) or one the sweep sets itself.

    Notes
    -----
    A run is skipped when its ``status.json`` says ``"ok"`` for the same parameters and the same notebook
    (SHA-256) and its executed notebook exists; failed runs are tried again.  Delete a run's ``status.json``
    to re-run it.
    """
    src = Path(notebook).resolve()
    grid = _check_grid(grid)
    valid = notebook_parameters(src)
    fixed = dict(parameters or {})
    for name in [*grid, *fixed]:
        if name not in valid:
            raise ForceLfDError(
                f"{src.name}: unknown parameter {name!r}; the parameters cell defines {', '.join(valid) or 'nothing'}"
            )
        if name in RESERVED_PARAMETERS:
            raise ForceLfDError(f"{name} is set by the sweep for every run (its own folder); it cannot be swept")
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ForceLfDError(f"jobs must be a positive integer, got {jobs!r}")
    out = Path(out_dir).resolve()
    out.mkdir(parents=True, exist_ok=True)
    digest = _sha256(src)

    tasks, names = [], set()
    for combo in _combinations(grid):
        name = run_name(src.stem, combo)
        if name in names:  # two values that sanitise alike: keep both runs apart
            name = f"{name}__{hashlib.sha1(_params_key(combo).encode()).hexdigest()[:10]}"
        names.add(name)
        run_dir = out / name
        injected = {**fixed, **combo}
        if "out_dir" in valid:
            injected["out_dir"] = str(run_dir)
        if "figures_dir" in valid:
            injected["figures_dir"] = str(run_dir / "figures")
        tasks.append({
            "run": name, "parameters": _jsonable(combo), "key": _params_key(injected), "injected": _jsonable(injected),
            "notebook": str(src), "notebook_sha256": digest, "run_dir": str(run_dir),
            "output": str(out / f"{name}.ipynb"), "kernel_name": kernel_name,
        })

    statuses: dict[str, dict] = {}
    pending = []
    for t in tasks:
        old = None if force else _read_status(Path(t["run_dir"]) / STATUS_FILE)
        if (old and old.get("status") == "ok" and old.get("key") == t["key"]
                and old.get("notebook_sha256") == digest and Path(t["output"]).is_file()):
            statuses[t["run"]] = {**old, "resumed": True}
        else:
            pending.append(t)

    if pending:
        if scheduler is not None:
            for s in _joblib_map(_run_notebook, [(t,) for t in pending], n_jobs=jobs, backend="dask",
                                 scheduler=scheduler, progress=progress, desc=src.stem):
                statuses[s["run"]] = s
        elif jobs == 1:
            from tqdm import tqdm

            for t in tqdm(pending, desc=src.stem, unit="run", disable=not progress):
                statuses[t["run"]] = _run_notebook(t)
        else:
            statuses.update(_pool_map(pending, jobs, progress, src.stem))

    df = _summary(tasks, statuses, grid, record)
    _write_csv(df, out / SUMMARY_FILE)
    return df


def _pool_map(pending: Sequence[dict], jobs: int, progress: bool, desc: str) -> dict[str, dict]:
    from concurrent.futures import ProcessPoolExecutor, as_completed

    from tqdm import tqdm

    done: dict[str, dict] = {}
    with ProcessPoolExecutor(max_workers=min(jobs, len(pending))) as pool:
        futures = {pool.submit(_run_notebook, t): t for t in pending}
        try:
            for fut in tqdm(as_completed(futures), total=len(futures), desc=desc, unit="run", disable=not progress):
                t = futures[fut]
                try:
                    done[t["run"]] = fut.result()
                except Exception as exc:  # the worker process itself died: record it like a failed run
                    s = {"run": t["run"], "status": "failed", "ename": type(exc).__name__, "evalue": str(exc),
                         "cell": None, "seconds": float("nan"), "output": t["output"], "key": t["key"]}
                    _write_json(Path(t["run_dir"]) / STATUS_FILE, s)
                    done[t["run"]] = s
        except BaseException:
            pool.shutdown(wait=True, cancel_futures=True)
            raise
    return done


def _summary(tasks: Sequence[dict], statuses: Mapping[str, dict], grid: Mapping[str, list],
             record: str) -> pd.DataFrame:
    meta = ("run", "status", "seconds", "resumed", "ename", "evalue", "cell", "output")
    taken = set(meta) | set(grid)
    rows = []
    for t in tasks:
        s = statuses[t["run"]]
        row: dict[str, object] = {"run": t["run"]}
        row.update({k: _cell_value(v) for k, v in t["parameters"].items()})
        row.update(status=s.get("status", "failed"), seconds=s.get("seconds", float("nan")),
                   resumed=bool(s.get("resumed", False)), ename=s.get("ename"), evalue=s.get("evalue"),
                   cell=s.get("cell"))
        rec_path = Path(t["run_dir"]) / record
        if row["status"] == "ok" and rec_path.is_file():
            try:
                rec = json.loads(rec_path.read_text(encoding="utf-8"))
            except ValueError:
                rec = {}
            if isinstance(rec, Mapping):
                for k, v in _flatten(rec).items():
                    row[f"record.{k}" if k in taken else k] = v
        row["output"] = t["output"]
        rows.append(row)
    df = pd.DataFrame(rows)
    order = ["run", *grid, "status", "seconds", "resumed", "ename", "evalue", "cell"]
    rest = [c for c in df.columns if c not in order and c != "output"]
    return df[order + rest + ["output"]]


def read_grid(path: str | os.PathLike[str]) -> dict[str, list]:
    """A grid from a JSON file: an object mapping parameter names to lists of values."""
    path = Path(path)
    if not path.is_file():
        raise ForceLfDError(f"{path}: grid file not found")
    try:
        data = _json.loads(path.read_text(encoding="utf-8-sig"), str(path))  # a byte-order mark is fine
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ForceLfDError(f"{path}: not a JSON grid ({exc})") from None
    try:
        return _check_grid(data)
    except ForceLfDError as exc:
        raise ForceLfDError(f"{path}: {exc}") from None


def main_sweep(notebook: str | os.PathLike[str], grid_path: str | os.PathLike[str], out: str | os.PathLike[str],
               jobs: int = 1, scheduler: str | None = None) -> int:
    """``forcelfd sweep NOTEBOOK --grid GRID.json --out DIR [--jobs N] [--scheduler ADDRESS]``.

    Runs :func:`notebook_sweep`, prints one line per run and where the summary is.  Returns the exit status:
    0 when every run succeeded, 1 when some failed (their errors are in the summary).  Bad input raises
    :class:`ForceLfDError` before anything runs.
    """
    import sys

    df = notebook_sweep(notebook, read_grid(grid_path), out, jobs=jobs, scheduler=scheduler or None,
                        progress=sys.stderr.isatty())
    for row in df.itertuples(index=False):
        cell = f"cell {int(row.cell)}: " if pd.notna(row.cell) else ""  # a float column when some runs are ok
        extra = "" if row.status == "ok" else f": {cell}{row.ename}: {str(row.evalue).splitlines()[0]}"
        note = " (done before)" if row.resumed else ""
        print(f"{row.status:6s} {row.seconds:7.1f} s  {row.run}{note}{extra}")
    failed = int((df["status"] != "ok").sum())
    print(f"{len(df) - failed}/{len(df)} runs ok; summary: {Path(out) / SUMMARY_FILE}")
    return 1 if failed else 0


# ----------------------------------------------------------------------------------------------------------
# in-process sweeps of PipelineConfig
# ----------------------------------------------------------------------------------------------------------


def _axis_index(magnitude: str, axis: str) -> int | None:
    cols = MAGNITUDES[magnitude]
    for i, c in enumerate(cols):
        if axis in (c, c[-1], str(i)):
            return i
    return None


def _valid_keys() -> str:
    top = sorted(f.name for f in fields(PipelineConfig))
    return (f"{', '.join(top)}; or weights.<magnitude>, resolution.<magnitude>, resolution.<magnitude>.<axis> "
            f"(x, y, z), preprocess.<{'|'.join(f.name for f in fields(PreprocessConfig))}> "
            f"with magnitude one of {', '.join(MAGNITUDES)}")


def _check_key(key: str) -> None:
    top = {f.name for f in fields(PipelineConfig)}
    parts = key.split(".")
    ok = False
    if len(parts) == 1:
        ok = key in top
    elif parts[0] == "weights" and len(parts) == 2:
        ok = parts[1] in MAGNITUDES
    elif parts[0] == "resolution" and len(parts) in (2, 3):
        ok = parts[1] in MAGNITUDES and (len(parts) == 2 or _axis_index(parts[1], parts[2]) is not None)
    elif parts[0] == "preprocess" and len(parts) == 2:
        ok = parts[1] in {f.name for f in fields(PreprocessConfig)}
    if not ok:
        raise ForceLfDError(f"grid: unknown parameter {key!r}; expected one of {_valid_keys()}")


def _apply(d: dict, key: str, value: object) -> None:
    parts = key.split(".")
    if len(parts) == 1:
        d[key] = copy.deepcopy(value)
    elif parts[0] == "resolution" and len(parts) == 3:
        mag, axis = parts[1], _axis_index(parts[1], parts[2])
        cur = d["resolution"].get(mag, 1)
        vals = list(cur) if isinstance(cur, list | tuple) else [cur] * len(MAGNITUDES[mag])
        vals += [vals[-1]] * (len(MAGNITUDES[mag]) - len(vals))
        vals[axis] = value
        d["resolution"][mag] = vals
    else:
        d[parts[0]] = {**dict(d.get(parts[0]) or {}), parts[1]: copy.deepcopy(value)}


def expand_grid(grid: Mapping[str, Sequence], base: PipelineConfig | None = None) -> list[tuple[dict, PipelineConfig]]:
    """Every combination of a grid as ``(parameters, PipelineConfig)`` pairs, in grid order.

    Keys are :class:`PipelineConfig` fields or dotted keys (``"weights.force"``, ``"resolution.position"``,
    ``"resolution.velocity.z"``, ``"preprocess.filter_window"``); whole-field keys are applied before dotted
    ones.  Every configuration is validated here, so a bad key or value fails before anything runs.

    >>> [c.resolution["position"] for _, c in expand_grid({"resolution.position": [50, 100]})]
    [50, 100]
    """
    grid = _check_grid(grid)
    for key in grid:
        _check_key(key)
    base = base or PipelineConfig()
    if not isinstance(base, PipelineConfig):
        raise ForceLfDError(f"base must be a PipelineConfig, got {type(base).__name__}")
    base_dict = base.to_dict()
    keys = sorted(grid, key=lambda k: "." in k)  # stable: whole fields first
    out = []
    for combo in _combinations(grid):
        d = copy.deepcopy(base_dict)
        for k in keys:
            _apply(d, k, combo[k])
        try:
            cfg = PipelineConfig.from_dict(d)
        except ForceLfDError as exc:
            shown = ", ".join(f"{k}={v!r}" for k, v in combo.items())
            raise ForceLfDError(f"grid: configuration {shown}: {exc}") from None
        out.append((combo, cfg))
    return out


def _fold_indices(n: int, protocol: str, max_folds: int | None) -> list[int] | None:
    """Held-out trials of the leave-one-out folds (None for the paper's protocol: selected per dataset)."""
    if protocol == "paper":
        return None
    if protocol != "loo":
        raise ForceLfDError(f"unknown protocol {protocol!r}; expected 'paper' or 'loo'")
    if max_folds is None or max_folds >= n:
        return list(range(n))
    return [int(i) for i in np.unique(np.linspace(0, n - 1, max_folds).round().astype(int))]


_METRICS = ("rmse_mm", "rmse_euclidean_mm", "force_rmse_n", "n_keypoints", "generated_points", "n_states",
            "n_time_groups", "log_prob")


def _evaluate_config(config_id: int, cfg: PipelineConfig, demos: Sequence[Demonstration], folds: list[Fold],
                     errors: str, cache: KeypointCache) -> list[dict]:
    """The rows of one configuration on the engine: one per fold (a failing fold is a row with its error)."""
    from .experiments import fold_record

    try:
        df = cross_validate(ForceLfD(cfg), demos, split=folds, given="keypoint-times", config=cfg, cache=cache,
                            errors="record")
    except ForceLfDError as exc:
        if errors == "raise":
            raise
        return [{"config_id": config_id, "fold": f.index, "test_trial": demos[f.test].name, "status": "failed",
                 "error": f"ForceLfDError: {exc}", "seconds": 0.0} for f in folds]
    rows = []
    for r in df.to_dict("records"):
        row: dict[str, object] = {"config_id": config_id, "fold": r["fold"], "test_trial": r["test_trial"]}
        if r["error"]:
            if errors == "raise":
                raise ForceLfDError(f"configuration {config_id}, fold {r['fold']} (test {r['test_trial']}): "
                                    f"{r['error']}")
            row.update(status="failed", error=f"ForceLfDError: {r['error']}")
        else:
            rec = fold_record(r)
            rec["n_keypoints"] = rec.pop("train_keypoints_mean")
            row.update(status="ok", error=None, **rec)
        row["seconds"] = r["fit_seconds"] + (r.get("generate_seconds") or 0.0)
        rows.append(row)
    return rows


def _aggregate(df: pd.DataFrame, params: Sequence[str]) -> pd.DataFrame:
    rows = []
    for cid, g in df.groupby("config_id", sort=True):
        ok = g[g["status"] == "ok"]
        row = {"config_id": cid, **{p: g[p].iloc[0] for p in params}, "n": len(ok), "n_failed": len(g) - len(ok)}
        for m in _METRICS:
            if m in g.columns:
                v = pd.to_numeric(ok[m], errors="coerce")
                row[f"{m}_mean"] = float(v.mean()) if len(v) else math.nan
                row[f"{m}_std"] = float(v.std(ddof=1)) if len(v) > 1 else math.nan
        v = pd.to_numeric(ok.get("rmse_mm", pd.Series(dtype=float)), errors="coerce")
        row["rmse_mm_median"] = float(v.median()) if len(v) else math.nan
        row["rmse_mm_q25"] = float(v.quantile(0.25)) if len(v) else math.nan
        row["rmse_mm_q75"] = float(v.quantile(0.75)) if len(v) else math.nan
        row["seconds"] = float(g["seconds"].sum())
        row["error"] = next((e for e in g["error"] if e), None)
        rows.append(row)
    return pd.DataFrame(rows)


def grid(
    demos: Sequence[Demonstration],
    grid: Mapping[str, Sequence],
    base: PipelineConfig | None = None,
    protocol: str = "paper",
    n_jobs: int = 1,
    backend: str | None = None,
    scheduler: object = None,
    *,
    aggregate: bool = False,
    max_folds: int | None = None,
    errors: str = "record",
    progress: bool = False,
) -> pd.DataFrame:
    """Evaluate every combination of configuration parameters in process (joblib; optionally Dask).

    Each configuration is evaluated as :func:`forcelfd.experiments.evaluate` does (same folds, same rows),
    with the demonstrations preprocessed once per distinct preprocessing configuration and the
    simplification of each trial memoised across folds and configurations.

    Parameters
    ----------
    demos : sequence of Demonstration
        The dataset (raw as loaded, or preprocessed: then ``preprocess.*`` cannot be swept to other values).
    grid : mapping of str to list
        Parameter → values; keys as in :func:`expand_grid`.  An unknown key or invalid value is a
        :class:`ForceLfDError` before anything runs.
    base : PipelineConfig, optional
        The configuration the grid's values replace parameters of (default ``PipelineConfig()``).
    protocol : {"paper", "loo"}
        The paper's single held-out trial (selected once per dataset with §3.4's simplification) or leave-one-out.
    n_jobs : int
        joblib workers (``-1``: all cores).
    backend : str, optional
        joblib backend (``"loky"``, ``"threading"``, ``"dask"``, ...).
    scheduler : str or distributed.Client, optional
        A Dask scheduler address (``"tcp://host:8786"``): run on that cluster through joblib's dask backend.
        ``backend="dask"`` without a scheduler uses the current client or starts a local cluster.
    aggregate : bool
        One row per configuration with ``n`` (folds evaluated), ``n_failed``, ``<metric>_mean``,
        ``<metric>_std`` and the RMSE's median and quartiles, instead of one row per fold.
    max_folds : int, optional
        Leave-one-out on this many test trials only, evenly spaced over the dataset (a quicker estimate).
    errors : {"record", "raise"}
        A failing fold becomes a row with ``status="failed"`` and its ``error`` (default), or raises.
    progress : bool
        A tqdm progress bar over configurations.

    Returns
    -------
    DataFrame
        One row per (configuration, fold): ``config_id``, the grid's parameters (non-scalar values as JSON),
        ``fold``, ``test_trial``, ``status``, ``error``, ``rmse_mm``, ``rmse_euclidean_mm``, ``force_rmse_n``
        (when force is modelled), ``n_keypoints`` (mean key points per training trial), ``generated_points``,
        ``n_states``, ``n_time_groups``, ``log_prob``, ``seconds``; or aggregated (see ``aggregate``).
    """
    configs = expand_grid(grid, base)
    params = list(grid)
    df = _evaluate_many(demos, [cfg for _, cfg in configs], protocol=protocol, n_jobs=n_jobs, backend=backend,
                        scheduler=scheduler, max_folds=max_folds, errors=errors,
                        progress=progress)
    cells = pd.DataFrame([{p: _cell_value(combo[p]) for p in params} for combo, _ in configs])
    df = pd.concat([cells.iloc[df["config_id"].to_numpy()].reset_index(drop=True), df], axis=1)
    lead = ["config_id", *params, "fold", "test_trial", "status", "error"]
    df = df[lead + [c for c in df.columns if c not in lead]]
    return _aggregate(df, params) if aggregate else df


def _evaluate_many(
    demos: Sequence[Demonstration],
    configs: Sequence[PipelineConfig],
    *,
    protocol: str,
    n_jobs: int,
    backend: str | None,
    scheduler: object,
    max_folds: int | None,
    errors: str,
    progress: bool,
) -> pd.DataFrame:
    """Fold rows of every configuration (``config_id`` = position in ``configs``)."""
    if errors not in ("record", "raise"):
        raise ForceLfDError(f"errors must be 'record' or 'raise', got {errors!r}")
    if max_folds is not None and (isinstance(max_folds, bool) or not isinstance(max_folds, int) or max_folds < 1):
        raise ForceLfDError(f"max_folds must be a positive integer, got {max_folds!r}")
    if isinstance(n_jobs, bool) or not isinstance(n_jobs, int) or n_jobs == 0:
        raise ForceLfDError(f"n_jobs must be a non-zero integer, got {n_jobs!r}")
    demos = list(demos)
    if len(demos) < 2:
        raise ForceLfDError("a sweep needs at least 2 demonstrations")
    cache = KeypointCache()
    loo = _fold_indices(len(demos), protocol, max_folds)
    prepared: dict[PreprocessConfig, tuple[list[Demonstration], list[Fold]]] = {}
    tasks = []
    for cid, cfg in enumerate(configs):
        if cfg.preprocess not in prepared:
            pre = ensure_preprocessed(demos, cfg.preprocess, where="grid")
            if loo is None:  # the paper's test trial: selected once per dataset (§3.4's simplification)
                folds = paper_split(pre, EXPERIMENTS["3.4"].config.replace(preprocess=cfg.preprocess))
            else:
                folds = [Fold(k, i, tuple(j for j in range(len(pre)) if j != i)) for k, i in enumerate(loo)]
            prepared[cfg.preprocess] = (pre, folds)
        pre, folds = prepared[cfg.preprocess]
        tasks.append((cid, cfg, pre, folds, errors, cache))
    rows = []
    for result in _joblib_map(_evaluate_config, tasks, n_jobs=n_jobs, backend=backend, scheduler=scheduler,
                              progress=progress, desc="configurations"):
        rows.extend(result)
    df = pd.DataFrame(rows)
    for c in ("status", "error"):
        if c not in df.columns:
            df[c] = None
    return df


def _config_key(cfg: PipelineConfig) -> str:
    return json.dumps(cfg.to_dict(), sort_keys=True)


def one_at_a_time(
    demos: Sequence[Demonstration],
    parameters: Mapping[str, Sequence],
    base: PipelineConfig | None = None,
    protocol: str = "loo",
    n_jobs: int = 1,
    backend: str | None = None,
    scheduler: object = None,
    *,
    max_folds: int | None = None,
    errors: str = "record",
    progress: bool = False,
) -> pd.DataFrame:
    """Vary each parameter alone around ``base`` (a one-at-a-time sensitivity analysis); fold-level rows.

    Parameters
    ----------
    parameters : mapping of str to list
        Parameter (keys as in :func:`expand_grid`) → the values to try, each with every other parameter at
        ``base``.  All configurations, and ``base`` itself, are evaluated in one parallel batch; configurations
        that coincide (a value equal to the base's) are evaluated once.
    base, protocol, n_jobs, backend, scheduler, max_folds, errors, progress
        As in :func:`grid` (``protocol`` defaults to leave-one-out here).

    Returns
    -------
    DataFrame
        The fold rows of :func:`grid` with ``parameter`` (``"base"`` for the base configuration's own rows),
        ``value`` (non-scalar values as JSON), ``is_base`` (this configuration equals ``base``) and
        ``config_id`` (shared by coinciding configurations).  Summarise with :func:`oat_summary`.
    """
    base = base or PipelineConfig()
    grids = _check_grid(parameters, cartesian=False)
    items: list[tuple[str, object, PipelineConfig]] = [("base", None, base)]
    for key, values in grids.items():
        items += [(key, combo[key], cfg) for combo, cfg in expand_grid({key: values}, base)]
    unique: dict[str, int] = {}
    configs: list[PipelineConfig] = []
    ids = []
    for _, _, cfg in items:
        k = _config_key(cfg)
        if k not in unique:
            unique[k] = len(configs)
            configs.append(cfg)
        ids.append(unique[k])
    df = _evaluate_many(demos, configs, protocol=protocol, n_jobs=n_jobs, backend=backend, scheduler=scheduler,
                        max_folds=max_folds, errors=errors, progress=progress)
    by_config = {cid: g for cid, g in df.groupby("config_id", sort=False)}
    parts = []
    for (param, value, _), cid in zip(items, ids, strict=True):
        g = by_config[cid].copy()
        g.insert(0, "is_base", cid == 0)
        g.insert(0, "value", [_cell_value(value)] * len(g))
        g.insert(0, "parameter", param)
        parts.append(g)
    return pd.concat(parts, ignore_index=True)


def _q(v: pd.Series, q: float) -> float:
    return float(v.quantile(q)) if len(v) else math.nan


def oat_summary(rows: pd.DataFrame, metrics: Sequence[str] = ("rmse_mm", "n_keypoints", "n_states",
                                                                "n_time_groups")) -> pd.DataFrame:
    """Per (parameter, value) of :func:`one_at_a_time` rows: spread over folds and the paired change vs base.

    Returns
    -------
    DataFrame
        ``parameter, value, is_base, n, n_failed``; per metric ``<m>_mean, <m>_std, <m>_median, <m>_q25,
        <m>_q75``; and
        for the RMSE the paired difference with the base configuration on the same test trials:
        ``delta_rmse_mm`` (mean over the folds both evaluated), ``delta_rmse_se`` (its standard error) and
        ``delta_rmse_pct`` (``100 * delta / base mean``).  The base's own row (``parameter == "base"``) comes
        first.
    """
    base = rows[(rows["parameter"] == "base") & (rows["status"] == "ok")].set_index("test_trial")["rmse_mm"]
    out = []
    for (param, value), g in rows.groupby(["parameter", "value"], sort=False, dropna=False):
        ok = g[g["status"] == "ok"]
        row: dict[str, object] = {"parameter": param, "value": value, "is_base": bool(g["is_base"].iloc[0]),
                                  "n": len(ok), "n_failed": len(g) - len(ok)}
        for m in metrics:
            v = pd.to_numeric(ok[m], errors="coerce") if m in ok else pd.Series(dtype=float)
            row.update({f"{m}_mean": float(v.mean()) if len(v) else math.nan,
                        f"{m}_std": float(v.std(ddof=1)) if len(v) > 1 else math.nan,
                        f"{m}_median": _q(v, 0.5), f"{m}_q25": _q(v, 0.25), f"{m}_q75": _q(v, 0.75)})
        paired = ok.set_index("test_trial")["rmse_mm"].sub(base).dropna()
        row["delta_rmse_mm"] = float(paired.mean()) if len(paired) else math.nan
        row["delta_rmse_se"] = float(paired.std(ddof=1) / np.sqrt(len(paired))) if len(paired) > 1 else math.nan
        row["delta_rmse_pct"] = 100.0 * row["delta_rmse_mm"] / float(base.mean()) if len(base) else math.nan
        row["error"] = next((e for e in g["error"] if isinstance(e, str) and e), None)
        out.append(row)
    return pd.DataFrame(out)


def _ratio(v: pd.Series) -> float:
    return float(v.max() / v.min()) if len(v) and v.min() > 0 else math.nan


def parameter_effects(summary: pd.DataFrame, threshold_pct: float = 10.0, z_min: float = 2.0) -> pd.DataFrame:
    """How much each parameter moves the results over the values tried (from :func:`oat_summary`).

    A parameter is called ``substantial`` when some value changes the mean RMSE, paired with the base on the
    same test trials, by more than ``threshold_pct`` percent of the base's mean RMSE *and* by more than ``z_min``
    standard errors of that paired change (so that fold-to-fold noise is not mistaken for an effect).

    Returns
    -------
    DataFrame
        One row per parameter, largest RMSE effect first: ``parameter, n_values, rmse_min_mm, rmse_max_mm,
        rmse_range_mm`` (range of the mean RMSE over its values), ``rmse_range_pct`` (relative to the base's
        mean RMSE), ``max_abs_delta_pct`` (largest paired change vs base), ``max_abs_z`` (that change over its
        standard error: above ~2 it is not fold noise), ``substantial`` (both thresholds exceeded by the same
        value), ``best_value`` (lowest mean RMSE), ``keypoints_ratio`` and ``states_ratio`` (largest over
        smallest mean), ``failed_folds``.
    """
    base = summary[summary["parameter"] == "base"]
    base_rmse = float(base["rmse_mm_mean"].iloc[0]) if len(base) else math.nan
    out = []
    for param, g in summary[summary["parameter"] != "base"].groupby("parameter", sort=False):
        ok = g[g["n"] > 0]
        z = (ok["delta_rmse_mm"] / ok["delta_rmse_se"]).abs().replace([np.inf], np.nan)
        rmse = ok["rmse_mm_mean"]
        big = (ok["delta_rmse_pct"].abs() > threshold_pct) & (z > z_min)
        out.append({
            "parameter": param,
            "n_values": len(g),
            "rmse_min_mm": float(rmse.min()) if len(ok) else math.nan,
            "rmse_max_mm": float(rmse.max()) if len(ok) else math.nan,
            "rmse_range_mm": float(rmse.max() - rmse.min()) if len(ok) else math.nan,
            "rmse_range_pct": 100.0 * float(rmse.max() - rmse.min()) / base_rmse if len(ok) else math.nan,
            "max_abs_delta_pct": float(ok["delta_rmse_pct"].abs().max()) if len(ok) else math.nan,
            "max_abs_z": float(z.max()) if z.notna().any() else math.nan,
            "substantial": bool(big.any()),
            "best_value": ok.loc[rmse.idxmin(), "value"] if len(ok) else None,
            "keypoints_ratio": _ratio(ok["n_keypoints_mean"]),
            "states_ratio": _ratio(ok["n_states_mean"]),
            "failed_folds": int(g["n_failed"].sum()),
        })
    return pd.DataFrame(out).sort_values("rmse_range_mm", ascending=False, ignore_index=True)


# ----------------------------------------------------------------------------------------------------------
# plots of sweeps
# ----------------------------------------------------------------------------------------------------------

_METRIC_LABELS = {
    "rmse_mm": "position RMSE [mm]",
    "n_keypoints": "key points per trial [count]",
    "n_states": "hidden states [count]",
    "n_time_groups": "time groups [count]",
}


def plot_oat(
    summary: pd.DataFrame,
    panels: Mapping[str, Sequence[str]],
    metrics: Sequence[str] = ("rmse_mm", "n_keypoints", "n_states"),
    *,
    band: str = "sd",
    xlabels: Mapping[str, str] | None = None,
    logx: Sequence[str] = (),
    base_x: Mapping[str, float] | None = None,
):
    """One-at-a-time curves with spread bands: one column per panel, one row per metric.

    Parameters
    ----------
    summary : DataFrame
        From :func:`oat_summary`.
    panels : mapping of str to list of str
        Panel title → the parameters drawn in it (one line each).
    metrics : sequence of str
        Rows, e.g. ``rmse_mm, n_keypoints, n_states``.
    band : {"sd", "iqr"}
        Mean ± standard deviation over folds, or median with the inter-quartile range.
    xlabels : mapping, optional
        Panel title → x-axis label (with units).
    logx : sequence of str
        Panels with a logarithmic x axis.
    base_x : mapping, optional
        Panel title → the base configuration's x value, marked with a star (otherwise only the dashed
        horizontal line at the base's value is drawn).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    if band not in ("sd", "iqr"):
        raise ForceLfDError(f"band must be 'sd' or 'iqr', got {band!r}")
    base = summary[summary["parameter"] == "base"]
    fig, axes = plt.subplots(len(metrics), len(panels), figsize=(3.3 * len(panels), 2.6 * len(metrics)),
                             squeeze=False, sharex="col")
    for j, (title, params) in enumerate(panels.items()):
        for i, m in enumerate(metrics):
            ax = axes[i, j]
            for p in params:
                g = summary[(summary["parameter"] == p) & (summary["n"] > 0)].copy()
                g["x"] = pd.to_numeric(g["value"], errors="coerce")
                g = g.dropna(subset=["x"]).sort_values("x")
                if band == "sd":
                    mid, lo, hi = g[f"{m}_mean"], g[f"{m}_mean"] - g[f"{m}_std"], g[f"{m}_mean"] + g[f"{m}_std"]
                else:
                    mid, lo, hi = g[f"{m}_median"], g[f"{m}_q25"], g[f"{m}_q75"]
                label = p.split(".")[-1] if len(params) > 1 else None
                (line,) = ax.plot(g["x"], mid, "o-", ms=3.5, lw=1.4, label=label)
                ax.fill_between(g["x"], lo.fillna(mid), hi.fillna(mid), color=line.get_color(), alpha=0.2, lw=0)
            if len(base):
                y = base[f"{m}_mean" if band == "sd" else f"{m}_median"].iloc[0]
                ax.axhline(y, color="0.3", ls="--", lw=0.9, label="base" if i == 0 and j == 0 else None)
                if base_x and title in base_x:
                    ax.plot([base_x[title]], [y], "*", color="k", ms=9, zorder=5)
            if title in logx:
                xs = sorted({float(v) for p in params for v in pd.to_numeric(
                    summary.loc[summary["parameter"] == p, "value"], errors="coerce").dropna()})
                ax.set_xscale("log")
                labels = [f"{v:g}" for v in xs]
                ax.set_xticks(xs, labels)
                ax.minorticks_off()
                if max(map(len, labels), default=0) > 4:  # long labels (0.001, 0.002) would run together
                    ax.tick_params(axis="x", labelrotation=45)
            if j == 0:
                ax.set_ylabel(_METRIC_LABELS.get(m, m))
            if i == 0:
                ax.set_title(title, fontsize=10)
                if len(params) > 1 or j == 0:
                    ax.legend(fontsize=7, loc="best")
            if i == len(metrics) - 1:
                ax.set_xlabel((xlabels or {}).get(title, title))
            ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def plot_heatmap(table: pd.DataFrame, row: str, col: str, value: str, ax=None, *, label: str = "",
                 fmt: str = "{:.2f}", cmap: str = "viridis", xlabel: str | None = None, ylabel: str | None = None):
    """A two-parameter map (e.g. from ``grid(..., aggregate=True)``) as an annotated image.

    Rows and columns are the sorted distinct values of ``row`` and ``col``; each cell shows ``value``.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 4))
    M = table.pivot_table(index=row, columns=col, values=value, aggfunc="mean").sort_index().sort_index(axis=1)
    im = ax.imshow(M.to_numpy(dtype=float), aspect="auto", origin="lower", cmap=cmap)
    ax.figure.colorbar(im, ax=ax, label=label or value)
    ax.set_xticks(range(M.shape[1]), [f"{v:g}" if isinstance(v, int | float) else str(v) for v in M.columns])
    ax.set_yticks(range(M.shape[0]), [f"{v:g}" if isinstance(v, int | float) else str(v) for v in M.index])
    finite = M.to_numpy(dtype=float)[np.isfinite(M.to_numpy(dtype=float))]
    mid = float(np.mean([finite.min(), finite.max()])) if finite.size else 0.0
    for a in range(M.shape[0]):
        for b in range(M.shape[1]):
            v = M.iat[a, b]
            if np.isfinite(v):
                ax.text(b, a, fmt.format(v), ha="center", va="center", fontsize=8,
                        color="white" if v < mid else "black")
    ax.set_xlabel(xlabel or col)
    ax.set_ylabel(ylabel or row)
    return ax
