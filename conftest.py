"""Repository-wide pytest set-up (tests and notebooks).

Notebooks with a full and a reduced analysis (sensitivity sweeps, benchmarks over many folds) run the reduced
one under the test suite: ``forcelfd.paths.quick_mode()`` reads ``FORCELFD_QUICK``, which is set here before
nbval starts any kernel (kernels inherit the environment).  ``forcelfd reproduce`` and JupyterLab leave it
unset and run the full analysis.  An explicit ``FORCELFD_QUICK=0`` in the environment is respected.

Under pytest-xdist (the README's test command runs ``-n auto --dist loadfile``: every file, notebooks included,
runs whole in one worker) each worker writes the quick-mode default outputs into its own folder,
``_build/quick/<worker>/{processed,figures}`` (``FORCELFD_QUICK_OUT``, :data:`forcelfd.paths.QUICK_OUT_ENV`,
inherited by the notebook kernels it starts), so that no two workers write or read the same file; a serial run
keeps ``data/processed/quick`` and ``_build/quick/figures``.  Temporary folders (``tmp_path``) are per worker
already.
"""

import os
from pathlib import Path

os.environ.setdefault("FORCELFD_QUICK", "1")

_WORKER = os.environ.get("PYTEST_XDIST_WORKER")
if _WORKER:
    _base = os.environ.get("FORCELFD_QUICK_OUT", "").strip() or str(Path(__file__).resolve().parent / "_build/quick")
    if Path(_base).name != _WORKER:
        os.environ["FORCELFD_QUICK_OUT"] = str(Path(_base) / _WORKER)
