"""``forcelfd reproduce``: execute the numbered notebooks in order with papermill.

Each notebook refreshes its figures in ``figures/`` and its record in ``data/processed/<notebook>/``; the
summary notebook (10) writes the summary table, which is copied next to the executed notebooks.
"""

from __future__ import annotations

import fnmatch
import os
import shutil
import time
from collections.abc import Mapping
from pathlib import Path

from .errors import ForceLfDError
from .paths import processed_dir, quick_mode, repo_root

__all__ = ["notebook_paths", "reproduce"]


def notebook_paths(pattern: str | None = None, folder: str | os.PathLike[str] | None = None) -> list[Path]:
    """The numbered notebooks (``NN_*.ipynb``) in order, optionally filtered on the file name.

    Parameters
    ----------
    pattern : str, optional
        One or more comma-separated patterns; a notebook is kept when any matches.  A pattern with ``*``, ``?``
        or ``[`` is a glob on the whole file name, anything else a substring (``"05"``, ``"summary"``), and
        ``"NN-MM"`` the numbers NN to MM inclusive (``"01-10,12"``).
    folder : path-like, optional
        Where the notebooks are (default the repository's ``notebooks/``).

    Returns
    -------
    list of Path
        In numerical order.

    Raises
    ------
    ForceLfDError
        When nothing matches.
    """
    folder = Path(folder) if folder else repo_root() / "notebooks"
    paths = sorted(folder.glob("[0-9][0-9]_*.ipynb"))
    if pattern:
        pats = [p.strip() for p in pattern.split(",") if p.strip()]
        paths = [p for p in paths if any(_matches(p.name, pat) for pat in pats)]
    if not paths:
        raise ForceLfDError(f"no notebooks match {pattern!r} in {folder}" if pattern else f"no notebooks in {folder}")
    return paths


def _matches(name: str, pattern: str) -> bool:
    """Whether a notebook file name matches one pattern of :func:`notebook_paths`."""
    lo, sep, hi = pattern.partition("-")
    if sep and lo.isdigit() and hi.isdigit():
        return int(lo) <= int(name[:2]) <= int(hi)
    if any(ch in pattern for ch in "*?["):
        return fnmatch.fnmatch(name, pattern)
    return pattern in name


def reproduce(
    out: str | os.PathLike[str] | None = None,
    only: str | None = None,
    parameters: Mapping[str, object] | None = None,
    progress: bool = True,
    kernel_name: str | None = None,
    folder: str | os.PathLike[str] | None = None,
) -> dict:
    """Execute the notebooks into ``out`` (default ``_build/notebooks``, ignored by git).

    Parameters
    ----------
    out : path-like, optional
        Folder for the executed copies.
    only : str, optional
        Run only the notebooks whose file name matches: comma-separated globs, substrings (``"05"``) or number
        ranges (``"01-10,12"``); see :func:`notebook_paths`.
    parameters : mapping, optional
        Papermill parameters passed to every notebook.
    folder : path-like, optional
        Where the notebooks are (default the repository's ``notebooks/``).

    Returns
    -------
    dict
        ``{"notebooks": [(name, seconds), ...], "summary": path or None (the paper's table, only when notebook 10
        ran in this call), "out": path, "readme_sections":
        [names rewritten]}``.  In full mode the full-run records of the notebooks behind README.md's generated
        sections are copied to ``results/`` and the sections rewritten (:mod:`forcelfd.readme`).

    Raises
    ------
    ForceLfDError
        Naming the notebook and the cell that failed, with the error.
    """
    from tqdm.auto import tqdm

    from .notebook_runner import execute_notebook

    out_dir = Path(out) if out else repo_root() / "_build" / "notebooks"
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = notebook_paths(only, folder)
    done = []
    bar = tqdm(paths, desc="notebooks", unit="nb", disable=not progress)
    for nb in bar:
        bar.set_postfix_str(nb.name)
        t0 = time.perf_counter()
        execute_notebook(nb, out_dir / nb.name, parameters, kernel_name=kernel_name)
        done.append((nb.name, time.perf_counter() - t0))
    summary = None
    src = processed_dir("10_summary")
    fresh = any(Path(name).stem == "10_summary" for name, _ in done)  # never reprint an earlier run's table
    for name in ("summary.csv", "summary.md"):
        if fresh and (src / name).is_file():
            shutil.copyfile(src / name, out_dir / name)
            summary = out_dir / "summary.md"
    readme = []
    if not quick_mode():  # full runs: their records are committed in results/ and the README regenerated
        from .readme import collect_records, update_readme

        ran = [Path(name).stem for name, _ in done]
        collect_records(processed_dir(), repo_root() / "results", ran)
        readme = update_readme(repo_root() / "README.md", repo_root() / "results")
    return {"notebooks": done, "summary": summary, "out": out_dir, "readme_sections": readme}
