"""Success rate of the scripted 8-move policy on ``PandaPickPlaceWallIK-v0``.

Usage::

    python -m envs.panda.check_scripted [--episodes 100] [--seed 0] [--reward naive|shaped] [--noise S]

Episode k is reset with seed ``seed + k``.  Prints the success rate, the
termination causes and the time taken; exits with status 1 below 95 % success.

``--noise S`` adds Gaussian noise of standard deviation S (in action units, the
actions' range is [-1, 1]) to every move of the scripted policy, drawn from a
generator seeded with ``seed``: how far from the solution a policy may wander
and still solve the task, i.e. how narrow the task is for an exploring agent
(the exit status then only reports errors).

Chapter 4's ``narrowness`` experiments run it as harness tasks over lists of noise levels
(:mod:`reproductions.ch4.task`).
"""

from __future__ import annotations

import argparse
import collections
import math
import sys
import time

import numpy as np


def noise_std(noise) -> np.ndarray:
    """``noise`` as a std per action dimension: one number >= 0 for all seven, or a list of seven."""
    values = noise if isinstance(noise, (list, tuple)) else [noise] * 7
    if len(values) != 7 or any(isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0
                               for v in values):
        raise ValueError(f"noise must be a finite number >= 0 (a standard deviation in action units) or a list of "
                         f"seven, one per action dimension, got {noise!r}")
    return np.asarray(values, dtype=float)


def run(episodes: int, seed: int = 0, reward: str = "naive", noise: float | list[float] = 0.0, start_region: float = 1.0,
        noise_dims: list[int] | None = None, blend: float = 1.0, per_episode: bool = False, **env_kwargs) -> dict:
    """The scripted policy over ``episodes`` episodes (episode k reset with seed ``seed + k``), with
    Gaussian noise of std ``noise`` (one number, or seven: one per action dimension) on every action from
    a generator seeded with ``seed``: the same seed gives the same draws at every noise level, scaled.
    ``noise_dims`` (action indices) puts the noise on those dimensions only (the draws of the others are
    made and dropped, so every choice of dimensions sees the same draws). ``blend`` in [0, 1] scales the
    scripted action towards the zero action (an untrained policy's mean: the workspace's centre, the
    top-down orientation, the gripper command 0: closed) before the noise: 1 is the solution, 0 hovers.
    ``per_episode`` adds each episode's return, termination and lift (``"per_episode"``).
    ``env_kwargs`` go to the env (e.g. the shaped reward's weights)."""
    std = noise_std(noise)
    if isinstance(blend, bool) or not isinstance(blend, (int, float)) or not 0.0 <= blend <= 1.0:
        raise ValueError(f"blend must be a number in [0, 1] (1: the scripted solution, 0: the zero action), got {blend!r}")
    mask = np.ones(7)
    if noise_dims is not None:
        if not noise_dims or not all(isinstance(i, int) and not isinstance(i, bool) and 0 <= i < 7 for i in noise_dims):
            raise ValueError(f"noise_dims must be a non-empty list of action indices 0..6, got {noise_dims!r}")
        mask = np.zeros(7)
        mask[list(noise_dims)] = 1.0
    # imported here, not at the top: the harness imports this module to validate chapter 4's config, and
    # PyBullet prints its build banner when it loads
    from .pick_place import PandaPickPlaceWallIKEnv, scripted_ik_policy

    env = PandaPickPlaceWallIKEnv(reward=reward, start_region=start_region, **env_kwargs)
    rng = np.random.default_rng(seed)
    causes = collections.Counter()
    returns, episodes_out = [], []
    lifted = 0
    t0 = time.perf_counter()
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        total = 0.0
        while True:
            action = blend * scripted_ik_policy(obs)
            if std.any():
                action = np.clip(action + mask * std * rng.standard_normal(action.shape), -1.0, 1.0)
            obs, r, terminated, truncated, info = env.step(action)
            total += r
            if terminated or truncated:
                break
        causes[info["termination"]] += 1
        lifted += bool(info["cube_lifted"])
        returns.append(total)
        episodes_out.append({"return": total, "termination": str(info["termination"]), "cube_lifted": float(bool(info["cube_lifted"]))})
    env.close()
    extra = {"per_episode": episodes_out} if per_episode else {}
    return {**extra,
        "episodes": episodes,
        "noise": float(noise) if not isinstance(noise, (list, tuple)) else [float(v) for v in noise],
        "start_region": env.start_region,
        "success_rate": causes["success"] / episodes,
        "lift_rate": lifted / episodes,
        "terminations": dict(causes),
        "mean_return": sum(returns) / episodes,
        "seconds": time.perf_counter() - t0,
    }


#: the IK action's dimensions by what they command
DIMENSION_GROUPS = {"position": [0, 1, 2], "orientation": [3, 4, 5], "gripper": [6]}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--reward", choices=("naive", "shaped"), default="naive")
    parser.add_argument("--noise", type=float, default=0.0, metavar="S",
                        help="std of Gaussian noise added to every action (action units); default 0")
    parser.add_argument("--start-region", type=float, default=1.0, metavar="F",
                        help="scale of the cube's start region about its centre, in [0, 1] (0: a fixed start); default 1")
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error(f"--episodes must be at least 1, got {args.episodes}")
    if not math.isfinite(args.noise) or args.noise < 0:
        parser.error(f"--noise must be a finite number >= 0, got {args.noise}")
    if not 0.0 <= args.start_region <= 1.0:
        parser.error(f"--start-region must lie in [0, 1], got {args.start_region}")
    res = run(args.episodes, args.seed, args.reward, args.noise, args.start_region)
    noisy = f" with action noise {res['noise']:g}" if res["noise"] else ""
    if res["start_region"] != 1.0:
        noisy += f", start region x{res['start_region']:g}"
    print(
        f"scripted policy{noisy}: {res['success_rate']:.1%} success, cube lifted in {res['lift_rate']:.1%}, "
        f"over {res['episodes']} episodes ({res['terminations']}), mean return {res['mean_return']:.2f}, "
        f"{res['seconds']:.1f} s"
    )
    return 0 if res["noise"] or res["success_rate"] >= 0.95 else 1


if __name__ == "__main__":
    sys.exit(main())
