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


def fake_checkpoint(rec: Record, step: int, n_rows: int = 0, **meta):
    """A checkpoint folder that passes :func:`harness.rl.checkpoint_problem` without a model in it:
    a model archive holding an (empty) SB3 ``data`` entry, and a meta.json listing its size."""
    import zipfile

    from harness.records import write_json_atomic

    d = rec.checkpoint_dir / f"step_{step}"
    d.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(d / "model.zip", "w") as zf:
        zf.writestr("data", "{}")
    write_json_atomic(d / "meta.json", {"step": step, "wall_time_s": 1.0, "best_mean": 0.0, "best_step": None,
                                        "n_rows": n_rows, "next_eval": step + 1, "next_checkpoint": step + 1,
                                        "files": {"model.zip": (d / "model.zip").stat().st_size}, **meta})
    write_json_atomic(rec.checkpoint_dir / "latest.json", {"step": step, "dir": d.name})
    return d


def write_record(root, job, returns, config=None):
    """A complete RL record of ``job`` (under ``config``'s hash when given) with these evaluation returns."""
    from harness.config import config_hash
    from harness.records import write_csv_atomic, write_json_atomic

    cfg = config or job.config
    h = config_hash(cfg)
    d = root / job.profile / job.chapter / job.experiment / f"{job.algorithm}__{job.env}__seed{job.seed}__{h}"
    rows = [{"step": 200 * (i + 1), "eval_return_mean": float(r)} for i, r in enumerate(returns)]
    write_csv_atomic(d / "curve.csv", rows)
    meta = {**job.to_dict(), "config": cfg, "config_hash": h}
    write_json_atomic(d / "job.json", meta)
    write_json_atomic(d / "summary.json", {**meta, "status": "done", "metrics": {
        "final_eval_return": float(returns[-1]), "best_eval_return": float(max(returns)), "n_eval_points": len(rows)}})
    return d
