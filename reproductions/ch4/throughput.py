"""Throughput of the chapter 4 jobs, and the time estimate the quick and full profiles were sized with.

Measure (``learn()`` only, no evaluation, with an experiment's resolved config at a profile)::

    python -m reproductions.ch4.throughput measure ppo_ik --seconds 150 [--profile quick] [--set '{"learning_starts": 150}']

Prints one JSON line: env steps, seconds, steps/s, and for off-policy algorithms the rates before and
after ``learning_starts`` (pass a smaller ``learning_starts`` with ``--set`` to reach the update phase
in a short measurement). Run two at once to see the rate of a 2-worker sweep.

Estimate (from each profile's ``estimated_steps_per_s``, which already includes evaluation time;
``python -m harness run --dry-run`` does not read that key yet and uses its default table)::

    python -m reproductions.ch4.throughput estimate --profile quick [--workers 2]
"""

from __future__ import annotations

import argparse
import inspect
import json
import sys
import time

from harness.errors import HarnessError, unknown
from harness.estimate import JOB_OVERHEAD_S, human, job_seconds


def measure(experiment: str, seconds: float, profile: str = "quick", overrides: dict | None = None, seed: int = 0) -> dict:
    import numpy as np
    from stable_baselines3.common.callbacks import BaseCallback

    from harness.algorithms import algorithm_class, build_kwargs
    from harness.config import load_chapter, resolve_jobs
    from harness.rl import make_vec_env
    from harness.seeding import seed_everything

    job = resolve_jobs(load_chapter("ch4"), experiment, profile)[0]
    c = job.config
    accepted = set(inspect.signature(algorithm_class(c["algo"]).__init__).parameters) - {"self", "policy", "env"}
    bad = sorted(set(overrides or {}) - accepted)
    if bad:
        raise HarnessError(f"unknown hyperparameter(s) {bad} for {c['algo']}; accepted: {', '.join(sorted(accepted))}")
    seed_everything(seed, torch_threads=c.get("torch_threads", 1))
    env = make_vec_env(c["env_id"], c["env_kwargs"], seed, c.get("n_envs", 1), c.get("max_episode_steps"), c.get("env_entry_point"))
    hp = dict(c["hyperparams"])
    hp.update(overrides or {})
    kw = build_kwargs(hp, int(np.prod(env.action_space.shape)))
    if "buffer_size" in kw:
        kw["buffer_size"] = min(int(kw["buffer_size"]), 200_000)  # a measurement never fills more
    model = algorithm_class(c["algo"])(c["policy"], env, seed=seed, verbose=0, device="cpu", **kw)
    marks: list[tuple[int, float]] = []
    t0 = time.perf_counter()

    class Stop(BaseCallback):
        def _on_step(self) -> bool:
            t = time.perf_counter()
            marks.append((self.num_timesteps, t))
            return t - t0 < seconds

    model.learn(10**9, callback=Stop())
    env.close()
    n, t = marks[-1]
    out = {"experiment": experiment, "env": c["env_id"], "algo": c["algo"], "steps": n, "seconds": round(t - t0, 1),
           "steps_per_s": round(n / (t - t0), 2)}
    starts = hp.get("learning_starts")
    if starts and n > starts:
        t_start = next(tt for s, tt in marks if s >= starts)
        out["steps_per_s_before_learning_starts"] = round(starts / (t_start - t0), 2)
        out["steps_per_s_after_learning_starts"] = round((n - starts) / (t - t_start), 2)
    return out


def estimate(profile: str, workers: int = 2) -> tuple[float, float, list[tuple[str, float]]]:
    """(wall seconds on ``workers``, CPU seconds, per-job seconds) from the profiles' ``estimated_steps_per_s``."""
    from harness.config import load_chapter, resolve_jobs

    cfg = load_chapter("ch4")
    profiles = sorted({p for exp in cfg["experiments"].values() for p in (exp.get("profiles") or {})})
    if profile not in profiles:
        raise unknown("profile of ch4:", profile, profiles)
    per_job: list[tuple[str, float]] = []
    for name, exp in cfg["experiments"].items():
        budget = (exp.get("profiles") or {}).get(profile)
        if budget is None:
            continue
        rates = budget.get("estimated_steps_per_s") or {}
        for job in resolve_jobs(cfg, name, profile):
            if job.kind == "task":  # not a learner (the narrowness check): the profile's estimate in seconds
                per_job.append((job.label, job_seconds(job, {})))
                continue
            sps = rates.get(job.algorithm)
            if sps is None:
                raise HarnessError(f"{name}.{profile} has no estimated_steps_per_s for {job.algorithm!r}")
            per_job.append((job.label, JOB_OVERHEAD_S + job.config["total_timesteps"] / float(sps)))
    loads = [0.0] * max(1, workers)
    for _, sec in sorted(per_job, key=lambda x: -x[1]):
        loads[loads.index(min(loads))] += sec
    return max(loads), sum(s for _, s in per_job), per_job


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="cmd", required=True)
    m = sub.add_parser("measure")
    m.add_argument("experiment")
    m.add_argument("--seconds", type=float, default=120.0)
    m.add_argument("--profile", default="quick")
    m.add_argument("--set", default="{}", help="JSON hyperparameter overrides")
    e = sub.add_parser("estimate")
    e.add_argument("--profile", default="quick")
    e.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    try:
        if args.cmd == "measure":
            if not args.seconds > 0:
                raise HarnessError(f"--seconds must be > 0, got {args.seconds}")
            try:
                overrides = json.loads(args.set)
            except json.JSONDecodeError as exc:
                raise HarnessError(f"--set must be a JSON object of hyperparameters, got {args.set!r} ({exc})") from None
            if not isinstance(overrides, dict):
                raise HarnessError(f"--set must be a JSON object of hyperparameters, got {args.set!r}")
            print(json.dumps(measure(args.experiment, args.seconds, args.profile, overrides)))
            return 0
        if args.workers <= 0:
            raise HarnessError(f"--workers must be a positive integer, got {args.workers}")
        wall, cpu, per_job = estimate(args.profile, args.workers)
    except HarnessError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exc.exit_code
    for label, sec in per_job:
        print(f"  {label:<60} {human(sec)}")
    print(f"ch4 @ {args.profile}: {len(per_job)} jobs, about {human(wall)} on {args.workers} worker(s) ({human(cpu)} of CPU)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
