"""Executors: run a list of jobs and return one status per job.

``local``: worker processes on this machine (``spawn``, so every worker starts from a clean
interpreter state), each running one job at a time. A worker that dies (killed, out of memory) is
replaced and its job retried up to ``max_retries`` times, like Ray's task retries. Workers die with
the sweep: each asks the kernel for SIGKILL when its parent goes (``PR_SET_PDEATHSIG``; elsewhere a
thread watches the parent), so a killed sweep leaves no worker behind holding a record's lock. On
SIGINT or SIGTERM the sweep starts no new job and sends SIGTERM to the running ones: an RL job
checkpoints at its next rollout boundary and stops (:mod:`harness.stopping`); whatever has not
stopped within :data:`CHECKPOINT_GRACE_S` (or at a second Ctrl-C) is killed and keeps its last
periodic checkpoint. The sweep then raises :class:`~harness.errors.Interrupted` saying what became
of each job. A worker sent SIGTERM from outside the sweep stops the same way, and its job is retried
from the checkpoint it left.

``ray``: one Ray task per job, one CPU each, retried by Ray if its worker process dies
(``max_retries``); a worker sent SIGTERM (a node shutting down, a preemption) checkpoints its job and
exits as a killed one would, so that its job is retried from that checkpoint too. ``address=None`` starts a local Ray; otherwise it connects to a running
cluster, ships the code as the job's ``working_dir`` and expects ``results_root`` on storage every
node can write (a shared filesystem). The address is checked before anything starts, and a cluster
that does not answer within :data:`RAY_CONNECT_TIMEOUT_S` is an error, not a hang.
"""

from __future__ import annotations

import collections
import ctypes
import multiprocessing as mp
import multiprocessing.connection as mp_connection
import os
import re
import signal
import socket
import sys
import threading
import time
from pathlib import Path
from typing import Any

from harness import stopping
from harness.checkpoints import resume_plan
from harness.config import CHAPTERS_ENV, Job
from harness.errors import HarnessError, Interrupted, unknown
from harness.progress import SweepProgress
from harness.records import Record
from harness.rl import STOP_HOOK_ENV
from harness.runner import run_job

EXECUTORS = ("local", "ray")
REPO_ROOT = Path(__file__).resolve().parents[1]
# How long a stopped worker gets to exit after SIGTERM before it is sent SIGKILL: an idle one, and
# one running a job, which checkpoints first (a replay buffer of a million transitions takes seconds).
STOP_GRACE_S = 5.0
CHECKPOINT_GRACE_S = 60.0
# How long to wait for a Ray cluster's port to answer before giving up.
RAY_CONNECT_TIMEOUT_S = 20.0
RAY_CLIENT_PORT = 10001  # the default port of ``ray://`` addresses (Ray Client)
_RAY_ADDRESS = re.compile(r"^(?P<scheme>ray://)?(?P<host>[A-Za-z0-9._-]+|\[[0-9A-Fa-f:.]+\])(?::(?P<port>\d{1,5}))?$")
# Environment variables a Ray worker on another node needs from the driver's environment.
RAY_PASSED_ENV = (CHAPTERS_ENV, STOP_HOOK_ENV)


def default_workers() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1))


def _failed(job: Job, results_root: Path, error: str) -> dict[str, Any]:
    """The status of a job that the executor lost (the job itself had no chance to record it)."""
    return {"job": job.name, "label": job.label, "record": str(job.record_dir(results_root)), "status": "failed", "error": error}


def _worker_init() -> None:
    # One BLAS/OpenMP thread per worker: jobs are parallel across processes, not within them.
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ.setdefault("MKL_NUM_THREADS", "1")


# -- local ------------------------------------------------------------------------------------

PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def _die_with_parent(parent_pid: int) -> None:
    """SIGKILL this process when ``parent_pid`` exits, so that no worker outlives its sweep."""
    armed = False
    if sys.platform.startswith("linux"):
        try:
            armed = ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL) == 0
        except (OSError, AttributeError):
            armed = False
    if os.getppid() != parent_pid:  # the parent died before the request took effect
        os._exit(1)
    if not armed:
        def watch() -> None:
            while os.getppid() == parent_pid:
                time.sleep(1.0)
            os._exit(1)

        threading.Thread(target=watch, daemon=True, name="parent-watch").start()


def _worker_main(conn, parent_pid: int, results_root: str, data_dir: str | None) -> None:
    """A local worker: runs the jobs it is sent (``None`` ends it) and sends back each status."""
    _die_with_parent(parent_pid)
    # Ctrl-C reaches the whole process group; the sweep decides what stops (and stops us with SIGTERM).
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _worker_init()
    while True:
        try:
            job = conn.recv()
        except EOFError:  # the sweep went away
            return
        if job is None:
            return
        try:
            res = run_job(job, results_root, data_dir)
        except stopping.JobStopped as exc:  # checkpointed on SIGTERM: the job resumes from it
            sys.exit(128 + exc.signum)
        except Exception as exc:  # the harness itself failed around the job
            res = _failed(Job.from_dict(job), Path(results_root), f"{type(exc).__name__}: {exc}")
        conn.send(res)
        if stopping.requested() is not None:  # asked to stop while the job finished: take no other
            return


class _Worker:
    """One worker process, its end of the pipe and the job it is running (``None`` when idle)."""

    def __init__(self, ctx, results_root: Path, data_dir: str | None):
        self.conn, child_conn = ctx.Pipe()
        # Not daemonic, so that a job may start processes of its own; _die_with_parent and
        # _stop_workers see to it that a worker never outlives the sweep.
        self.proc = ctx.Process(target=_worker_main, args=(child_conn, os.getpid(), str(results_root), data_dir))
        self.proc.start()
        child_conn.close()
        self.job: Job | None = None

    def assign(self, job: Job) -> None:
        self.job = job
        self.conn.send(job.to_dict())

    def result(self) -> dict[str, Any] | None:
        """The finished job's status, or ``None`` when the worker died without sending one."""
        try:
            return self.conn.recv() if self.conn.poll() else None
        except (EOFError, OSError):
            return None


def _stop_workers(pool: list[_Worker], now: bool) -> None:
    """Idle workers are told to exit; with ``now``, or when they do not, SIGTERM and then SIGKILL.
    Workers with a job get :data:`CHECKPOINT_GRACE_S` to checkpoint it, others :data:`STOP_GRACE_S`;
    a second interrupt while they do kills them at once."""
    busy = [w for w in pool if w.job is not None and w.proc.is_alive()]
    for w in pool:
        if now or w.job is not None:
            w.proc.terminate()
        else:
            try:
                w.conn.send(None)
            except OSError:
                w.proc.terminate()
    grace = CHECKPOINT_GRACE_S if busy else STOP_GRACE_S
    if busy:
        print(f"stopping {len(busy)} running job(s): an RL job checkpoints at its next rollout boundary first "
              f"(up to {grace:.0f} s; Ctrl-C again stops them at once)", file=sys.stderr, flush=True)
    deadline = time.monotonic() + grace
    try:
        for w in pool:
            w.proc.join(max(0.0, deadline - time.monotonic()))
    except KeyboardInterrupt:
        pass
    finally:
        for w in pool:
            if w.proc.is_alive():
                w.proc.kill()
                w.proc.join()
            w.conn.close()
        pool.clear()


def _resume_point(job: Job, results_root: Path) -> str:
    """``job``'s label and where a rerun resumes it, for the message of an interrupted sweep."""
    rec = Record(job.record_dir(results_root))
    if rec.state() == "complete":
        return f"{job.label}: complete"
    return f"{job.label}: {resume_plan(rec).describe()}"


