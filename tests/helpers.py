"""Shared checks for the sweep tests."""

from harness.records import Record

TIMING_KEYS = {"wall_time_s", "train_wall_time_s", "resumed_wall_time_s", "steps_per_s"}


def curve_without_times(rec: Record):
    return [{k: v for k, v in row.items() if k not in TIMING_KEYS} for row in rec.curve()]


def metrics_without_times(rec: Record):
    return {k: v for k, v in (rec.summary() or {}).get("metrics", {}).items() if k not in TIMING_KEYS}


def assert_rerun_skips_everything(chapter: str, results, env=None) -> None:
    """Rerunning a finished sweep of ``chapter`` at smoke runs nothing and fails nothing."""
    import subprocess

    from tests.conftest import ROOT, harness_cmd, slack

    p = subprocess.run(harness_cmd("run", chapter, "--profile", "smoke", "--results", str(results), "--no-report"),
                       capture_output=True, text=True, cwd=ROOT, timeout=slack(300), env=env)
    assert p.returncode == 0 and "done 0," in p.stdout and "failed 0" in p.stdout, p.stdout[-2000:]
