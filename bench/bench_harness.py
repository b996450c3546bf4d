"""Harness benchmarks, each against its peer measured in the same run.

1. Parallel throughput: a 2-job sweep (SAC on Hopper-v4, two seeds) on 2 local workers against the
   same sweep on 1 worker. Goal: >= 1.8x.
2. Overhead: a 5k-step SAC job through the harness (evaluation at the end, a checkpoint of model and
   replay buffer half-way, records) against the same training called on SB3 directly (SAC.learn +
   evaluate_policy). Goal: <= 5 %. Each side runs in its own fresh process, ``--repeats`` times,
   alternating; the medians of each side's wall time are compared, and the same for CPU time (less
   sensitive to other load on the machine, which on a shared 2-core machine moves single runs by 10 %+).

    python bench/bench_harness.py [--steps 5000] [--sweep-steps 3000] [--out results/bench/harness.json]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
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
    t0, c0 = time.perf_counter(), time.process_time()
    env = make_vec_env(lambda: gym.make("Hopper-v4"), n_envs=1, seed=0)
    eval_env = make_vec_env(lambda: gym.make("Hopper-v4"), n_envs=1, seed=10000)
    model = SAC("MlpPolicy", env, seed=0, verbose=0, device="cpu", learning_starts=100, ent_coef=0.2, buffer_size=100000)
    model.learn({steps})
    evaluate_policy(model, eval_env, n_eval_episodes=5, deterministic=True)
    print(time.perf_counter() - t0, time.process_time() - c0)
""")

HARNESS = textwrap.dedent("""
    import os, sys, time, warnings
    warnings.filterwarnings("ignore")
    sys.path.insert(0, {root!r})
    import torch
    from harness.config import jobs_for
    from harness.runner import run_job
    _, jobs = jobs_for("benchch/overhead", "smoke")
    t0, c0 = time.perf_counter(), time.process_time()
    res = run_job(jobs[0], {results!r})
    assert res["status"] == "done", res
    print(time.perf_counter() - t0, time.process_time() - c0)
""")


def _python(code: str, env: dict) -> tuple[float, float]:
    """(wall s, CPU s) that the snippet reports for its timed part."""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=ROOT, check=True)
    wall, cpu = out.stdout.strip().splitlines()[-1].split()
    return float(wall), float(cpu)


def main() -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=5000)
    p.add_argument("--sweep-steps", type=int, default=3000)
    p.add_argument("--repeats", type=int, default=3, help="runs of each side of the overhead comparison")
    p.add_argument("--rounds", type=int, default=3, help="alternating 1- and 2-worker sweeps")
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

    # 1. parallel throughput: 1 and 2 workers alternating, ``--rounds`` times; the CPU seconds the workers got per
    # wall second tell whether the machine delivered two cores (a shared host often does not, all the time)
    _, jobs = jobs_for("benchch/sweep", "smoke")
    rounds = []
    for r in range(args.rounds):
        times, util = {}, {}
        for workers in (1, 2):
            cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            res = run_jobs(jobs, tmp / f"sweep{r}-{workers}", executor="local", workers=workers, show_progress=False)
            times[workers] = time.perf_counter() - t0
            cpu1 = resource.getrusage(resource.RUSAGE_CHILDREN)
            util[workers] = (cpu1.ru_utime + cpu1.ru_stime - cpu0.ru_utime - cpu0.ru_stime) / times[workers]
            assert all(x["status"] == "done" for x in res), res
        rounds.append({"time_1_worker_s": times[1], "time_2_workers_s": times[2], "ratio": times[1] / times[2],
                       "cpu_per_wall_1": util[1], "cpu_per_wall_2": util[2]})
    speedup = statistics.median(x["ratio"] for x in rounds)

    # 2. overhead
    direct, harness = [], []
    for i in range(args.repeats):
        direct.append(_python(DIRECT.format(root=str(ROOT), steps=args.steps), env))
        harness.append(_python(HARNESS.format(root=str(ROOT), results=str(tmp / f"overhead{i}")), env))
    med = statistics.median
    overhead = med(w for w, _ in harness) / med(w for w, _ in direct) - 1.0
    overhead_cpu = med(c for _, c in harness) / med(c for _, c in direct) - 1.0

    result = {
        "sweep_jobs": len(jobs), "sweep_steps_per_job": args.sweep_steps,
        "sweep_rounds": rounds, "throughput_ratio_2_vs_1": speedup,
        "overhead_steps": args.steps, "direct_sb3_wall_cpu_s": direct, "harness_wall_cpu_s": harness,
        "harness_overhead_wall": overhead, "harness_overhead_cpu": overhead_cpu,
        "cpus": os.cpu_count(),
    }
    print("harness benchmarks (measured in one run)")
    for i, x in enumerate(rounds):
        print(f"  2-job sweep, {args.sweep_steps} SAC steps each, round {i + 1}: 1 worker {x['time_1_worker_s']:.1f} s, "
              f"2 workers {x['time_2_workers_s']:.1f} s -> x{x['ratio']:.2f}; CPU-s per wall-s {x['cpu_per_wall_1']:.2f} "
              f"and {x['cpu_per_wall_2']:.2f} (2.00 = two full cores)")
    print(f"  throughput of 2 workers relative to 1 (median of {len(rounds)}): x{speedup:.2f}  "
          f"(goal >= 1.8x: {'met' if speedup >= 1.8 else 'NOT met'})")
    print(f"  {args.steps}-step SAC job, median of {args.repeats}: SB3 directly {med(w for w, _ in direct):.1f} s, "
          f"through the harness {med(w for w, _ in harness):.1f} s -> overhead {100 * overhead:+.1f} % wall, "
          f"{100 * overhead_cpu:+.1f} % CPU time  (goal <= 5 %: {'met' if overhead <= 0.05 else 'NOT met'})")
    print("  runs (wall s / CPU s): SB3 " + ", ".join(f"{w:.1f}/{c:.1f}" for w, c in direct)
          + "; harness " + ", ".join(f"{w:.1f}/{c:.1f}" for w, c in harness))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
