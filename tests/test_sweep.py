"""Sweeps end to end on the test chapter: determinism, failures recorded, skip on rerun, report."""

import json
import subprocess

import pytest

from harness.config import jobs_for
from harness.records import Record
from harness.runner import run_job
from tests.conftest import ROOT, harness_cmd, slack
from tests.helpers import curve_without_times, metrics_without_times

pytestmark = pytest.mark.slow


def test_same_seed_same_curve(tmp_path):
    _, jobs = jobs_for("tch/basic", "smoke")
    job = next(j for j in jobs if j.algorithm == "sac" and j.seed == 0)
    a = run_job(job, tmp_path / "a")
    b = run_job(job, tmp_path / "b")
    assert a["status"] == b["status"] == "done"
    ra, rb = Record(job.record_dir(tmp_path / "a")), Record(job.record_dir(tmp_path / "b"))
    assert len(ra.curve()) == 2
    assert curve_without_times(ra) == curve_without_times(rb)
    assert metrics_without_times(ra) == metrics_without_times(rb)
    other = next(j for j in jobs if j.algorithm == "sac" and j.seed == 1)
    run_job(other, tmp_path / "a")
    assert curve_without_times(Record(other.record_dir(tmp_path / "a"))) != curve_without_times(ra)


def test_summary_contents(tmp_path):
    _, jobs = jobs_for("tch/basic", "smoke")
    job = next(j for j in jobs if j.algorithm == "ppo")
    run_job(job, tmp_path)
    s = Record(job.record_dir(tmp_path)).summary()
    assert s["status"] == "done" and s["error"] is None
    assert s["config"] == job.config and s["config_hash"] == job.config_hash and s["seed"] == job.seed
    for pkg in ("python", "torch", "stable-baselines3", "gymnasium", "mujoco"):
        assert s["versions"][pkg]
    assert "hostname" in s["host"] and s["wall_time_s"] > 0 and s["git_commit"]
    # what the machine was: wall-clock comparisons hold only between machines of one speed
    assert s["host"]["logical_cpus"] >= 1 and 0 < s["host"]["cpu_probe_s"] < 60
    m = s["metrics"]
    assert m["total_timesteps"] >= 400 and m["n_eval_points"] >= 2
    assert m["best_eval_return"] >= m["final_eval_return"] - 1e-9
    assert m["best_model_eval_episodes"] == 1
    assert Record(job.record_dir(tmp_path)).best_model_path.exists()
    assert not Record(job.record_dir(tmp_path)).checkpoint_dir.exists()  # removed once complete


def test_failing_job_is_recorded_and_sweep_goes_on(tmp_path):
    p = subprocess.run(harness_cmd("run", "tch/failing", "--profile", "smoke", "--results", str(tmp_path), "--workers", "2"),
                       capture_output=True, text=True, cwd=ROOT, timeout=slack(300))
    assert p.returncode == 1, p.stdout + p.stderr
    assert "summary: done 1, skipped 0, failed 1" in p.stdout
    assert "FAILED tch/failing sac FailingPendulum-v0 seed 0: RuntimeError: simulated crash at env step 150" in p.stderr
    _, jobs = jobs_for("tch/failing", "smoke")
    states = {j.env: Record(j.record_dir(tmp_path)).state() for j in jobs}
    assert states == {"FailingPendulum-v0": "failed", "Pendulum-v1": "complete"}
    failed = Record(next(j for j in jobs if j.env == "FailingPendulum-v0").record_dir(tmp_path)).summary()
    assert failed["status"] == "failed" and "Traceback" in failed["traceback"] and "failing_env.py" in failed["traceback"]
    report = (tmp_path / "smoke" / "tch" / "REPORT.md").read_text()
    assert "simulated crash at env step 150" in report
    # Rerun: the complete record is skipped, the failed one tried again (and fails again).
    done = next(j for j in jobs if j.env == "Pendulum-v1")
    before = Record(done.record_dir(tmp_path)).summary_path.read_bytes()
    p2 = subprocess.run(harness_cmd("run", "tch/failing", "--profile", "smoke", "--results", str(tmp_path), "--no-report"),
                        capture_output=True, text=True, cwd=ROOT, timeout=slack(300))
    assert p2.returncode == 1 and "skipped 1" in p2.stdout
    assert Record(done.record_dir(tmp_path)).summary_path.read_bytes() == before
    old = list(Record(done.record_dir(tmp_path)).path.parent.glob("sac__FailingPendulum*/summary.failed-*.json"))
    assert len(old) == 1 and json.loads(old[0].read_text())["status"] == "failed"


