"""Shared checks for the sweep tests."""

from harness.records import Record

TIMING_KEYS = {"wall_time_s", "train_wall_time_s", "steps_per_s"}


def curve_without_times(rec: Record):
    return [{k: v for k, v in row.items() if k not in TIMING_KEYS} for row in rec.curve()]


def metrics_without_times(rec: Record):
    return {k: v for k, v in (rec.summary() or {}).get("metrics", {}).items() if k not in TIMING_KEYS}
