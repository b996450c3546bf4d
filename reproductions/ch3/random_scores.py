"""Score of the uniform random policy on each chapter 3 task: the lower reference of the normalised scores.

    python -m reproductions.ch3.random_scores [--episodes 100] [--seed 0]

prints the YAML block that ``config.yaml`` keeps under ``normalisation.random``.
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np


def random_policy_score(env_id: str, env_kwargs: dict, episodes: int, seed: int) -> tuple[float, float]:
    import gymnasium as gym

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        env = gym.make(env_id, **env_kwargs)
    env.action_space.seed(seed)
    returns = []
    obs, _ = env.reset(seed=seed)
    for _ in range(episodes):
        done, total = False, 0.0
        while not done:
            obs, r, term, trunc, _ = env.step(env.action_space.sample())
            total += float(r)
            done = term or trunc
        returns.append(total)
        obs, _ = env.reset()
    return float(np.mean(returns)), float(np.std(returns))


def main() -> None:
    from harness.config import load_chapter

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    cfg = load_chapter("ch3")
    print(f"# uniform random policy, {args.episodes} episodes, seed {args.seed}")
    for env_id, spec in cfg["envs"].items():
        mean, std = random_policy_score(env_id, (spec or {}).get("kwargs") or {}, args.episodes, args.seed)
        print(f"{env_id}: {mean:.1f}  # std {std:.1f}")


if __name__ == "__main__":
    main()
