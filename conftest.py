"""Repository-wide pytest set-up (tests and notebooks).

Notebooks with a full and a reduced analysis (sensitivity sweeps, benchmarks over many folds) run the reduced
one under the test suite: ``forcelfd.core.paths.quick_mode()`` reads ``FORCELFD_QUICK``, which is set here before
nbval starts any kernel (kernels inherit the environment).  ``forcelfd reproduce`` and JupyterLab leave it
unset and run the full analysis.  An explicit ``FORCELFD_QUICK=0`` in the environment is respected.

Parallel runs (the README's test command: ``pytest --nbval-lax -n auto --dist loadgroup tests notebooks``):

* each pytest-xdist worker writes the quick-mode default outputs into its own folder,
  ``_build/quick/<worker>/{processed,figures}`` (``FORCELFD_QUICK_OUT``, :data:`forcelfd.core.paths.QUICK_OUT_ENV`,
  inherited by the notebook kernels it starts), so that no two workers write or read the same file; a serial
  run keeps ``data/processed/quick`` and ``_build/quick/figures``.  Temporary folders (``tmp_path``) are per
  worker already;
* every notebook runs whole in one worker (its cells share one kernel), and so does every test file, except
  the files marked ``cli`` (independent tests with cheap set-up, mostly command-line subprocesses), whose tests
  are handed out one by one;
* the work is handed out by marker, not by timings measured once (which go stale): ``slow`` first (a module's
  ``pytestmark``, or a notebook with a reduced mode: a ``reduced`` parameter), then the other files and
  notebooks (each whole), and the ``cli`` tests last, one by one (a file marked both, such as the sweeps',
  goes first, one by one), each part in collection order: no long file
  starts last while the other worker idles, and the small independent tests at the end even out the two
  workers' finishing times (xdist's own reordering, by number of tests, is switched off).

The markers are registered in ``pyproject.toml``; ``-m "not slow"`` runs the quick part alone.  A serial run
keeps the collection order.
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

import pytest

os.environ.setdefault("FORCELFD_QUICK", "1")

_WORKER = os.environ.get("PYTEST_XDIST_WORKER")
if _WORKER:
    _base = os.environ.get("FORCELFD_QUICK_OUT", "").strip() or str(Path(__file__).resolve().parent / "_build/quick")
    if Path(_base).name != _WORKER:
        os.environ["FORCELFD_QUICK_OUT"] = str(Path(_base) / _WORKER)

def _file(item: pytest.Item) -> str:
    return item.nodeid.split("::", 1)[0]


def pytest_configure(config: pytest.Config) -> None:
    if getattr(config.option, "dist", "no") == "loadgroup" and hasattr(config.option, "loadscopereorder"):
        config.option.loadscopereorder = False  # keep the longest-first order below


def _is_notebook(item: pytest.Item) -> bool:
    return str(item.path).endswith(".ipynb")


@functools.cache
def _has_reduced_mode(path: Path) -> bool:
    """A notebook with a full and a reduced analysis: its parameters cell sets ``reduced``."""
    import json

    cells = json.loads(path.read_text(encoding="utf-8")).get("cells", [])
    return any("parameters" in c.get("metadata", {}).get("tags", [])
               and any(line.startswith("reduced") for line in c.get("source", [])) for c in cells)


def _priority(item: pytest.Item) -> int:
    if item.get_closest_marker("slow") is not None:
        return 0
    return 2 if item.get_closest_marker("cli") is not None else 1


@pytest.hookimpl(tryfirst=True)  # before xdist reads the xdist_group marks
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        if _is_notebook(item):
            item.add_marker(pytest.mark.notebook)
            if _has_reduced_mode(Path(item.path)):
                item.add_marker(pytest.mark.slow)
    if not _WORKER:
        return
    for item in items:
        if item.get_closest_marker("cli") is None:
            item.add_marker(pytest.mark.xdist_group(_file(item)))
    items.sort(key=_priority)  # stable: files stay in order
