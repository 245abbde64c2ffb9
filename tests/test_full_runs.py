"""The claims that notebooks 11, 13 and 14 assert in their *full* runs, checked in the test suite too.

The suite runs every notebook reduced (FORCELFD_QUICK); these three assert further claims only on their full
grids.  Here each runs in full with papermill into a temporary folder (its figures and records too, so nothing
committed is touched), and the benchmark's fresh numbers must equal the committed record README.md shows.
"""

from __future__ import annotations

import json

import pytest

from forcelfd.notebook_runner import execute_notebook
from forcelfd.paths import repo_root

ROOT = repo_root()


def _run(name: str, tmp_path) -> dict:
    out = tmp_path / name
    params = {"reduced": False, "out_dir": str(out), "figures_dir": str(out / "figures")}
    execute_notebook(ROOT / "notebooks" / f"{name}.ipynb", tmp_path / f"{name}.ipynb", params)
    return json.loads((out / "record_full.json").read_text(encoding="utf-8"))


@pytest.mark.parametrize("name", ["11_sensitivity_analysis", "13_lasa_benchmark"])
def test_full_run_claims_hold(name, tmp_path):
    record = _run(name, tmp_path)  # a failing assert in the notebook raises here, naming its cell
    assert record["reduced"] is False


def test_full_benchmark_reproduces_the_committed_record(tmp_path):
    record = _run("14_benchmark", tmp_path)
    committed = json.loads((ROOT / "results" / "14_benchmark.json").read_text(encoding="utf-8"))
    assert record["summary_rmse_euclid_mm"] == pytest.approx(committed["summary_rmse_euclid_mm"], rel=1e-9)
    assert record["n_rows"] == committed["n_rows"] and record["n_failed"] == committed["n_failed"]
