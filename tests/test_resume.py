"""A sweep killed with SIGKILL part-way, then rerun: complete records unchanged, incomplete jobs
resumed from their checkpoints with a continuous curve, and the report complete.

The long job stops itself right after its checkpoint at step 1000 (the runner's test hook,
``AZIZ_TEST_STOP``), so the kill lands between that checkpoint and completion on any machine.
"""

import os
import signal
import subprocess
import time

import pytest

from harness.config import jobs_for
from harness.records import Record, read_json
from harness.rl import STOP_HOOK_ENV, STOP_MARKER
from tests.conftest import ROOT, harness_cmd, slack

pytestmark = pytest.mark.slow


def _wait(cond, timeout, what):
    deadline = time.monotonic() + timeout
    while not cond():
        assert time.monotonic() < deadline, f"never happened: {what}"
        time.sleep(0.2)


def test_sigkill_then_rerun_resumes(tmp_path):
    _, jobs = jobs_for("tch/resume", "smoke")
    short = Record(next(j for j in jobs if j.algorithm == "sac").record_dir(tmp_path))
    long = Record(next(j for j in jobs if j.algorithm == "td3").record_dir(tmp_path))
    cmd = harness_cmd("run", "tch/resume", "--profile", "smoke", "--results", str(tmp_path), "--workers", "2", "--no-progress")
    proc = subprocess.Popen(cmd, cwd=ROOT, env={**os.environ, STOP_HOOK_ENV: "td3:1000:hold"},
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        _wait(lambda: short.state() == "complete" and (long.path / STOP_MARKER).exists(), 300,
              "the short job complete and the long one held after its checkpoint at step 1000")
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert long.state() == "incomplete"
    ck_step = read_json(long.checkpoint_dir / "latest.json")["step"]
    assert ck_step == 1000
    rows_before = [r for r in long.curve() if r["step"] <= ck_step]
    assert [r["step"] for r in rows_before] == [250, 500, 750, 1000]
    frozen = {p.name: p.read_bytes() for p in short.path.iterdir() if p.is_file()}

    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=slack(300))
    assert p.returncode == 0, p.stdout + p.stderr
    assert "summary: done 1, skipped 1, failed 0" in p.stdout
    # the complete record did not change, byte for byte
    assert {p.name: p.read_bytes() for p in short.path.iterdir() if p.is_file()} == frozen
    # the incomplete job resumed from its checkpoint and its curve is continuous
    m = long.summary()["metrics"]
    assert long.state() == "complete" and m["resumed_from_step"] == ck_step
    curve = long.curve()
    assert [r["step"] for r in curve] == list(range(250, 2501, 250))
    assert curve[: len(rows_before)] == rows_before
    walls = [r["wall_time_s"] for r in curve]
    assert walls == sorted(walls)
    # the summary's wall time is the whole job's: the checkpoint's time plus this attempt's
    s = long.summary()
    assert m["resumed_wall_time_s"] == pytest.approx(rows_before[-1]["wall_time_s"], abs=5.0)
    assert s["wall_time_s"] == pytest.approx(s["attempt_wall_time_s"] + m["resumed_wall_time_s"])
    assert s["wall_time_s"] >= walls[-1] and s["wall_time_s"] > s["attempt_wall_time_s"]
    report = (tmp_path / "smoke" / "tch" / "REPORT.md").read_text()
    assert "| resume | 2 | 0 | 0 |" in report


def test_a_worker_that_dies_is_replaced_and_its_job_resumed(tmp_path):
    """The long job's worker exits at step 1000 as a kill would; the sweep retries it in a new
    worker, which resumes from that checkpoint."""
    _, jobs = jobs_for("tch/resume", "smoke")
    long = Record(next(j for j in jobs if j.algorithm == "td3").record_dir(tmp_path))
    p = subprocess.run(harness_cmd("run", "tch/resume", "--profile", "smoke", "--results", str(tmp_path), "--workers", "2",
                                   "--no-progress", "--no-report"),
                       cwd=ROOT, env={**os.environ, STOP_HOOK_ENV: "td3:1000:exit"}, capture_output=True, text=True, timeout=slack(600))
    assert p.returncode == 0, p.stdout + p.stderr
    died = read_json(long.path / STOP_MARKER)
    s = long.summary()
    assert s["status"] == "done" and s["pid"] != died["pid"] and s["metrics"]["resumed_from_step"] == 1000
    assert [r["step"] for r in long.curve()] == list(range(250, 2501, 250))


def test_a_resumed_ppo_job_keeps_its_rollout_boundaries(tmp_path):
    """PPO checkpoints between rollouts, so a job that dies after its checkpoint at step 200 resumes
    at the next rollout boundary (256 with ``n_steps`` 128) and ends where an uninterrupted job ends:
    at 4 rollouts of 128 = 512 steps for ``total_timesteps`` 400, not 200 + 2 x 128 = 456."""
    _, jobs = jobs_for("tch/basic", "smoke")
    ppo = next(j for j in jobs if j.algorithm == "ppo")
    rec = Record(ppo.record_dir(tmp_path))
    p = subprocess.run(harness_cmd("run", "tch/basic", "--profile", "smoke", "--results", str(tmp_path), "--workers", "2",
                                   "--no-progress", "--no-report"),
                       cwd=ROOT, env={**os.environ, STOP_HOOK_ENV: "ppo:200:exit"}, capture_output=True, text=True, timeout=slack(600))
    assert p.returncode == 0, p.stdout + p.stderr
    died = read_json(rec.path / STOP_MARKER)
    assert died["step"] == 256
    s = rec.summary()
    assert s["pid"] != died["pid"] and s["metrics"]["resumed_from_step"] == 256
    steps = ppo.config["hyperparams"]["n_steps"] * -(-ppo.config["total_timesteps"] // ppo.config["hyperparams"]["n_steps"])
    assert s["metrics"]["total_timesteps"] == steps == 512
    assert [r["step"] for r in rec.curve()] == [200, 400, 512]
