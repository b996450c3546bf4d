"""The Ray executor: the same records as the local one, and a killed worker's job retried."""

import os
import signal
import threading
import time

import pytest

from harness.config import jobs_for
from harness.executors import run_jobs
from harness.records import Record, read_json
from tests.helpers import curve_without_times, metrics_without_times

ray = pytest.importorskip("ray")
pytestmark = pytest.mark.ray


@pytest.fixture(scope="module")
def local_ray():
    from harness.executors import _ray_init

    _ray_init(None, 2)
    yield
    ray.shutdown()


def test_ray_records_equal_local_records(tmp_path, local_ray):
    _, jobs = jobs_for("tch/basic", "smoke")
    local = run_jobs(jobs, tmp_path / "local", executor="local", workers=2, show_progress=False)
    remote = run_jobs(jobs, tmp_path / "ray", executor="ray", workers=2, show_progress=False)
    assert [r["status"] for r in local] == [r["status"] for r in remote] == ["done"] * len(jobs)
    for job in jobs:
        a, b = Record(job.record_dir(tmp_path / "local")), Record(job.record_dir(tmp_path / "ray"))
        assert curve_without_times(a) == curve_without_times(b), job.label
        assert metrics_without_times(a) == metrics_without_times(b), job.label


def test_killed_ray_worker_is_retried(tmp_path, local_ray):
    _, jobs = jobs_for("tch/resume", "smoke")
    long_job = next(j for j in jobs if j.algorithm == "td3")
    rec = Record(long_job.record_dir(tmp_path))
    out = {}
    t = threading.Thread(target=lambda: out.setdefault("res", run_jobs(jobs, tmp_path, executor="ray", workers=2, show_progress=False)))
    t.start()
    t0 = time.time()
    killed = None
    while time.time() - t0 < 240 and killed is None:
        latest = rec.checkpoint_dir / "latest.json"
        prog = rec.progress()
        if latest.exists() and read_json(latest)["step"] >= 500 and prog and prog.get("pid"):
            killed = prog["pid"]
            os.kill(killed, signal.SIGKILL)
        time.sleep(0.2)
    assert killed is not None, "the job never reached its first checkpoint"
    t.join(timeout=300)
    assert not t.is_alive()
    assert [r["status"] for r in out["res"]] == ["done", "done"]
    s = rec.summary()
    assert s["status"] == "done" and s["pid"] != killed
    assert s["metrics"]["resumed_from_step"] >= 500
    assert [r["step"] for r in rec.curve()] == list(range(250, 2501, 250))
