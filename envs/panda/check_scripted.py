"""Success rate of the scripted 8-move policy on ``PandaPickPlaceWallIK-v0``.

Usage::

    python -m envs.panda.check_scripted [--episodes 100] [--seed 0] [--reward naive|shaped]

Episode k is reset with seed ``seed + k``.  Prints the success rate, the
termination causes and the time taken; exits with status 1 below 95 % success.
"""

from __future__ import annotations

import argparse
import collections
import sys
import time

from .pick_place import PandaPickPlaceWallIKEnv, scripted_ik_policy


def run(episodes: int, seed: int = 0, reward: str = "naive") -> dict:
    env = PandaPickPlaceWallIKEnv(reward=reward)
    causes = collections.Counter()
    returns = []
    t0 = time.perf_counter()
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        total = 0.0
        while True:
            obs, r, terminated, truncated, info = env.step(scripted_ik_policy(obs))
            total += r
            if terminated or truncated:
                break
        causes[info["termination"]] += 1
        returns.append(total)
    env.close()
    return {
        "episodes": episodes,
        "success_rate": causes["success"] / episodes,
        "terminations": dict(causes),
        "mean_return": sum(returns) / episodes,
        "seconds": time.perf_counter() - t0,
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--reward", choices=("naive", "shaped"), default="naive")
    args = parser.parse_args(argv)
    res = run(args.episodes, args.seed, args.reward)
    print(
        f"scripted policy: {res['success_rate']:.1%} success over {res['episodes']} episodes "
        f"({res['terminations']}), mean return {res['mean_return']:.2f}, {res['seconds']:.1f} s"
    )
    return 0 if res["success_rate"] >= 0.95 else 1


if __name__ == "__main__":
    sys.exit(main())
