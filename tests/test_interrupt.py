"""A sweep that stops when asked and leaves no worker behind.

Jobs are stopped at a known point by the runner's test hook (``AZIZ_TEST_STOP``): the job named
holds right after its checkpoint at step 500, and the test acts once the hook's marker is written,
so nothing depends on how fast this machine is.
"""

import fcntl
import os
import signal
import subprocess
import time

import pytest

from harness.config import jobs_for
from harness.records import LOCK, Record, read_csv, read_json
from harness.rl import STOP_HOOK_ENV, STOP_MARKER
from tests.conftest import ROOT, harness_cmd, slack

pytestmark = pytest.mark.slow


def _wait_for(path, timeout=240):
    """Wait until the hook's marker exists: an event, not a guess at a duration (``timeout`` is the
    reference machine's, scaled by :func:`tests.conftest.slack`)."""
    deadline = time.monotonic() + slack(timeout)
    while not path.exists():
        assert time.monotonic() < deadline, f"{path} never appeared"
        time.sleep(0.1)
    return read_json(path)


def _gone(pid, timeout=10.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.1)
    return False


def _sweep(tmp_path, workers, hook):
    cmd = harness_cmd("run", "tch/resume", "--profile", "smoke", "--results", str(tmp_path), "--workers", str(workers),
                      "--no-progress", "--no-report")
    env = {**os.environ, STOP_HOOK_ENV: hook}
    return subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def _records(tmp_path):
    _, jobs = jobs_for("tch/resume", "smoke")
    return {j.algorithm: Record(j.record_dir(tmp_path)) for j in jobs}


@pytest.mark.parametrize("signum, how", [(signal.SIGINT, "group"), (signal.SIGTERM, "main")])
def test_a_signal_stops_the_sweep_at_once(tmp_path, signum, how):
    """One worker: sac runs and holds, td3 waits in the queue. The signal (Ctrl-C reaches the whole
    process group; SIGTERM the main process only) stops sac at once and never starts td3."""
    recs = _records(tmp_path)
    proc = _sweep(tmp_path, workers=1, hook="sac:500:hold")
    try:
        held = _wait_for(recs["sac"].path / STOP_MARKER)
        t0 = time.monotonic()
        os.killpg(proc.pid, signum) if how == "group" else os.kill(proc.pid, signum)
        _, err = proc.communicate(timeout=30)
        took = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 128 + signum, err
    assert took < 10, took
    name = signal.Signals(signum).name
    assert f"interrupted by {name}: 0 complete, 0 failed, 1 interrupted (checkpoints kept), 1 not started" in err, err
    assert "tch/resume sac Pendulum-v1 seed 0: resumes from its checkpoint at step 500" in err, err
    assert _gone(held["pid"]), "the running job's worker outlived the sweep"
    assert recs["sac"].state() == "incomplete" and read_json(recs["sac"].checkpoint_dir / "latest.json")["step"] == 500
    assert recs["td3"].state() == "missing"


@pytest.mark.parametrize("experiment, algorithm, term_at, boundary", [
    ("resume", "sac", 700, 700),  # off-policy, train_freq 1: every step is a rollout boundary
    ("normalize", "ppo_norm", 300, 384),  # PPO, n_steps 128: the rollout in progress ends at 384
])
def test_a_stopped_job_checkpoints_where_it_stands_and_the_retry_resumes_there(tmp_path, experiment, algorithm, term_at, boundary):
    """SIGTERM to a worker mid-job (the hook: the job sends itself SIGTERM at ``term_at``, between its
    periodic checkpoints): the job checkpoints at its next rollout boundary instead of dying, the worker
    exits, and the sweep's retry resumes from that step, with the evaluations before it kept."""
    _, jobs = jobs_for(f"tch/{experiment}", "smoke")
    job = next(j for j in jobs if j.algorithm == algorithm)
    assert term_at % job.config["checkpoint_freq"] and boundary % job.config["checkpoint_freq"], "not between periodic checkpoints"
    cmd = harness_cmd("run", f"tch/{experiment}", "--profile", "smoke", "--results", str(tmp_path), "--workers", "1",
                      "--no-progress", "--no-report")
    p = subprocess.run(cmd, cwd=ROOT, env={**os.environ, STOP_HOOK_ENV: f"{algorithm}:{term_at}:term"}, capture_output=True,
                       text=True, timeout=slack(600))
    assert p.returncode == 0, p.stdout + p.stderr
    rec = Record(job.record_dir(tmp_path))
    assert read_json(rec.path / STOP_MARKER)["step"] == term_at
    summary = rec.summary()
    assert summary["status"] == "done" and summary["metrics"]["resumed_from_step"] == boundary, summary
    steps = [row["step"] for row in read_csv(rec.curve_path)]
    eval_freq = job.config["eval_freq"]
    assert steps == list(range(eval_freq, job.config["total_timesteps"] + 1, eval_freq)), steps


def test_workers_die_with_the_sweep_and_the_rerun_resumes(tmp_path):
    """SIGKILL to the main process alone: its worker goes too (it holds the record's lock), and a
    rerun resumes the job from its checkpoint."""
    recs = _records(tmp_path)
    proc = _sweep(tmp_path, workers=2, hook="sac:500:hold")
    try:
        held = _wait_for(recs["sac"].path / STOP_MARKER)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
        assert _gone(held["pid"]), "the worker outlived the sweep's main process"
    finally:
        os.killpg(proc.pid, signal.SIGKILL) if proc.poll() is None else None
    p = subprocess.run(harness_cmd("run", "tch/resume", "--profile", "smoke", "--results", str(tmp_path), "--no-progress",
                                   "--no-report"), cwd=ROOT, capture_output=True, text=True, timeout=slack(600))
    assert p.returncode == 0, p.stdout + p.stderr
    assert recs["sac"].summary()["metrics"]["resumed_from_step"] == 500
    assert recs["td3"].state() == "complete"


def test_jobs_running_elsewhere_make_the_sweep_fail_and_say_so(tmp_path):
    """Every record locked by a live process (here: this test): nothing runs, exit 1, each named."""
    _, jobs = jobs_for("tch/basic", "smoke")
    locks = []
    for job in jobs:
        job.record_dir(tmp_path).mkdir(parents=True)
        fh = open(job.record_dir(tmp_path) / LOCK, "a+")
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        fh.write(str(os.getpid()))
        fh.flush()
        locks.append(fh)
    try:
        p = subprocess.run(harness_cmd("run", "tch/basic", "--profile", "smoke", "--results", str(tmp_path), "--workers", "2",
                                       "--no-progress", "--no-report"), cwd=ROOT, capture_output=True, text=True, timeout=slack(300))
    finally:
        for fh in locks:
            fh.close()
    assert p.returncode == 1, p.stdout + p.stderr
    assert "summary: done 0, skipped 0, failed 0, busy 4 (running in another process)" in p.stdout
    assert p.stderr.count(f"running in another process (pid {os.getpid()})") == 4
    assert all(Record(job.record_dir(tmp_path)).state() == "missing" for job in jobs)
