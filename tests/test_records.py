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
    records.write_json_atomic(rec.summary_path, {"status": "done", "metrics": {}})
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


def _complete_record(path, n_rows=2):
    rec = records.Record(path)
    records.write_json_atomic(rec.job_path, {})
    records.write_csv_atomic(rec.curve_path, [{"step": 100 * (i + 1), "eval_return_mean": -1.5 * i} for i in range(n_rows)])
    records.write_json_atomic(rec.summary_path, {"status": "done", "metrics": {"n_eval_points": n_rows}})
    assert rec.state() == "complete" and rec.check() is None
    return rec


# Each way a record's files can be damaged, and the reason its check must give.
CORRUPTIONS = [
    ("summary.json", b"[]", "summary.json holds list, not a mapping"),
    ("summary.json", b"null", "summary.json holds NoneType, not a mapping"),
    ("summary.json", b'{"status": "do', "summary.json does not parse (JSONDecodeError"),
    ("summary.json", b'{"status": "finished"}', "summary.json has status 'finished' (expected one of: done, failed)"),
    ("summary.json", b'{"status": "done"}', "summary.json says done but holds no metrics mapping"),
    ("curve.csv", b"step,eval_return_mean\n100,\xff\xfe\n", "curve.csv is not UTF-8 (byte 26)"),
    ("curve.csv", b"", "curve.csv is empty (not even a header)"),
    ("curve.csv", b"step,eval_return_mean\n100,0.0\n200,-1.", "curve.csv does not end with a newline (cut off)"),
    ("curve.csv", b"step,eval_return_mean\n100,0.0\n200\n", "curve.csv line 3 has 1 fields where the header has 2"),
    ("curve.csv", b"step,eval_return_mean\n100,0.0,7\n200,1.0\n", "curve.csv line 2 has 3 fields where the header has 2"),
    ("curve.csv", b"step,eval_return_mean\n100,0.0\n", "curve.csv holds 1 rows where summary.json says 2"),
    ("curve.csv", b"step,eval_return_mean\n", "curve.csv holds 0 rows where summary.json says 2"),
]


@pytest.mark.parametrize("name, content, reason", CORRUPTIONS)
def test_a_damaged_record_is_corrupt_with_its_reason(tmp_path, name, content, reason):
    rec = _complete_record(tmp_path / "job")
    (rec.path / name).write_bytes(content)
    assert rec.state() == "corrupt"
    assert rec.check().startswith(reason), rec.check()
    assert rec.summary() is None or isinstance(rec.summary(), dict)


def test_a_missing_curve_is_corrupt_only_where_the_summary_counts_rows(tmp_path):
    rec = _complete_record(tmp_path / "job")
    rec.curve_path.unlink()
    assert rec.check() == "curve.csv holds 0 rows where summary.json says 2"
    records.write_json_atomic(rec.summary_path, {"status": "done", "metrics": {"n_rows": 0}})  # a task that logged nothing
    assert rec.state() == "complete"


def test_set_aside_keeps_the_bad_files_and_clears_the_record(tmp_path):
    rec = _complete_record(tmp_path / "job")
    rec.curve_path.write_bytes(b"\xff")
    (rec.checkpoint_dir / "step_100").mkdir(parents=True)
    moved = rec.set_aside()
    assert sorted(p.name.split("-")[0] for p in moved) == ["curve.corrupt", "summary.corrupt"]
    assert all(p.exists() for p in moved) and moved[1].read_bytes() == b"\xff"
    assert not rec.summary_path.exists() and not rec.curve_path.exists() and not rec.checkpoint_dir.exists()
    assert rec.state() == "incomplete"  # job.json stays: the job runs again from the start


def test_read_csv_rejects_what_write_csv_atomic_never_writes(tmp_path):
    path = tmp_path / "c.csv"
    path.write_bytes(b"a,b\n1,2")
    with pytest.raises(records.CorruptFile, match="does not end with a newline"):
        records.read_csv(path)


def test_results_folder_checks(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(HarnessError, match=r"results directory .*file' is not a directory"):
        records.check_readable(blocker)
    records.check_readable(tmp_path / "not-yet")  # nothing there yet: no records, no error


@pytest.mark.parametrize("content, reason", [(b'{"algorithm": "sa', "job.json does not parse (JSONDecodeError"),
                                             (b"[1, 2]", "job.json holds list, not a mapping")])
def test_an_unfinished_record_with_a_damaged_job_file_is_corrupt_and_still_listed(tmp_path, content, reason):
    """No summary yet, a half-written job.json: the record is corrupt with its reason, and the
    readers of the report list it under the identity its folder name gives instead of crashing."""
    from harness.aggregate import load_curves, load_records
    from harness.config import jobs_for

    job = next(j for j in jobs_for("tch/basic", "smoke")[1] if j.algorithm == "sac" and j.seed == 1)
    d = job.record_dir(tmp_path)
    d.mkdir(parents=True)
    rec = records.Record(d)
    records.write_csv_atomic(rec.curve_path, [{"step": 100, "eval_return_mean": -1.0}])
    rec.job_path.write_bytes(content)
    assert rec.state() == "corrupt" and rec.check().startswith(reason), rec.check()
    df = load_records(tmp_path, "smoke", "tch")
    assert len(df) == 1
    row = df.iloc[0]
    assert (row["algorithm"], row["env"], row["seed"], row["config_hash"], row["state"]) == \
        ("sac", "Pendulum-v1", 1, job.config_hash, "corrupt")
    assert load_curves(tmp_path, "smoke", "tch").empty  # a corrupt record's curve is not drawn


def test_a_damaged_job_file_is_set_aside_with_the_curve(tmp_path):
    rec = records.Record(tmp_path / "job")
    rec.path.mkdir()
    records.write_csv_atomic(rec.curve_path, [{"step": 100, "eval_return_mean": -1.0}])
    rec.job_path.write_bytes(b"{")
    moved = rec.set_aside()
    assert sorted(p.name.split("-")[0] for p in moved) == ["curve.corrupt", "job.corrupt"]
    assert rec.state() == "missing"
