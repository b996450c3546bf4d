"""Records: atomic writes, states, CSV round trips."""

import json
import os

import pytest

from harness import records
from harness.errors import HarnessError


def test_atomic_json_leaves_no_temp_files_and_replaces(tmp_path):
    p = tmp_path / "a" / "summary.json"
    records.write_json_atomic(p, {"x": 1})
    records.write_json_atomic(p, {"x": 2})
    assert json.loads(p.read_text()) == {"x": 2}
    assert sorted(os.listdir(p.parent)) == ["summary.json"]


def test_atomic_write_keeps_old_file_when_serialisation_fails(tmp_path):
    p = tmp_path / "summary.json"
    records.write_json_atomic(p, {"ok": True})
    with pytest.raises(TypeError):
        records.write_json_atomic(p, {"bad": object()})
    assert json.loads(p.read_text()) == {"ok": True}
    assert os.listdir(tmp_path) == ["summary.json"]


def test_csv_round_trip_with_missing_columns(tmp_path):
    rows = [{"step": 1, "v": 0.5}, {"step": 2, "v": -1.25, "extra": 3.0}]
    records.write_csv_atomic(tmp_path / "c.csv", rows)
    back = records.read_csv(tmp_path / "c.csv")
    assert back == [{"step": 1, "v": 0.5, "extra": None}, {"step": 2, "v": -1.25, "extra": 3.0}]


def test_record_states(tmp_path):
    rec = records.Record(tmp_path / "job")
    assert rec.state() == "missing"
    rec.path.mkdir()
    records.write_json_atomic(rec.job_path, {})
    assert rec.state() == "incomplete"
    records.write_json_atomic(rec.summary_path, {"status": "failed"})
    assert rec.state() == "failed"
    records.write_json_atomic(rec.summary_path, {"status": "done"})
    assert rec.state() == "complete"


def test_unwritable_results_dir_is_a_clear_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    with pytest.raises(HarnessError, match=r"results directory .* is not writable"):
        records.check_writable(blocker / "results")


def test_episode_info_summary():
    from harness.rl import summarise_episode_info

    finals = [{"termination": "collision", "is_success": False, "jerk": 1.0},
              {"termination": "success", "is_success": True, "jerk": 3.0},
              {"termination": "collision", "is_success": False}]
    out = summarise_episode_info(finals, ["termination", "is_success", "jerk", "absent"])
    assert out == {"eval_termination=collision": 2 / 3, "eval_termination=success": 1 / 3,
                   "eval_is_success": 1 / 3, "eval_jerk": 2.0}


def test_csv_values_from_numpy_scalars_read_back_as_numbers(tmp_path):
    import numpy as np

    from harness.records import read_csv, write_csv_atomic

    write_csv_atomic(tmp_path / "x.csv", [{"a": np.float64(1.5), "b": np.int64(3), "c": np.float32(0.25), "d": 2.0}])
    text = (tmp_path / "x.csv").read_text()
    assert "np." not in text
    assert read_csv(tmp_path / "x.csv") == [{"a": 1.5, "b": 3, "c": 0.25, "d": 2.0}]
