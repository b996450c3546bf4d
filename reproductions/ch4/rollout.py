"""What a chapter 4 run's policy does: its deterministic episodes, move by move (or step by step).

For a record directory (``results/<profile>/ch4/<experiment>/<record>``) it rebuilds the env from the
record's ``job.json``, loads the best model (``best_model.zip``, with its VecNormalize statistics when
the run normalised observations) or, with ``--checkpoint``, the latest checkpoint of a run that is
still going, and prints one table row per action: the TCP target (RL-IK), the gripper command, the
reward terms that were not zero, and how the episode ended::

    python -m reproductions.ch4.rollout results/medium/ch4/search_ppo_ik_fixed/ppo_ik_t25__... [--seed 0] [--episodes 1]

The models are not committed (only curves and summaries are), so this reads a run made on this
machine. It is how the closing notes describe what a trial learnt; no report table is drawn from it.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from harness.errors import HarnessError


def _load(record: Path, checkpoint: bool):
    """The record's config, its model and the saved VecNormalize statistics path (None without)."""
    from harness.algorithms import algorithm_class
    from harness.records import Record
    from harness.rl import BEST_NORMALIZE_FILE, NORMALIZE_FILE, latest_checkpoint

    rec = Record(record)
    if not rec.job_path.is_file():
        raise HarnessError(f"{record} is not a record directory: it has no job.json")
    cfg = json.loads(rec.job_path.read_text())["config"]
    if checkpoint:
        found = latest_checkpoint(rec)
        if found is None:
            raise HarnessError(f"{record} has no checkpoint (a finished run keeps only its best model; drop --checkpoint)")
        model_file, stats = found[0] / "model.zip", found[0] / NORMALIZE_FILE
    else:
        model_file, stats = rec.best_model_path, rec.path / BEST_NORMALIZE_FILE
        if not model_file.is_file():
            raise HarnessError(f"{record} has no best_model.zip (models are not committed: run the job on this machine, "
                               f"or pass --checkpoint for a run that is still going)")
    model = algorithm_class(cfg["algo"]).load(str(model_file), device="cpu")
    return cfg, model, stats if cfg.get("normalize") and stats.is_file() else None


def rollout(record: str | Path, seed: int = 0, episodes: int = 1, checkpoint: bool = False) -> list[list[dict]]:
    """The deterministic episodes of a record's policy: per episode, one dict per action."""
    import numpy as np

    from harness.rl import make_env, normalized_env

    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise HarnessError(f"episodes must be a whole number >= 1, got {episodes!r}")
    cfg, model, stats_file = _load(Path(record), checkpoint)
    env = make_env(cfg["env_id"], cfg["env_kwargs"], cfg.get("max_episode_steps"), cfg.get("env_entry_point"))
    stats = None
    if stats_file is not None:  # the training statistics, fixed, as the harness's evaluation uses them
        from stable_baselines3.common.vec_env import DummyVecEnv

        stats = normalized_env(DummyVecEnv([lambda: env]), cfg["normalize"], stats_file, training=False)
    out = []
    try:
        for k in range(episodes):
            obs, _ = env.reset(seed=seed + k)
            steps, done = [], False
            while not done:
                x = stats.normalize_obs(obs) if stats is not None and stats.norm_obs else obs
                action, _ = model.predict(x, deterministic=True)
                obs, reward, terminated, truncated, info = env.step(action)
                done = terminated or truncated
                row = {"action": np.round(np.asarray(action, dtype=float), 3).tolist(), "reward": float(reward),
                       "terms": {t: float(v) for t, v in (info.get("reward_terms") or {}).items() if v},
                       "cube_lifted": bool(info.get("cube_lifted")), "termination": info.get("termination")}
                if "target_tcp" in info:
                    row["target_xyz"] = np.round(np.asarray(info["target_tcp"][:3], dtype=float), 3).tolist()
                steps.append(row)
            out.append(steps)
    finally:
        env.close()
    return out


def to_markdown(episodes: list[list[dict]], every: int = 1) -> str:
    lines = []
    for k, steps in enumerate(episodes):
        total = sum(s["reward"] for s in steps)
        end = steps[-1]["termination"]
        lines += [f"episode {k}: {len(steps)} actions, return {total:.2f}, ended: {end}", "",
                  "| action | target x, y, z | gripper | reward | terms | cube lifted |", "|---|---|---|---|---|---|"]
        for i, s in enumerate(steps):
            if i % every and i != len(steps) - 1:
                continue
            target = ", ".join(f"{v:.3f}" for v in s["target_xyz"]) if "target_xyz" in s else "—"
            grip = "open" if s["action"][-1] > 0 else "close"
            terms = ", ".join(f"{t} {v:+.2f}" for t, v in s["terms"].items())
            lines.append(f"| {i} | {target} | {grip} | {s['reward']:+.2f} | {terms} | {'yes' if s['cube_lifted'] else 'no'} |")
        lines.append("")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("record", help="a chapter 4 record directory (holding job.json and best_model.zip)")
    parser.add_argument("--seed", type=int, default=0, help="reset seed of the first episode (default 0)")
    parser.add_argument("--episodes", type=int, default=1, help="episodes, seeds seed, seed+1, ... (default 1)")
    parser.add_argument("--checkpoint", action="store_true", help="the latest checkpoint instead of the best model")
    parser.add_argument("--every", type=int, default=1, help="print every n-th action (joint control: 400 a episode)")
    parser.add_argument("--json", action="store_true", help="print the episodes as JSON")
    args = parser.parse_args(argv)
    if args.every < 1:
        parser.error(f"--every must be at least 1, got {args.every}")
    try:
        episodes = rollout(args.record, args.seed, args.episodes, args.checkpoint)
    except HarnessError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(json.dumps(episodes) if args.json else to_markdown(episodes, args.every))
    return 0


if __name__ == "__main__":
    sys.exit(main())
