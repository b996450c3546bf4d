"""The Ray executor on a two-node cluster on this machine: ``ray start --head`` and a second
``ray start --address`` with its own CPU and resources.

A smoke sweep spreads over both nodes; every job holds right after its checkpoint at step 200
(the runner's test hook, ``AZIZ_TEST_STOP``), so that when the worker node is killed one job is
known to be running there. That job is retried on the head and resumes from its checkpoint; the
records equal a local run's apart from timings (the resumed job's up to its checkpoint, since a
resumed run starts a fresh episode).
"""

import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from harness.config import jobs_for
from harness.executors import connect_ray, run_jobs
from harness.records import Record, read_json
from harness.rl import STOP_HOOK_ENV, STOP_MARKER, STOP_RELEASE
from tests.conftest import slack
from tests.helpers import curve_without_times, metrics_without_times

ray = pytest.importorskip("ray")
pytestmark = [pytest.mark.ray, pytest.mark.slow, pytest.mark.xdist_group("ray")]  # the Ray tests share one xdist worker

RAY = str(Path(sys.executable).with_name("ray"))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _node(tmp_path, name, *args):
    """One ``ray start --block`` in its own process group, so that killing the group kills the node."""
    log = open(tmp_path / f"{name}.log", "w")
    return subprocess.Popen([RAY, "start", *args, "--block", "--disable-usage-stats"], stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)


def _stop(node):
    if node.poll() is None:
        os.killpg(node.pid, signal.SIGTERM)
        try:
            node.wait(timeout=15)
        except subprocess.TimeoutExpired:
            pass
    try:
        os.killpg(node.pid, signal.SIGKILL)  # what the node left behind in its group
    except ProcessLookupError:
        pass
    node.wait()


def _wait(cond, timeout, what):
    deadline = time.monotonic() + timeout
    while not cond():
        assert time.monotonic() < deadline, f"never happened: {what}"
        time.sleep(0.2)


def _alive(pid: int) -> bool:
    """Running (a zombie, killed but not yet reaped by its new parent, counts as gone)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError, IndexError):
        return False
    return state != "Z"


def _descends_from(pid: int, ancestor: int) -> bool:
    while pid > 1:
        if pid == ancestor:
            return True
        try:
            pid = int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            return False
    return False


def _port_open(port: int) -> bool:
    try:
        socket.create_connection(("127.0.0.1", port), timeout=1).close()
        return True
    except OSError:
        return False


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="finds each job's node through /proc")
def test_two_node_sweep_survives_losing_its_worker_node(tmp_path, monkeypatch):
    _, jobs = jobs_for("tch/basic", "smoke")
    local = run_jobs(jobs, tmp_path / "local", executor="local", workers=2, show_progress=False)
    assert [r["status"] for r in local] == ["done"] * len(jobs)

    port = _free_port()
    address = f"127.0.0.1:{port}"
    head = _node(tmp_path, "head", "--head", f"--port={port}", "--num-cpus=1", "--include-dashboard=false")
    worker = None
    root = tmp_path / "cluster"
    try:
        _wait(lambda: _port_open(port), 300, "the head node's port")
        worker = _node(tmp_path, "worker", f"--address={address}", "--num-cpus=1", '--resources={"worker_node": 1}')
        monkeypatch.setenv(STOP_HOOK_ENV, "*:200:hold")  # passed to the cluster's workers by connect_ray
        connect_ray(address, 2)
        _wait(lambda: sum(n["Alive"] for n in ray.nodes()) == 2, 300, "two live nodes")

        out = {}
        sweep = threading.Thread(target=lambda: out.setdefault(
            "res", run_jobs(jobs, root, executor="ray", address=address, workers=2, show_progress=False)))
        sweep.start()
        markers = [job.record_dir(root) / STOP_MARKER for job in jobs]
        _wait(lambda: sum(m.exists() for m in markers) == 2, 900, "a job holding on each node")
        held = {job.name: read_json(m)["pid"] for job, m in zip(jobs, markers) if m.exists()}
        held_at = {job.name: read_json(m)["step"] for job, m in zip(jobs, markers) if m.exists()}
        on_worker = [name for name, pid in held.items() if _descends_from(pid, worker.pid)]
        assert len(on_worker) == 1, f"the sweep did not spread over both nodes: {held}"

        # The node is lost with every process on it: Ray's worker processes leave the node's process group,
        # so the job it ran is killed too (else it may finish its step before it notices its raylet is gone).
        os.killpg(worker.pid, signal.SIGKILL)
        worker.wait()
        for name in on_worker:
            try:
                os.kill(held[name], signal.SIGKILL)
            except ProcessLookupError:
                pass
        _wait(lambda: not all(_alive(held[name]) for name in on_worker), 60, "the worker node's job gone")
        for job in jobs:  # let the held job go on, and the queued ones pass their step 200
            job.record_dir(root).mkdir(parents=True, exist_ok=True)
            (job.record_dir(root) / STOP_RELEASE).touch()
        sweep.join(timeout=slack(1200))
        assert not sweep.is_alive()
    finally:
        ray.shutdown()
        for node in (worker, head):
            if node is not None:
                _stop(node)

    assert [r["status"] for r in out["res"]] == ["done"] * len(jobs)
    for job in jobs:
        a, b = Record(job.record_dir(tmp_path / "local")), Record(job.record_dir(root))
        if job.name in on_worker:  # retried on the head, from its checkpoint
            s = b.summary()
            # the first rollout boundary at or past step 200: 200 for SAC, 256 for PPO (n_steps 128)
            assert s["pid"] != held[job.name] and s["metrics"]["resumed_from_step"] == held_at[job.name]
            assert [r["step"] for r in b.curve()] == [r["step"] for r in a.curve()]
            assert curve_without_times(b)[:1] == curve_without_times(a)[:1], job.label
        else:
            assert curve_without_times(a) == curve_without_times(b), job.label
            assert metrics_without_times(a) == metrics_without_times(b), job.label