def run_local(jobs: list[Job], results_root: Path, workers: int, data_dir: str | None = None,
              progress: SweepProgress | None = None, max_retries: int = 2) -> list[dict[str, Any]]:
    ctx = mp.get_context("spawn")
    results: dict[str, dict[str, Any]] = {}
    deaths = collections.Counter()
    pending = collections.deque(jobs)
    pool: list[_Worker] = []

    def finish(job: Job, res: dict[str, Any]) -> None:
        results[job.name] = res
        if progress:
            progress.job_finished(res)

    try:
        while pending or any(w.job is not None for w in pool):
            for w in pool:
                if w.job is None and pending:
                    w.assign(pending.popleft())
            while pending and len(pool) < workers:  # workers start as there is work for them
                pool.append(_Worker(ctx, results_root, data_dir))
                pool[-1].assign(pending.popleft())
            busy = [w for w in pool if w.job is not None]
            ready = set(mp_connection.wait([w.conn for w in busy] + [w.proc.sentinel for w in busy], timeout=1.0))
            for w in busy:
                if w.conn not in ready and w.proc.sentinel not in ready:
                    continue
                job, w.job = w.job, None
                res = w.result()
                if res is not None:
                    finish(job, res)
                if not w.proc.is_alive() or res is None:
                    w.proc.join(STOP_GRACE_S)
                    w.conn.close()
                    pool.remove(w)
                if res is None:  # the worker died mid-job: retried (resuming from its checkpoint) or given up
                    deaths[job.name] += 1
                    if deaths[job.name] > max_retries:
                        finish(job, _failed(job, results_root, f"worker process died {deaths[job.name]} times "
                                                               f"(last exit code {w.proc.exitcode})"))
                    else:
                        pending.appendleft(job)
            if progress:
                progress.poll()
    except KeyboardInterrupt as exc:
        running = [w.job for w in pool if w.job is not None]
        _stop_workers(pool, now=True)
        raise Interrupted(getattr(exc, "signum", signal.SIGINT), list(results.values()),
                          [_resume_point(job, results_root) for job in running], [job.label for job in pending]) from None
    finally:
        _stop_workers(pool, now=False)
    return [results[job.name] for job in jobs]


# -- Ray --------------------------------------------------------------------------------------

def parse_ray_address(address: str) -> tuple[str, int] | None:
    """``HOST:PORT`` (a cluster's GCS, as ``ray start --head`` prints it), ``ray://HOST[:PORT]``
    (Ray Client) or ``auto`` (the cluster started on this machine) → ``(host, port)``, or ``None``
    for ``auto``. Raises :class:`HarnessError` for anything else."""
    if address == "auto":
        return None
    m = _RAY_ADDRESS.match(address)
    port = m and (m["port"] or (str(RAY_CLIENT_PORT) if m["scheme"] else None))
    if not m or port is None or not 0 < int(port) < 65536:
        raise HarnessError(f"--address {address!r} is not a Ray address (accepted: HOST:PORT with PORT 1-65535, "
                           f"ray://HOST[:PORT], auto)")
    return m["host"].strip("[]"), int(port)


def check_ray_reachable(address: str, timeout_s: float = RAY_CONNECT_TIMEOUT_S) -> None:
    """Raise :class:`HarnessError` unless the cluster's port at ``address`` accepts a connection
    within ``timeout_s`` (``ray.init`` itself would wait far longer, or for ever)."""
    host_port = parse_ray_address(address)
    if host_port is None:
        return
    try:
        socket.create_connection(host_port, timeout=timeout_s).close()
    except OSError as exc:
        reason = "timed out" if isinstance(exc, socket.timeout) else (exc.strerror or type(exc).__name__)
        raise HarnessError(f"no Ray cluster answers at {address!r} within {timeout_s:.0f} s ({reason}); "
                           f"start one with `ray start --head`, or leave out --address for a local Ray") from None


