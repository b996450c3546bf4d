"""Harness benchmarks, each against its peer measured in the same run.

1. Parallel throughput: a 2-job sweep (SAC on Hopper-v4, two seeds) on 2 local workers against the
   same sweep on 1 worker. Goal: >= 1.8x.
2. Overhead: a 5k-step SAC job through the harness (evaluation at the end, a checkpoint of model and
   replay buffer half-way, records) against the same training called on SB3 directly (SAC.learn +
   evaluate_policy). Goal: <= 5 %. Each side runs in its own fresh process, twice, alternating;
   the minimum of each side is compared.

    python bench/bench_harness.py [--steps 5000] [--sweep-steps 3000] [--out results/bench/harness.json]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

CHAPTER = """
chapter: benchch
title: harness benchmark
envs: {{Hopper-v4: {{}}}}
algorithms:
  sac: {{algo: sac, hyperparams: {{learning_starts: 100, ent_coef: 0.2, buffer_size: 100000}}}}
experiments:
  sweep:
    kind: rl
    algorithms: [sac]
    envs: [Hopper-v4]
    profiles:
      smoke: {{seeds: 2, total_timesteps: {sweep_steps}, eval_freq: {sweep_steps}, n_eval_episodes: 2, checkpoint_freq: {sweep_steps}}}
  overhead:
    kind: rl
    algorithms: [sac]
    envs: [Hopper-v4]
    profiles:
      smoke: {{seeds: 1, total_timesteps: {steps}, eval_freq: {steps}, n_eval_episodes: 5, checkpoint_freq: {half}}}
"""

DIRECT = textwrap.dedent("""
    import sys, time, warnings
    warnings.filterwarnings("ignore")
    sys.path.insert(0, {root!r})
    import numpy as np, torch, gymnasium as gym
    from stable_baselines3 import SAC
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.evaluation import evaluate_policy
    torch.set_num_threads(1)
    t0 = time.perf_counter()
    env = make_vec_env(lambda: gym.make("Hopper-v4"), n_envs=1, seed=0)
    eval_env = make_vec_env(lambda: gym.make("Hopper-v4"), n_envs=1, seed=10000)
    model = SAC("MlpPolicy", env, seed=0, verbose=0, device="cpu", learning_starts=100, ent_coef=0.2, buffer_size=100000)
    model.learn({steps})
    evaluate_policy(model, eval_env, n_eval_episodes=5, deterministic=True)
    print(time.perf_counter() - t0)
""")

HARNESS = textwrap.dedent("""
    import os, sys, time, warnings
    warnings.filterwarnings("ignore")
    sys.path.insert(0, {root!r})
    import torch
    from harness.config import jobs_for
    from harness.runner import run_job
    _, jobs = jobs_for("benchch/overhead", "smoke")
    t0 = time.perf_counter()
    res = run_job(jobs[0], {results!r})
    assert res["status"] == "done", res
    print(time.perf_counter() - t0)
""")


def _python(code: str, env: dict) -> float:
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=ROOT, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def main() -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=5000)
    p.add_argument("--sweep-steps", type=int, default=3000)
    p.add_argument("--repeats", type=int, default=2)
    p.add_argument("--out", type=Path, default=ROOT / "results" / "bench" / "harness.json")
    args = p.parse_args()

    tmp = Path(tempfile.mkdtemp(prefix="bench-harness-"))
    chdir = tmp / "chapters" / "benchch"
    chdir.mkdir(parents=True)
    (chdir / "config.yaml").write_text(CHAPTER.format(steps=args.steps, half=args.steps // 2, sweep_steps=args.sweep_steps))
    (chdir / "report.py").write_text("def build(ctx):\n    return []\n")
    env = {**os.environ, "AZIZ_CHAPTERS": str(tmp / "chapters"), "OMP_NUM_THREADS": "1"}
    os.environ.update(env)

    from harness.config import jobs_for
    from harness.executors import run_jobs

    # 1. parallel throughput
    _, jobs = jobs_for("benchch/sweep", "smoke")
    times = {}
    for workers in (1, 2):
        t0 = time.perf_counter()
        res = run_jobs(jobs, tmp / f"sweep{workers}", executor="local", workers=workers, show_progress=False)
        times[workers] = time.perf_counter() - t0
        assert all(r["status"] == "done" for r in res), res
    speedup = times[1] / times[2]

    # 2. overhead
    direct, harness = [], []
    for i in range(args.repeats):
        direct.append(_python(DIRECT.format(root=str(ROOT), steps=args.steps), env))
        harness.append(_python(HARNESS.format(root=str(ROOT), results=str(tmp / f"overhead{i}")), env))
    overhead = min(harness) / min(direct) - 1.0

    result = {
        "sweep_jobs": len(jobs), "sweep_steps_per_job": args.sweep_steps,
        "sweep_time_1_worker_s": times[1], "sweep_time_2_workers_s": times[2], "throughput_ratio_2_vs_1": speedup,
        "overhead_steps": args.steps, "direct_sb3_s": direct, "harness_s": harness, "harness_overhead": overhead,
        "cpus": os.cpu_count(),
    }
    print("harness benchmarks (measured in one run)")
    print(f"  2-job sweep, {args.sweep_steps} SAC steps each: 1 worker {times[1]:.1f} s, 2 workers {times[2]:.1f} s "
          f"-> throughput x{speedup:.2f}  (goal >= 1.8x: {'met' if speedup >= 1.8 else 'NOT met'})")
    print(f"  {args.steps}-step SAC job: SB3 directly {min(direct):.1f} s, through the harness {min(harness):.1f} s "
          f"-> overhead {100 * overhead:+.1f} %  (goal <= 5 %: {'met' if overhead <= 0.05 else 'NOT met'})")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
