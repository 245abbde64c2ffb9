"""Where things live: the embedded dataset, processed outputs and figures (cookiecutter-data-science layout).

``data/raw`` is immutable input; ``data/processed`` is derived and can be deleted at any time; ``figures``
holds the figures the notebooks write.  Paths resolve from the repository root, so notebooks and the command
line work from any working directory.  An empty string or None means the default.
"""

from __future__ import annotations

import os
from pathlib import Path

from .errors import ForceLfDError

__all__ = ["repository_inputs", "repo_root", "raw_data_dir", "processed_dir", "figures_dir", "quick_mode", "QUICK_ENV",
           "QUICK_OUT_ENV"]

#: Environment variable that asks notebooks for their reduced (CI-sized) run; the test suite sets it.
QUICK_ENV = "FORCELFD_QUICK"
#: Environment variable naming the folder of quick-mode default outputs (``<folder>/processed/<name>`` and
#: ``<folder>/figures`` instead of ``data/processed/quick/<name>`` and ``_build/quick/figures``); the test suite
#: sets it to ``_build/quick/<worker>`` in each pytest-xdist worker, so that parallel workers never share one.
QUICK_OUT_ENV = "FORCELFD_QUICK_OUT"


def _quick_out() -> Path | None:
    value = os.environ.get(QUICK_OUT_ENV, "").strip()
    return Path(value) if value else None


def repo_root() -> Path:
    """The repository root (the folder holding ``forcelfd/`` and ``data/``)."""
    return Path(__file__).resolve().parents[2]


def repository_inputs() -> list[tuple[str, Path]]:
    """What of the repository every writing command must leave alone, as ``(role, path)`` pairs: the embedded
    datasets (``data/raw``, its ``scenarios/`` included), the notebooks, the committed records (``results/``) and
    figures (``figures/``), README.md, the environment and project files and the package itself.  The notebooks
    and the benchmark read all of these, so an ``--out`` among them (``sweep --out data/raw``, ``bench --out
    README.md``) would break the repository.  Paths that do not exist (an installed package) protect nothing."""
    root = repo_root()
    return [("repository's embedded dataset folder", root / "data" / "raw"),
            ("repository's notebooks folder", root / "notebooks"),
            ("repository's results folder", root / "results"),
            ("repository's figures folder", root / "figures"),
            ("repository's README", root / "README.md"),
            ("repository's environment file", root / "environment.txt"),
            ("repository's project file", root / "pyproject.toml"),
            ("package folder", Path(__file__).resolve().parents[1])]


def raw_data_dir(path: str | os.PathLike[str] | None = None) -> Path:
    """``path``, or the embedded simulated dataset ``data/raw`` when empty."""
    folder = Path(path) if path else repo_root() / "data" / "raw"
    if not (folder / "metadata.json").is_file():
        raise ForceLfDError(
            f"{folder}: not a dataset folder (no metadata.json); pass a DATA_DIR or run 'forcelfd simulate --out DIR'"
        )
    return folder


def processed_dir(name: str = "", path: str | os.PathLike[str] | None = None) -> Path:
    """``path``, or ``data/processed/<name>``; created if needed.

    In quick mode (:func:`quick_mode`, set by the test suite) the default is ``data/processed/quick/<name>``
    (``$FORCELFD_QUICK_OUT/processed/<name>`` when :data:`QUICK_OUT_ENV` is set), so that a reduced run never
    overwrites the records of a full one.
    """
    default = repo_root() / "data" / "processed"
    if quick_mode():
        out = _quick_out()
        default = out / "processed" if out is not None else default / "quick"
    folder = Path(path) if path else default / name
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def figures_dir(path: str | os.PathLike[str] | None = None) -> Path:
    """``path``, or the repository's ``figures/``; created if needed.

    In quick mode (:func:`quick_mode`, set by the test suite) the default is ``_build/quick/figures`` (ignored
    by git; ``$FORCELFD_QUICK_OUT/figures`` when :data:`QUICK_OUT_ENV` is set): running the tests never rewrites
    the committed figures with reduced-run versions.
    """
    if path:
        folder = Path(path)
    elif quick_mode():
        out = _quick_out()
        folder = out / "figures" if out is not None else repo_root() / "_build" / "quick" / "figures"
    else:
        folder = repo_root() / "figures"
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def quick_mode(value: bool | None = None) -> bool:
    """Whether a notebook should run its reduced (CI-sized) grid.

    ``value`` True or False is the caller's explicit choice (a notebook's ``parameters`` cell, a papermill
    run); None defers to the environment variable ``FORCELFD_QUICK`` ("1", "true" or "yes" mean quick),
    which the test suite's ``conftest.py`` sets so that ``pytest --nbval-lax notebooks`` stays within the CI
    budget while JupyterLab and ``forcelfd reproduce`` run the full analysis.
    """
    if value is not None:
        if not isinstance(value, (bool, int)) or isinstance(value, int) and value not in (0, 1):
            raise ForceLfDError(f"quick/reduced must be True, False or None, got {value!r}")
        return bool(value)
    return os.environ.get(QUICK_ENV, "").strip().lower() in ("1", "true", "yes")