def connect_ray(address: str | None, workers: int) -> None:
    """Start a local Ray with ``workers`` CPUs (``address=None``) or join the cluster at ``address``."""
    import ray  # an optional dependency, and seconds to import: only when Ray is asked for

    if ray.is_initialized():
        return
    passed = {k: os.environ[k] for k in RAY_PASSED_ENV if os.environ.get(k)}
    if address is None:
        # address="local": always a new Ray on this machine, never a cluster that `ray start` left
        # behind (ray.init() without an address joins one if it finds it, and then refuses num_cpus)
        ray.init(address="local", num_cpus=workers, include_dashboard=False, log_to_driver=False, configure_logging=False,
                 runtime_env={"env_vars": {"PYTHONPATH": str(REPO_ROOT), "OMP_NUM_THREADS": "1", **passed}})
        return
    check_ray_reachable(address)
    try:
        ray.init(address=address, log_to_driver=False, runtime_env={
            "working_dir": str(REPO_ROOT),
            "excludes": [".venv/", "results/", ".git/", "**/__pycache__/"],
            "env_vars": {"OMP_NUM_THREADS": "1", **passed},
        })
    except (ConnectionError, RuntimeError, ValueError) as exc:
        first_line = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise HarnessError(f"cannot join the Ray cluster at {address!r}: {first_line}") from None


def run_ray(jobs: list[Job], results_root: Path, workers: int, address: str | None = None,
            data_dir: str | None = None, progress: SweepProgress | None = None, max_retries: int = 3) -> list[dict[str, Any]]:
    import ray  # see connect_ray

    connect_ray(address, workers)
    remote = ray.remote(num_cpus=1, max_retries=max_retries)(_ray_job)
    refs = {remote.remote(job.to_dict(), str(results_root), data_dir): job for job in jobs}
    results: dict[str, dict[str, Any]] = {}
    pending = list(refs)
    try:
        while pending:
            ready, pending = ray.wait(pending, num_returns=1, timeout=1.0)
            for ref in ready:
                job = refs[ref]
                try:
                    res = ray.get(ref)
                except Exception as exc:  # retries exhausted or the task could not run
                    first_line = str(exc).splitlines()[0] if str(exc) else ""
                    res = _failed(job, results_root, f"ray: {type(exc).__name__}: {first_line}")
                results[job.name] = res
                if progress:
                    progress.job_finished(res)
            if progress:
                progress.poll()
    except KeyboardInterrupt as exc:
        left = [refs[ref] for ref in pending]
        running = {job.name for job in left if Record(job.record_dir(results_root)).running() is not None}
        for ref in pending:
            ray.cancel(ref, force=True)
        raise Interrupted(getattr(exc, "signum", signal.SIGINT), list(results.values()),
                          [_resume_point(job, results_root) for job in left if job.name in running],
                          [job.label for job in left if job.name not in running]) from None
    return [results[job.name] for job in jobs]


def _ray_job(job: dict[str, Any], results_root: str, data_dir: str | None) -> dict[str, Any]:
    _worker_init()
    try:
        return run_job(job, results_root, data_dir)
    except stopping.JobStopped as exc:
        # SIGTERM (a node shutting down, a preemption): the job checkpointed. The worker ends as a killed
        # one would, so that Ray retries the task (max_retries) and the retry resumes from the checkpoint;
        # a task that raised would be reported failed instead.
        sys.stderr.flush()
        os._exit(128 + exc.signum)


def run_jobs(jobs: list[Job], results_root: Path, executor: str = "local", workers: int | None = None,
             address: str | None = None, data_dir: str | None = None, show_progress: bool = True) -> list[dict[str, Any]]:
    if executor not in EXECUTORS:
        raise unknown("executor", executor, EXECUTORS)
    if address is not None:
        parse_ray_address(address)
    if not jobs:  # nothing to run: no worker, no Ray
        return []
    workers = workers or default_workers()
    progress = SweepProgress(jobs, results_root, enabled=show_progress)
    try:
        if executor == "local":
            return run_local(jobs, results_root, workers, data_dir, progress)
        return run_ray(jobs, results_root, workers, address, data_dir, progress)
    finally:
        progress.close()
