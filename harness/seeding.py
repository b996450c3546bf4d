"""One seeding function for Python, NumPy, torch, an environment and its spaces."""

from __future__ import annotations

import os
import random
from typing import Any

import numpy as np

# The evaluation env of a job is seeded apart from its training env, so that evaluation episodes
# never replay training episodes and adding evaluations does not change the training stream.
EVAL_SEED_OFFSET = 10_000


def seed_everything(seed: int, env: Any = None, torch_threads: int | None = 1) -> None:
    """Seed every source of randomness a job touches.

    :param seed: the job's seed.
    :param env: a gymnasium env or SB3 VecEnv to seed with its action and observation spaces.
    :param torch_threads: torch intra-op threads; one per job keeps parallel jobs from competing
        for cores (and makes runs reproducible across machines). ``None`` leaves torch alone.
    """
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool):
        raise TypeError(f"seed must be an int, got {seed!r}")
    os.environ["PYTHONHASHSEED"] = str(seed)
    random.seed(seed)
    np.random.seed(seed % 2**32)
    try:
        import torch
    except ImportError:  # pragma: no cover - torch is a dependency
        torch = None
    if torch is not None:
        torch.manual_seed(seed)
        if torch_threads is not None:
            torch.set_num_threads(int(torch_threads))
    if env is not None:
        seed_env(env, seed)


def seed_env(env: Any, seed: int) -> None:
    """Seed a gymnasium env (``reset(seed=)``) or an SB3 VecEnv (``seed()``), and its spaces."""
    if hasattr(env, "num_envs") and hasattr(env, "seed") and not hasattr(env, "unwrapped"):
        env.seed(seed)  # VecEnv: seeds sub-env i with seed + i at the next reset
    else:
        env.reset(seed=seed)
    for space_name in ("action_space", "observation_space"):
        space = getattr(env, space_name, None)
        if space is not None:
            space.seed(seed)
