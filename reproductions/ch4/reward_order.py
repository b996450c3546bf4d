"""The hand-written policies' returns under an env's reward, as a harness task (issue 37's H3; the
``reward_order`` experiment). The policies are :mod:`envs.panda.handwritten`'s."""

from __future__ import annotations

import numpy as np

from envs.panda.handwritten import POLICIES, order_holds, run_episode
from reproductions.ch4.landscape import shaped_kwargs


def reward_order(ctx) -> dict:
    """Harness task (issue 37's H3): every hand-written policy on the job's env (``ctx.dataset``: its
    reward, start and observation) from the starts ``params.starts`` (env seeds; a fixed-start env needs
    one). With ``params.shaped_of`` (an algorithm of the chapter config, e.g. a search trial), that
    algorithm's ``env_kwargs`` are merged into a shaped-reward env's kwargs, so that the returns are those
    its runs see. One curve row per policy: its mean, lowest and highest return over the starts and how
    its episodes ended. The metrics say whether the order of :data:`envs.panda.handwritten.ORDER` (every crash below it) holds
    on every start, and the pairs that break it."""
    starts = ctx.params.get("starts")
    if not isinstance(starts, list) or not starts or not all(isinstance(s, int) and not isinstance(s, bool) for s in starts):
        raise ValueError(f"params.starts must be a non-empty list of integer env seeds, got {starts!r}")
    kwargs = shaped_kwargs(ctx)
    from envs.panda.pick_place import PandaPickPlaceWallIKEnv  # PyBullet prints a banner when it loads

    env = PandaPickPlaceWallIKEnv(**kwargs)
    per_start: list[dict[str, dict]] = []
    for seed in starts:
        per_start.append({name: run_episode(env, name, seed) for name in POLICIES})
    env.close()
    broken: list[str] = []
    for i, name in enumerate(POLICIES):
        eps = [s[name] for s in per_start]
        rets = [e["return"] for e in eps]
        ends = sorted({f"{e['termination']}" + (f" ({e['collision_with']})" if e["collision_with"] else "") for e in eps})
        ctx.log_row({"policy": name, "description": POLICIES[name][0], "return_mean": float(np.mean(rets)),
                     "return_min": float(min(rets)), "return_max": float(max(rets)), "ends": "; ".join(ends),
                     "moves_mean": float(np.mean([e["moves"] for e in eps])),
                     "lifted_share": float(np.mean([e["cube_lifted"] for e in eps]))})
        ctx.progress(i + 1, len(POLICIES))
    for seed, s in zip(starts, per_start):
        ok, pairs = order_holds({k: v["return"] for k, v in s.items()})
        broken += [f"start {seed}: {p}" for p in pairs]
    return {"policies": len(POLICIES), "starts": len(starts), "strict_order": not broken, "broken": broken,
            "env_kwargs": kwargs}
