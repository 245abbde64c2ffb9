"""forcelfd.core.report: figures and records the notebooks write."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

from forcelfd.core import report  # noqa: E402


def _figure(y):
    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot([0, 1, 2], y)
    ax.set_xlabel("t [s]")
    return fig


def test_save_figure_is_byte_identical_across_runs(tmp_path):
    out = []
    for run in ("a", "b"):
        fig = _figure([0, 1, 0])
        paths = report.save_figure(fig, "fig_test", tmp_path / run)
        plt.close(fig)
        assert [p.suffix for p in paths] == [".png", ".svg"]
        out.append([p.read_bytes() for p in paths])
    assert out[0] == out[1], "re-running a notebook must not rewrite an unchanged figure"


def test_save_figure_changes_when_the_content_does(tmp_path):
    svgs = []
    for run, y in (("a", [0, 1, 0]), ("b", [0, 2, 0])):
        fig = _figure(y)
        svgs.append(report.save_figure(fig, "fig_test", tmp_path / run, formats=("svg",))[0].read_bytes())
        plt.close(fig)
    assert svgs[0] != svgs[1]
    assert b"<dc:date>" not in svgs[0]  # no time stamp in the file


def test_record_differences():
    nan = float("nan")
    committed = {"a": 1.0, "b": [1, 2], "c": nan, "d": "x", "e": 1, "n": {"k": 3.0}}
    same = {"a": 1.0 + 1e-12, "b": [1, 2], "c": nan, "d": "x", "e": 1, "n": {"k": 3.0}}
    assert report.record_differences(same, committed) == []
    fresh = {"a": 1.0 + 1e-6, "b": [1, 2, 3], "c": 0.0, "e": True, "n": {"k": 3.0, "new": 1}}
    assert report.record_differences(fresh, committed) == [
        "/a: 1.0 -> 1.000001", "/b: 2 entries -> 3", "/c: nan -> 0.0",
        "/d: missing from the fresh record", "/e: 1 -> True", "/n/new: only in the fresh record"]
    assert report.record_differences(fresh, committed, rel=1e-3)[0] == "/b: 2 entries -> 3"
    cut = report.record_differences({str(i): i for i in range(50)}, {}, limit=5)
    assert len(cut) == 6 and cut[-1] == "... and 45 more"
    assert report.record_differences({"z": 1e-17}, {"z": 0.0}) == []  # absolute tolerance near zero
    assert report.record_differences({"z": 1e-6}, {"z": 0.0}) == ["/z: 0.0 -> 1e-06"]
    # the difference seen between an AMD EPYC and an Intel Xeon on a value that is zero but for rounding [mm]
    assert report.record_differences({"d": -1.070946564318831e-07}, {"d": -1.0709302983672823e-07}) == []
    assert report.record_differences({"d": -1.0709e-07 + 2e-9}, {"d": -1.0709e-07}) != []


# ------------------------------------------------------------------------------------------ the records' schema
def test_every_committed_record_follows_its_schema():
    import json
    from pathlib import Path

    from forcelfd.core.records import RECORD_SCHEMAS, check_record

    results = Path(__file__).resolve().parents[2] / "results"
    for name, schema in RECORD_SCHEMAS.items():
        check_record(json.loads((results / f"{name}.json").read_text()), schema, name)


def test_a_record_without_a_key_the_readme_reads_is_not_written(tmp_path):
    import pytest

    from forcelfd import ForceLfDError
    from forcelfd.core.records import MethodComparisonRecord

    good = {"reduced": False, "n_trials": 30, "paper_test_trial": "user10_trial1",
            "paper_protocol_rmse_axis_mm": {"hmm": 3.0}, "loo_rmse_axis_mm_mean": {"hmm": 3.0},
            "loo_rmse_axis_mm_std": {"hmm": 0.5}, "loo_failed": {"hmm": 0}}
    report.write_record(tmp_path / "ok.json", {**good, "extra": 1}, schema=MethodComparisonRecord)
    bad = {k: v for k, v in good.items() if k != "loo_rmse_axis_mm_std"}
    with pytest.raises(ForceLfDError, match=r"MethodComparisonRecord.*'loo_rmse_axis_mm_std' missing"):
        report.write_record(tmp_path / "bad.json", bad, schema=MethodComparisonRecord)
    assert not (tmp_path / "bad.json").exists()
    with pytest.raises(ForceLfDError, match="'n_trials' is str, expected int"):
        report.write_record(tmp_path / "bad.json", {**good, "n_trials": "30"}, schema=MethodComparisonRecord)
    with pytest.raises(ForceLfDError, match="'n_trials' is bool, expected int"):
        report.write_record(tmp_path / "bad.json", {**good, "n_trials": True}, schema=MethodComparisonRecord)


def test_the_readme_refuses_a_record_that_lost_a_key(tmp_path):
    import json
    import shutil
    from pathlib import Path

    import pytest

    from forcelfd import ForceLfDError
    from forcelfd.tooling.readme import read_record, render

    results = Path(__file__).resolve().parents[2] / "results"
    shutil.copytree(results, tmp_path / "results")
    path = tmp_path / "results" / "16_over_seeds.json"
    record = json.loads(path.read_text())
    assert render("over-seeds", tmp_path / "results")
    del record["seeds"]
    path.write_text(json.dumps(record))
    with pytest.raises(ForceLfDError, match=r"16_over_seeds.json does not follow OverSeedsRecord.*'seeds' missing"):
        render("over-seeds", tmp_path / "results")
    folder = tmp_path / "processed" / "16_over_seeds"  # a notebook's own record, by its folder's name
    folder.mkdir(parents=True)
    (folder / "record_full.json").write_text(json.dumps(record))
    with pytest.raises(ForceLfDError, match="OverSeedsRecord"):
        read_record(folder / "record_full.json")
