"""Records of another config (an earlier hyperparameter, a copied folder) beside the profile's own:
listed as stale by status, run and the report, never counted, plotted or judged; a summary of
another config inside a job's own folder is corrupt, not complete."""

import copy
import re

import pytest

from harness import aggregate
from harness.cli import main
from harness.config import jobs_for
from harness.records import Record, read_json, write_json_atomic
from harness.report import build_chapter_report
from tests.helpers import write_record


def _foreign(job):
    cfg = copy.deepcopy(job.config)
    cfg["hyperparams"]["learning_starts"] = 7  # another config of the same algorithm, env and seed
    return cfg


@pytest.fixture
def records(tmp_path):
    """tch/basic's four jobs complete, and two of them again under another config with far higher returns."""
    _, jobs = jobs_for("tch/basic", "smoke")
    root = tmp_path / "results"
    for i, job in enumerate(jobs):
        write_record(root, job, [-1000.0 + 10 * i, -900.0 + 10 * i])
    foreign = [write_record(root, job, [3000.0, 3100.0], _foreign(job)) for job in jobs if job.seed == 0]
    return root, jobs, foreign


def test_the_readers_leave_stale_records_out_and_list_them(records):
    root, jobs, foreign = records
    df = aggregate.load_records(root, "smoke", "tch")
    assert sorted(df["path"]) == sorted(str(j.record_dir(root)) for j in jobs)
    curves = aggregate.load_curves(root, "smoke", "tch")
    assert len(curves) == 2 * len(jobs) and curves["eval_return_mean"].max() < 0  # no foreign row drawn
    assert aggregate.stale_record_dirs(root, "smoke", "tch") == sorted(foreign)
    assert aggregate.stale_record_dirs(root, "smoke", "tch", "task") == []


def test_status_and_run_count_the_profiles_jobs_only_and_name_the_stale_ones(records, capsys):
    root, jobs, foreign = records
    assert main(["status", "tch/basic", "--profile", "smoke", "--results", str(root)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert f"total: complete {len(jobs)} of {len(jobs)}" in out
    stale = [line for line in out if line.lstrip().startswith("stale ")]
    assert len(stale) == len(foreign) and all(str(d) in "".join(stale) for d in foreign)
    hashes = ", ".join(sorted(d.name.split("__")[-1] for d in foreign))
    assert out[-1].startswith(f"{len(foreign)} stale record(s) of other configs (config {hashes};")
    assert main(["run", "tch/basic", "--profile", "smoke", "--results", str(root), "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert f"{len(jobs)} jobs ({len(jobs)} complete, 0 to run)" in out and f"note: {len(foreign)} stale record(s)" in out


def test_stale_records_change_nothing_in_the_report_but_its_list_of_them(records, tmp_path):
    root, jobs, foreign = records
    hidden = tmp_path / "hidden"
    hidden.mkdir()
    for d in foreign:  # the report without them first
        d.rename(hidden / d.name)
    without = (build_chapter_report("tch", "smoke", root)).read_text()
    for d in foreign:
        (hidden / d.name).rename(d)
    with_stale = build_chapter_report("tch", "smoke", root).read_text()
    assert "**Stale records:** 2 stale record(s)" in with_stale
    kept = [line for line in with_stale.splitlines()
            if not line.startswith("**Stale records:**") and not any(d.name in line for d in foreign)]
    # the same report, line for line, once the stale list (its heading, its items and their blank line) is left out
    assert re.sub(r"\n{2,}", "\n\n", "\n".join(kept)).strip() == re.sub(r"\n{2,}", "\n\n", without).strip()
    assert "3100" not in with_stale


def test_a_summary_of_another_config_in_a_jobs_own_folder_is_corrupt(records):
    root, jobs, foreign = records
    job = next(j for j in jobs if j.seed == 0)
    rec = Record(job.record_dir(root))
    assert rec.state() == "complete"
    write_json_atomic(rec.summary_path, read_json(foreign[0] / "summary.json"))
    assert rec.state() == "corrupt"
    assert rec.check() == (f"summary.json is of config {foreign[0].name.split('__')[-1]}, not of this folder's "
                           f"{job.config_hash} (copied or moved in from another record)")
    # a summary without the field is judged by the hash of the config it holds
    s = read_json(foreign[0] / "summary.json")
    del s["config_hash"]
    write_json_atomic(rec.summary_path, s)
    assert "is of config" in rec.check()
