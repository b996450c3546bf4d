"""The Ray executor: the same records as the local one, and a killed worker's job retried.

The job to kill stops itself right after its checkpoint at step 500 (the runner's test hook,
``AZIZ_TEST_STOP``, passed to Ray's workers), so the retry's resume point is known in advance.
"""

import os

import pytest

from harness.config import jobs_for
from harness.executors import connect_ray, run_jobs
from harness.records import Record, read_json
from harness.rl import STOP_HOOK_ENV, STOP_MARKER
from tests.helpers import curve_without_times, metrics_without_times

ray = pytest.importorskip("ray")
pytestmark = [pytest.mark.ray, pytest.mark.xdist_group("ray")]  # one xdist worker runs every Ray test, one after another


@pytest.fixture(scope="module")
def local_ray():
    # read by the Ray workers: td3 jobs end their process after the checkpoint at step 500, td3_term
    # jobs send themselves SIGTERM at step 300
    os.environ[STOP_HOOK_ENV] = "td3:500:exit,td3_term:300:term"
    try:
        connect_ray(None, 2)
        yield
    finally:
        ray.shutdown()
        del os.environ[STOP_HOOK_ENV]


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
    res = run_jobs(jobs, tmp_path, executor="ray", workers=2, show_progress=False)
    assert [r["status"] for r in res] == ["done", "done"]
    died = read_json(rec.path / STOP_MARKER)
    s = rec.summary()
    assert died["step"] == 500 and s["status"] == "done" and s["pid"] != died["pid"]
    assert s["metrics"]["resumed_from_step"] == 500
    assert [r["step"] for r in rec.curve()] == list(range(250, 2501, 250))


def test_a_ray_worker_sent_sigterm_is_retried_from_its_checkpoint(tmp_path, local_ray):
    """SIGTERM to a worker (a node shutting down): the job checkpoints and its worker exits; Ray
    retries it and the retry resumes from that checkpoint, not a failed job."""
    _, jobs = jobs_for("tch/ray_term", "smoke")
    rec = Record(jobs[0].record_dir(tmp_path))
    res = run_jobs(jobs, tmp_path, executor="ray", workers=2, show_progress=False)
    assert [r["status"] for r in res] == ["done"], res
    stopped = read_json(rec.path / STOP_MARKER)
    s = rec.summary()
    assert stopped["action"] == "term" and s["status"] == "done" and s["pid"] != stopped["pid"]
    assert s["metrics"]["resumed_from_step"] == 300
    assert [r["step"] for r in rec.curve()] == [200, 400, 600]
    assert not list(rec.path.glob("summary.failed-*"))
