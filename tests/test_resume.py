"""A sweep killed with SIGKILL part-way, then rerun: complete records unchanged, incomplete jobs
resumed from their checkpoints with a continuous curve, and the report complete."""

import os
import signal
import subprocess
import time

import pytest

from harness.config import jobs_for
from harness.records import Record, read_json
from tests.conftest import ROOT, harness_cmd

pytestmark = pytest.mark.slow


def _wait(cond, timeout, what):
    t0 = time.time()
    while time.time() - t0 < timeout:
        if cond():
            return
        time.sleep(0.2)
    raise AssertionError(f"timed out waiting for {what}")


def test_sigkill_then_rerun_resumes(tmp_path):
    _, jobs = jobs_for("tch/resume", "smoke")
    short = Record(next(j for j in jobs if j.algorithm == "sac").record_dir(tmp_path))
    long = Record(next(j for j in jobs if j.algorithm == "td3").record_dir(tmp_path))
    cmd = harness_cmd("run", "tch/resume", "--profile", "smoke", "--results", str(tmp_path), "--workers", "2", "--no-progress")
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        def ready():
            latest = long.checkpoint_dir / "latest.json"
            return short.state() == "complete" and latest.exists() and read_json(latest)["step"] >= 1000 and long.state() == "incomplete"
        _wait(ready, 240, "one complete record and one checkpointed incomplete job")
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert long.state() == "incomplete"
    ck_step = read_json(long.checkpoint_dir / "latest.json")["step"]
    rows_before = [r for r in long.curve() if r["step"] <= ck_step]
    frozen = {p.name: p.read_bytes() for p in short.path.iterdir() if p.is_file()}

    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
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
    report = (tmp_path / "smoke" / "tch" / "REPORT.md").read_text()
    assert "| resume | 2 | 0 | 0 |" in report
