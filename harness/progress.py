"""A progress display over a sweep: one bar over all env steps (or jobs), fed by progress.json files."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from harness.config import Job
from harness.records import Record


class SweepProgress:
    """tqdm bar whose total is the sweep's env steps; jobs report through their ``progress.json``."""

    def __init__(self, jobs: list[Job], results_root: Path, enabled: bool = True):
        self.jobs = jobs
        self.records = {job.name: Record(job.record_dir(results_root)) for job in jobs}
        # RL jobs count env steps; task jobs report percent done.
        self.totals = {job.name: int(job.config.get("total_timesteps", 100)) for job in jobs}
        self.finished: dict[str, str] = {}
        self.enabled = enabled
        self.bar = None
        self._last_poll = 0.0
        # Not a terminal (CI, nohup): one line per finished job instead of a redrawn bar.
        self.lines = enabled and not sys.stderr.isatty()
        if enabled and not self.lines:
            from tqdm import tqdm

            self.bar = tqdm(
                total=sum(self.totals.values()), unit="step" if all(j.kind == "rl" for j in jobs) else "unit", unit_scale=True, dynamic_ncols=True,
                mininterval=0.5, desc="sweep", file=sys.stderr,
                bar_format="{desc}: {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt} [{elapsed}<{remaining}] {postfix}",
            )
            self._postfix()

    def _postfix(self) -> None:
        if self.bar is None:
            return
        counts: dict[str, int] = {}
        for s in self.finished.values():
            counts[s] = counts.get(s, 0) + 1
        running = len(self.jobs) - len(self.finished)
        self.bar.set_postfix_str(
            f"done {counts.get('done', 0)} skipped {counts.get('skipped', 0)} failed {counts.get('failed', 0)} left {running}",
            refresh=False,
        )

    def poll(self, force: bool = False) -> None:
        if self.bar is None:
            return
        now = time.monotonic()
        if not force and now - self._last_poll < 1.0:
            return
        self._last_poll = now
        done = 0
        for name, rec in self.records.items():
            if name in self.finished:
                done += self.totals[name]
                continue
            p = rec.progress()
            if p:
                done += min(int(p.get("step", 0)), self.totals[name])
        self.bar.n = done
        self._postfix()
        self.bar.refresh()

    def job_finished(self, result: dict) -> None:
        self.finished[result["job"]] = result["status"]
        if self.lines:
            took = f" in {result['wall_time_s']:.0f} s" if result.get("wall_time_s") is not None else ""
            err = f": {result.get('error', '')}" if result["status"] == "failed" else ""
            print(f"[{len(self.finished)}/{len(self.jobs)}] {result['status']} {result['label']}{took}{err}",
                  file=sys.stderr, flush=True)
        if self.bar is not None:
            if result["status"] == "failed":
                self.bar.write(f"FAILED {result['label']}: {result.get('error', '')}")
            self.poll(force=True)

    def close(self) -> None:
        if self.bar is not None:
            self.poll(force=True)
            self.bar.close()
