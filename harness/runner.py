"""Run one job and leave its record: ``job.json`` first, ``summary.json`` last.

The summary holds the resolved config, seed, versions, git commit, host, wall time, status, the
error and traceback if the job failed, and the job's final and best metrics. A job that raises is
recorded as failed; :func:`run_job` itself never raises for a job's own error, so a sweep goes on.
"""

from __future__ import annotations

import datetime as _dt
import fcntl
import os
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

from harness.algorithms import implementation_of
from harness.config import Job
from harness.errors import unknown
from harness.records import LOCK, Record, write_json_atomic
from harness.rl import run_rl_job
from harness.task import run_task_job
from harness.versions import git_commit, host, versions

KIND_RUNNERS: dict[str, Callable[..., dict[str, Any]]] = {"rl": run_rl_job, "task": run_task_job}


def _provenance(job: Job) -> dict[str, Any]:
    """What job.json and the summary say besides the config: an RL job's kernels (``implementation``)."""
    if job.kind != "rl":
        return {}
    try:
        return {"implementation": implementation_of(job.config["algo"], job.config.get("hyperparams") or {})}
    except ImportError:  # the job's own run reports the missing package
        return {}


def _kind_runner(kind: str) -> Callable[..., dict[str, Any]]:
    if kind not in KIND_RUNNERS:
        raise unknown("job kind", kind, list(KIND_RUNNERS))
    return KIND_RUNNERS[kind]


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")


# `status` tests the lock for a moment (see Record.running); a job that finds it taken tries again for
# this long before it calls the record busy, so a status loop never makes a sweep skip a job.
LOCK_WAIT_S = 1.0


def acquire_lock(fh, wait_s: float = LOCK_WAIT_S) -> bool:
    """Take ``fh``'s exclusive lock, trying again for ``wait_s``; False when another process holds it."""
    deadline = time.monotonic() + wait_s
    while True:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return True
        except BlockingIOError:
            if time.monotonic() >= deadline:
                return False
            time.sleep(0.05)


def run_job(job: Job | dict[str, Any], results_root: str | Path, data_dir: str | None = None) -> dict[str, Any]:
    """Run ``job`` unless its record is complete. Returns ``{job, status, record, ...}``.

    ``status`` is ``done``, ``skipped`` (already complete), ``failed`` or ``busy`` (another
    process holds the record's lock). A corrupt record's files are set aside and the job run again;
    ``corrupt`` in the result then says why.
    """
    if isinstance(job, dict):
        job = Job.from_dict(job)
    rec = Record(job.record_dir(results_root))
    base = {"job": job.name, "label": job.label, "record": str(rec.path)}
    if rec.state() == "complete":
        return {**base, "status": "skipped"}
    rec.path.mkdir(parents=True, exist_ok=True)
    # "a+", not "w": opening must not truncate the pid that the lock's holder wrote into it.
    lock_fh = open(rec.path / LOCK, "a+")
    if not acquire_lock(lock_fh):
        lock_fh.seek(0)
        holder = lock_fh.read().strip()
        lock_fh.close()
        return {**base, "status": "busy", "error": f"running in another process (pid {holder or 'unknown'})"}
    try:
        lock_fh.truncate(0)
        lock_fh.write(str(os.getpid()))
        lock_fh.flush()
        if rec.state() == "complete":  # finished by another process while we waited
            return {**base, "status": "skipped"}
        corrupt = rec.check()
        if corrupt is not None:  # kept aside for inspection, like a failed summary, and rerun from the start
            rec.set_aside()
            base["corrupt"] = corrupt
        previous = rec.summary()
        if previous is not None:  # a failed attempt: keep it beside the new one
            os.replace(rec.summary_path, rec.path / f"summary.failed-{int(time.time())}.json")
        # which kernels train an RL job (outside the config hash; metrics.implementation says what the
        # last attempt used, which differs when it resumed a checkpoint made with other kernels)
        provenance = _provenance(job)
        write_json_atomic(rec.job_path, {**job.to_dict(), "config_hash": job.config_hash, **provenance, "started": _now()})
        summary: dict[str, Any] = {
            **job.to_dict(),
            "config_hash": job.config_hash,
            **provenance,
            "versions": versions(),
            "git_commit": git_commit(),
            "host": host(),
            "started": _now(),
            "pid": os.getpid(),
        }
        t0 = time.perf_counter()
        try:
            metrics = _kind_runner(job.kind)(job, rec, data_dir=data_dir)
            summary.update(status="done", metrics=metrics, error=None, traceback=None)
            if "implementation" in metrics:  # the model's own, which a resumed checkpoint decides
                summary["implementation"] = metrics["implementation"]
        except Exception as exc:  # the job's own failure: recorded, never raised
            summary.update(status="failed", metrics=None, error=f"{type(exc).__name__}: {exc}", traceback=traceback.format_exc())
        # ``wall_time_s`` is the job's whole time, earlier attempts it resumed from included (an RL job
        # reports theirs as ``resumed_wall_time_s``); ``attempt_wall_time_s`` is this attempt's alone.
        summary["attempt_wall_time_s"] = time.perf_counter() - t0
        summary["wall_time_s"] = summary["attempt_wall_time_s"] + float((summary["metrics"] or {}).get("resumed_wall_time_s") or 0.0)
        summary["finished"] = _now()
        write_json_atomic(rec.summary_path, summary)
        out = {**base, "status": summary["status"], "wall_time_s": summary["wall_time_s"]}
        if summary["status"] == "failed":
            out["error"] = summary["error"]
        return out
    finally:
        fcntl.flock(lock_fh, fcntl.LOCK_UN)
        lock_fh.close()
