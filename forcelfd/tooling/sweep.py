"""Notebook sweeps: a parameterised notebook run once per combination of a grid with papermill (resumable).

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
In-process grids of configurations are :mod:`forcelfd.evaluation.grids`; their statistics
:mod:`forcelfd.evaluation.sensitivity`.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import time
from collections.abc import Mapping, Sequence
from pathlib import Path

import pandas as pd

from ..core import jsonio
from ..core.atomic import atomic_write
from ..core.errors import ForceLfDError
from ..core.jsonio import jsonable
from ..core.outputs import spreadsheet_safe
from ..core.parallel import parallel_map
from ..evaluation.grids import MAX_GRID_RUNS, cell_value, check_grid, combinations, is_scalar, value_text
from .notebook_runner import NotebookCellError, execute_notebook, notebook_parameters

__all__ = ["MAX_GRID_RUNS", "main_sweep", "notebook_parameters", "notebook_sweep", "read_grid", "run_name"]

#: Parameters a notebook sweep sets itself for every run (each run's own folders).
RESERVED_PARAMETERS = ("out_dir", "figures_dir")
STATUS_FILE = "status.json"
SUMMARY_FILE = "summary.csv"
_MAX_NAME = 180


def run_name(stem: str, parameters: Mapping[str, object]) -> str:
    """The file-name-safe name of one run, e.g. ``05_motion_only__tolerance=0.01__vel_res=20``.

    Characters other than letters, digits and ``._=+-`` become ``_``; a name longer than 180 characters is
    cut and ends with a hash of the exact parameters, so it stays unique.
    """
    parts = [stem] + [f"{k}={value_text(v)}" for k, v in parameters.items()]
    name = re.sub(r"[^A-Za-z0-9._=+-]+", "_", "__".join(parts)).lstrip(".") or "run"
    if len(name) > _MAX_NAME:
        digest = hashlib.sha1(json.dumps(jsonable(dict(parameters)), sort_keys=True).encode()).hexdigest()[:10]
        name = f"{name[: _MAX_NAME - 12]}__{digest}"
    return name


def _flatten(record: Mapping, prefix: str = "") -> dict[str, object]:
    """Scalar entries of a (nested) record, nested keys joined with dots; lists and other values skipped."""
    out: dict[str, object] = {}
    for k, v in record.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(_flatten(v, key + "."))
        elif is_scalar(v):
            out[key] = v
    return out


def _write_json(path: Path, data: Mapping) -> None:
    with atomic_write(path, "w", encoding="utf-8") as fh:
        json.dump(jsonable(data), fh, indent=2, sort_keys=True)
        fh.write("\n")


def _write_csv(df: pd.DataFrame, path: Path) -> None:
    with atomic_write(path, "w", newline="", encoding="utf-8") as fh:
        spreadsheet_safe(df).to_csv(fh, index=False)


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _params_key(parameters: Mapping) -> str:
    return json.dumps(jsonable(dict(parameters)), sort_keys=True)


def _run_notebook(task: Mapping) -> dict:
    """Execute one run of a notebook sweep and write its status file (also when it fails)."""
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
        execute_notebook(task["notebook"], task["output"], task["injected"], kernel_name=task.get("kernel_name"))
        status["status"] = "ok"
    except NotebookCellError as exc:
        status.update(status="failed", ename=exc.ename, evalue=exc.evalue, cell=exc.cell)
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
    grid = check_grid(grid)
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
    for combo in combinations(grid):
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
            "run": name, "parameters": jsonable(combo), "key": _params_key(injected), "injected": jsonable(injected),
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
            for s in parallel_map(_run_notebook, [(t,) for t in pending], n_jobs=jobs, backend="dask",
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
        row.update({k: cell_value(v) for k, v in t["parameters"].items()})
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
        data = jsonio.loads(path.read_text(encoding="utf-8-sig"), str(path))  # a byte-order mark is fine
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ForceLfDError(f"{path}: not a JSON grid ({exc})") from None
    try:
        return check_grid(data)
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

    if scheduler:
        from ..core.parallel import check_scheduler_address

        check_scheduler_address(scheduler)  # before the grid is read or anything runs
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