def test_status_and_dry_run(tmp_path):
    _, jobs = jobs_for("tch/basic", "smoke")
    run_job(jobs[0], tmp_path)
    p = subprocess.run(harness_cmd("status", "tch/basic", "--profile", "smoke", "--results", str(tmp_path)),
                       capture_output=True, text=True, cwd=ROOT, timeout=slack(120))
    assert p.returncode == 0
    assert "total: complete 1, missing 3 of 4" in p.stdout
    p = subprocess.run(harness_cmd("run", "tch", "--profile", "smoke", "--dry-run", "--results", str(tmp_path)),
                       capture_output=True, text=True, cwd=ROOT, timeout=slack(120))
    assert p.returncode == 0
    n = len(jobs_for("tch", "smoke")[1])  # every experiment of the test chapter
    assert n > 10 and f"tch @ smoke: {n} jobs (1 complete, {n - 1} to run)" in p.stdout and "estimated time:" in p.stdout
    assert not (tmp_path / "smoke" / "tch" / "resume").exists()


def test_task_jobs(tmp_path):
    from harness.executors import run_jobs

    _, jobs = jobs_for("tch/task", "smoke")
    assert len(jobs) == 4 and all(j.kind == "task" for j in jobs)
    res = {(r["label"]): r["status"] for r in run_jobs(jobs, tmp_path, workers=2, show_progress=False)}
    assert sorted(res.values()) == ["done", "done", "failed", "failed"]
    ok = Record(next(j for j in jobs if j.algorithm == "logreg" and j.seed == 0).record_dir(tmp_path))
    rows = ok.curve()
    assert [r["epoch"] for r in rows] == [1, 2, 3, 4] and all("wall_time_s" in r for r in rows)
    s = ok.summary()
    assert s["metrics"]["final_train_error"] == rows[-1]["train_error"] and s["metrics"]["n_rows"] == 4
    bad = Record(next(j for j in jobs if j.algorithm == "logreg_failing").record_dir(tmp_path)).summary()
    assert bad["error"] == "ValueError: asked to fail"


def test_diverging_cdsac_is_a_failed_record_naming_the_step(tmp_path):
    p = subprocess.run(harness_cmd("run", "tch/diverging", "--profile", "smoke", "--results", str(tmp_path), "--no-report"),
                       capture_output=True, text=True, cwd=ROOT, timeout=slack(300))
    assert p.returncode == 1, p.stdout + p.stderr
    assert "failed 1" in p.stdout
    (job,) = jobs_for("tch/diverging", "smoke")[1]
    rec = Record(job.record_dir(tmp_path))
    assert rec.state() == "failed"
    error = rec.summary()["error"]
    assert "DivergenceError: C-DSAC diverged at step" in error, error
    step = int(error.split("diverged at step ")[1].split(":")[0])
    assert 150 <= step <= 400  # the first NaN reward enters the buffer at step 150
    # no NaN curve is left behind as if it were a result: every evaluation kept is finite
    curve = rec.curve()
    assert curve and curve[0]["step"] == 100  # the evaluation before the NaNs is kept ...
    assert all(row["eval_return_mean"] == row["eval_return_mean"] for row in curve)  # ... and none is NaN
