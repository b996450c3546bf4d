"""Time estimates for a sweep, printed before it starts.

Throughput comes first from complete records of the same algorithm and env (measured here or
wherever the records came from, rescaled to this machine's speed where the record holds its
machine's speed probe), then from the profile's ``estimated_steps_per_s``, then from the
table below: env steps per second of one job on one core of the reference machine (2-core x86_64,
torch 2.13 CPU, one torch thread), measured with ``make bench`` and the sweeps of chapter 3.
"""

from __future__ import annotations

from pathlib import Path

from harness.config import Job
from harness.records import Record
from harness.versions import recorded_probe, speed_probe

# steps/s on Hopper-v4 (one core, updates included); heavier envs are scaled by ENV_FACTOR.
# dsact, sql: chapter 3's quick records (66 and 81 steps/s beside a second job); crossq: the paper's
# (2048, 2048) critics (chapter 3's config), 0.9 steps/s measured beside two other jobs, so about 1 on
# one core of its own; with (256, 256) critics it runs at about 45. cdsac: its default oneDNN kernels,
# 1.36x SB3's SAC on Hopper-v4 and 1.57x on Humanoid-v4 in one run of bench/bench_cdsac.py on an idle
# core (90 and 59 steps/s; eager kernels, as chapter 3's earlier records, about SAC's rate).
DEFAULT_STEPS_PER_S = {"sac": 60.0, "td3": 100.0, "ddpg": 110.0, "ppo": 700.0, "tqc": 35.0, "cdsac": 80.0,
                       "dsact": 65.0, "sql": 80.0, "crossq": 1.0}
ENV_FACTOR = {"Humanoid-v4": 0.55, "Ant-v4": 0.8}
# Fixed cost per job: interpreter start, imports, env construction.
JOB_OVERHEAD_S = 6.0
# An off-policy job's steps before ``learning_starts`` take random actions and no gradient step: they
# run at about the env's own speed (MuJoCo's tasks step at well over 1000/s on one core here).
RANDOM_STEPS_PER_S = 1000.0


def measured_steps_per_s(jobs: list[Job], results_root: Path, probe_now: float | None = None,
                         rescale: bool = True) -> dict[tuple[str, str], float]:
    """Mean measured steps/s per (algo, env) among complete RL records of these experiments, and
    mean seconds per (method, data set) among complete task records.

    A record that holds its machine's speed probe (``host.cpu_probe_s``) is rescaled to this
    machine's: its rate times ``its probe / probe_now`` (``probe_now`` defaults to
    :func:`harness.versions.speed_probe`, taken once and only if some record has a probe). Records from
    before the probe are taken as they are, and every record with ``rescale=False`` (the rates of the
    machines that made them: :mod:`harness.costs`).
    """
    seen: dict[tuple[str, str], list[float]] = {}
    dirs = {job.record_dir(results_root).parent for job in jobs}
    for d in dirs:
        for sub in d.glob("*/summary.json") if d.exists() else []:
            summary = Record(sub.parent).summary()
            if not summary or summary.get("status") != "done":
                continue
            probe = recorded_probe(summary)
            factor = 1.0  # this machine's time over the record's machine's
            if probe is not None and rescale:
                if probe_now is None:
                    probe_now = speed_probe()
                factor = probe_now / probe
            if summary.get("kind") == "task":  # task jobs: measured seconds per job
                seen.setdefault((summary["algorithm"], summary["env"]), []).append(float(summary.get("wall_time_s") or 0.0) * factor)
                continue
            steps_per_s = (summary.get("metrics") or {}).get("steps_per_s")
            if steps_per_s:
                key = (summary["config"]["algo"], summary["config"]["env_id"])
                seen.setdefault(key, []).append(float(steps_per_s) / factor)
    return {k: sum(v) / len(v) for k, v in seen.items()}


def job_seconds(job: Job, measured: dict[tuple[str, str], float]) -> float:
    cfg = job.config
    if job.kind == "task":
        return JOB_OVERHEAD_S + float(measured.get((job.algorithm, job.env)) or cfg.get("estimated_seconds") or 60.0)
    algo, env = cfg["algo"], cfg["env_id"]
    steps_per_s = measured.get((algo, env))
    steps = cfg["total_timesteps"]
    profile_sps = (job.estimated_steps_per_s or {}).get(job.algorithm)
    if steps_per_s is None and profile_sps:  # the profile's own measurement, evaluation included
        return JOB_OVERHEAD_S + steps / float(profile_sps)
    warmup = 0
    if steps_per_s is None:  # the table's rates are of learning steps: the random warm-up is apart
        steps_per_s = DEFAULT_STEPS_PER_S.get(algo, 60.0) * ENV_FACTOR.get(env, 1.0)
        warmup = min(steps, int((cfg.get("hyperparams") or {}).get("learning_starts") or 0))
    n_evals = max(1, steps // cfg["eval_freq"])
    max_len = cfg.get("max_episode_steps") or 1000
    # deterministic evaluation runs at roughly 1500 env steps/s; assume full-length episodes
    eval_s = n_evals * cfg["n_eval_episodes"] * max_len / 1500.0 + cfg.get("final_eval_episodes", 0) * max_len / 1500.0
    return JOB_OVERHEAD_S + warmup / RANDOM_STEPS_PER_S + (steps - warmup) / steps_per_s + eval_s


def estimate(jobs: list[Job], results_root: Path, workers: int) -> tuple[float, float]:
    """(wall-clock seconds on ``workers`` workers, total CPU seconds) for ``jobs``."""
    if not jobs:
        return 0.0, 0.0
    measured = measured_steps_per_s(jobs, results_root)
    costs = sorted((job_seconds(j, measured) for j in jobs), reverse=True)
    loads = [0.0] * max(1, workers)
    for cost in costs:  # longest job first onto the least-loaded worker
        loads[loads.index(min(loads))] += cost
    return max(loads), sum(costs)


def human(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    if seconds < 48 * 3600:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.1f} days"
