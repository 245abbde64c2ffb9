"""Options checked before any work, and JSON that cannot be read as meant (issue "Robustness, third pass",
items 9, 10, 11 and 19): each is exit status 2 with one line, before anything runs."""

from __future__ import annotations

import json

import pytest

from conftest import RAW, synthetic_csv, write_folder
from forcelfd import ForceLfDError
from forcelfd.cli.commands import SEED_LIMIT, main, max_jobs
from forcelfd.core import jsonio

PREFIX = "forcelfd: error: "


def _refused(capsys, argv, *fragments):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(PREFIX), err
    for f in fragments:
        assert f in err[0], (f, err[0])


@pytest.mark.parametrize("jobs", ["0", "-1", str(max_jobs() + 1), "1000000"])
def test_jobs_out_of_range_is_refused_everywhere(jobs, tmp_path, capsys):
    grid = tmp_path / "g.json"
    grid.write_text(json.dumps({"tolerance": [0.01]}))
    for argv in (["benchmark", "--out", str(tmp_path / "b")],
                 ["sweep", "notebooks/03_keypoint_simplification.ipynb", "--grid", str(grid), "--out",
                  str(tmp_path / "s")],
                 ["reproduce", "--out", str(tmp_path / "r")]):
        _refused(capsys, [*argv, "--jobs", jobs], "--jobs must be from 1 to")
    assert not (tmp_path / "b").exists() and not (tmp_path / "s").exists()


@pytest.mark.parametrize("seed", ["-5", str(SEED_LIMIT), str(2**70)])
def test_seed_out_of_range_is_refused(seed, tmp_path, capsys):
    _refused(capsys, ["benchmark", "--out", str(tmp_path / "b"), "--seed", seed], "--seed must be from 0 to")
    _refused(capsys, ["simulate", "--out", str(tmp_path / "d"), "--seed", seed], "--seed")


def test_options_that_would_be_ignored_are_refused(tmp_path, capsys):
    _refused(capsys, ["benchmark", "--datasets", "paper", "--lasa-shapes", "Angle", "--out", str(tmp_path / "b")],
             "--lasa-shapes", "lasa")
    _refused(capsys, ["evaluate", str(RAW), "--given", "start", "--out", str(tmp_path / "e.csv")],
             "--given", "--methods")
    _refused(capsys, ["experiments", "--variant", "paper", "paper", "--out", str(tmp_path / "x")], "twice")


def test_json_with_a_repeated_key_or_a_huge_integer_is_refused(tmp_path, capsys):
    with pytest.raises(ForceLfDError, match="'tolerance' appears twice"):
        jsonio.loads('{"tolerance": 0.01, "tolerance": 0.02}', "c.json")
    with pytest.raises(ForceLfDError, match="integer of 5,000 digits"):
        jsonio.loads('{"n_time_groups": ' + "9" * 5000 + "}", "c.json")
    assert jsonio.loads('{"a": -12, "b": [1, 2]}', "x") == {"a": -12, "b": [1, 2]}
    cfg = tmp_path / "c.json"
    cfg.write_text('{"tolerance": 0.01, "tolerance": 0.02}')
    _refused(capsys, ["train", str(RAW), "--config", str(cfg), "--out", str(tmp_path / "m.npz")], "appears twice")
    grid = tmp_path / "g.json"
    grid.write_text('{"tolerance": [' + "1" * 4400 + "]}")
    _refused(capsys, ["sweep", "notebooks/03_keypoint_simplification.ipynb", "--grid", str(grid), "--out",
                      str(tmp_path / "s")], "digits")
    data = write_folder(tmp_path / "d", {"a.csv": synthetic_csv(seed=1), "b.csv": synthetic_csv(seed=2)})
    meta = json.loads((data / "metadata.json").read_text())
    (data / "metadata.json").write_text(json.dumps(meta)[:-1] + ', "sampling_rate_hz": ' + "1" * 4400 + "}")
    _refused(capsys, ["train", str(data), "--out", str(tmp_path / "m.npz")], "digits")
