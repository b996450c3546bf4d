"""Executors: run a list of jobs and return one status per job.

``local``: a process pool on this machine (``spawn``, so every job starts from a clean
interpreter state). A worker that dies (killed, out of memory) is replaced and its job retried up
to ``max_retries`` times, like Ray's task retries.

``ray``: one Ray task per job, one CPU each, retried by Ray if its worker process dies
(``max_retries``). ``address=None`` starts a local Ray; otherwise it connects to a running
cluster, ships the code as the job's ``working_dir`` and expects ``results_root`` on storage every
node can write (a shared filesystem).
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import os
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

from harness.config import Job
from harness.progress import SweepProgress
from harness.runner import run_job

EXECUTORS = ("local", "ray")
REPO_ROOT = Path(__file__).resolve().parents[1]


def default_workers() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1))


def _failed(job: Job, results_root: Path, error: str) -> dict[str, Any]:
    """The status of a job that the executor lost (the job itself had no chance to record it)."""
    return {"job": job.name, "label": job.label, "record": str(job.record_dir(results_root)), "status": "failed", "error": error}


def _worker_init() -> None:
    # One BLAS/OpenMP thread per worker: jobs are parallel across processes, not within them.
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ.setdefault("MKL_NUM_THREADS", "1")


def run_local(jobs: list[Job], results_root: Path, workers: int, data_dir: str | None = None,
              progress: SweepProgress | None = None, max_retries: int = 2) -> list[dict[str, Any]]:
    results: dict[str, dict[str, Any]] = {}
    attempts = {job.name: 0 for job in jobs}
    pending = list(jobs)
    ctx = mp.get_context("spawn")
    while pending:
        lost: list[Job] = []
        with cf.ProcessPoolExecutor(max_workers=min(workers, len(pending)), mp_context=ctx, initializer=_worker_init) as pool:
            futures = {pool.submit(run_job, job.to_dict(), str(results_root), data_dir): job for job in pending}
            not_done = set(futures)
            while not_done:
                finished, not_done = cf.wait(not_done, timeout=1.0, return_when=cf.FIRST_COMPLETED)
                for fut in finished:
                    job = futures[fut]
                    try:
                        res = fut.result()
                    except BrokenProcessPool:
                        lost.append(job)
                        continue
                    except Exception as exc:  # the harness itself failed in the worker
                        res = _failed(job, results_root, f"{type(exc).__name__}: {exc}")
                    results[job.name] = res
                    if progress:
                        progress.job_finished(res)
                if progress:
                    progress.poll()
        pending = []
        for job in lost:
            attempts[job.name] += 1
            if attempts[job.name] > max_retries:
                res = _failed(job, results_root, f"worker process died {attempts[job.name]} times")
                results[job.name] = res
                if progress:
                    progress.job_finished(res)
            else:
                pending.append(job)
    return [results[job.name] for job in jobs]


def _ray_init(address: str | None, workers: int) -> None:
    import ray

    if ray.is_initialized():
        return
    if address is None:
        ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False, configure_logging=False,
                 runtime_env={"env_vars": {"PYTHONPATH": str(REPO_ROOT), "OMP_NUM_THREADS": "1"}})
    else:
        ray.init(address=address, log_to_driver=False, runtime_env={
            "working_dir": str(REPO_ROOT),
            "excludes": [".venv/", "results/", ".git/", "**/__pycache__/"],
            "env_vars": {"OMP_NUM_THREADS": "1"},
        })


def run_ray(jobs: list[Job], results_root: Path, workers: int, address: str | None = None,
            data_dir: str | None = None, progress: SweepProgress | None = None, max_retries: int = 3) -> list[dict[str, Any]]:
    import ray

    _ray_init(address, workers)
    remote = ray.remote(num_cpus=1, max_retries=max_retries)(_ray_job)
    refs = {remote.remote(job.to_dict(), str(results_root), data_dir): job for job in jobs}
    results: dict[str, dict[str, Any]] = {}
    pending = list(refs)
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
    return [results[job.name] for job in jobs]


def _ray_job(job: dict[str, Any], results_root: str, data_dir: str | None) -> dict[str, Any]:
    _worker_init()
    return run_job(job, results_root, data_dir)


def run_jobs(jobs: list[Job], results_root: Path, executor: str = "local", workers: int | None = None,
             address: str | None = None, data_dir: str | None = None, show_progress: bool = True) -> list[dict[str, Any]]:
    from harness.errors import unknown

    if executor not in EXECUTORS:
        raise unknown("executor", executor, EXECUTORS)
    workers = workers or default_workers()
    progress = SweepProgress(jobs, results_root, enabled=show_progress) if jobs else None
    try:
        if executor == "local":
            return run_local(jobs, results_root, workers, data_dir, progress)
        return run_ray(jobs, results_root, workers, address, data_dir, progress)
    finally:
        if progress:
            progress.close()
