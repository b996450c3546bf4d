"""Task jobs: one Python function per job, for supervised learning and analyses (DDA, LSB, ...).

A method in a chapter config names its function as ``entry: module:function``. The function is
called as ``fn(ctx)`` with a :class:`TaskContext` and returns a dict of final metrics; it logs
per-iteration rows (``ctx.log_row``, written to ``curve.csv`` atomically after each row) and its
progress (``ctx.progress``). If the function has a ``params_class`` attribute (a dataclass), the
config's ``params`` are checked against its fields when the config is loaded, and
``ctx.params_obj`` holds the instance.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from harness.algorithms import import_object
from harness.records import Record, write_csv_atomic, write_json_atomic
from harness.seeding import seed_everything


@dataclass
class TaskContext:
    """What a task function gets: its identity, parameters, data set, seed and record folder."""

    job: Any
    record: Record
    data_dir: str | None
    rows: list[dict[str, Any]] = field(default_factory=list)
    t0: float = field(default_factory=time.perf_counter)

    @property
    def seed(self) -> int:
        return self.job.seed

    @property
    def params(self) -> dict[str, Any]:
        return self.job.config["params"]

    @property
    def dataset(self) -> dict[str, Any]:
        """The data set's settings (the ``kwargs`` of its entry under ``envs`` in the config)."""
        return self.job.config["dataset"]

    @property
    def path(self) -> Path:
        return self.record.path

    @property
    def params_obj(self):
        cls = getattr(import_object(self.job.config["entry"]), "params_class", None)
        return cls(**self.params) if cls is not None else None

    def elapsed(self) -> float:
        return time.perf_counter() - self.t0

    def log_row(self, row: dict[str, Any]) -> None:
        """Append one row (e.g. one DDA iteration) to ``curve.csv``; ``wall_time_s`` is added."""
        self.rows.append({**row, "wall_time_s": row.get("wall_time_s", self.elapsed())})
        write_csv_atomic(self.record.curve_path, self.rows)

    def progress(self, done: float, total: float) -> None:
        write_json_atomic(self.record.progress_path, {
            "step": int(round(100 * done / total)) if total else 0, "total": 100,
            "wall_time_s": self.elapsed(), "pid": os.getpid(),
            "resumed_from_step": 0, "attempt_wall_time_s": self.elapsed()})  # a task restarts from scratch


def run_task_job(job, rec: Record, data_dir: str | None = None) -> dict[str, Any]:
    seed_everything(job.seed, torch_threads=job.config.get("torch_threads", 1))
    fn = import_object(job.config["entry"])
    # Task jobs restart from scratch after a crash: drop what an earlier attempt logged.
    if rec.curve_path.exists():
        rec.curve_path.unlink()
    ctx = TaskContext(job, rec, data_dir)
    metrics = fn(ctx)
    if not isinstance(metrics, dict):
        raise TypeError(f"task entry {job.config['entry']} returned {type(metrics).__name__}, expected a dict of metrics")
    ctx.progress(1, 1)
    return {**metrics, "task_wall_time_s": ctx.elapsed(), "n_rows": len(ctx.rows)}
