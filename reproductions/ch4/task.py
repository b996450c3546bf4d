"""Chapter 4's harness tasks that are not RL runs: the scripted solution's success rate under action noise
(the ``narrowness`` experiments), one curve row per noise level (and action group)."""

from __future__ import annotations

from envs.panda.check_scripted import DIMENSION_GROUPS, run


def noise_sweep(ctx) -> dict:
    """Harness task: :func:`envs.panda.check_scripted.run` at every level of ``params.noise`` (a list of stds >= 0) with
    ``params.episodes`` episodes each, on the env settings of the job's env entry (``ctx.dataset``).
    Every level uses the job's seed, so the levels share their episodes' starts and noise draws.
    One curve row per level: the success and lift rates, the mean return and the count of each
    termination cause."""
    levels, episodes = ctx.params.get("noise"), ctx.params.get("episodes")
    if not isinstance(levels, list) or not levels:
        raise ValueError(f"params.noise must be a non-empty list of stds >= 0 (action units), got {levels!r}")
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"params.episodes must be a positive integer, got {episodes!r}")
    seed = 1000 * ctx.seed
    for i, s in enumerate(levels):
        res = run(episodes, seed=seed, noise=s, **ctx.dataset)
        ctx.log_row({"noise": float(s), "episodes": episodes, "success_rate": res["success_rate"],
                     "lift_rate": res["lift_rate"], "mean_return": res["mean_return"],
                     **{f"termination={k}": v for k, v in sorted(res["terminations"].items())}})
        ctx.progress(i + 1, len(levels))
    return {"levels": len(levels), "episodes_per_level": episodes, "start_region": float(ctx.dataset.get("start_region", 1.0))}


def noise_dims_sweep(ctx) -> dict:
    """Harness task (issue 37's H2): :func:`envs.panda.check_scripted.run` with the noise on one group of action dimensions at a
    time (``params.groups``, names of :data:`DIMENSION_GROUPS`, or ``"all"``), at every level of
    ``params.noise``, ``params.episodes`` episodes each, on the job's env settings: which dimensions the
    solution's basin is narrow in. One curve row per (group, level); every row shares the episodes'
    starts and draws."""
    levels, episodes = ctx.params.get("noise"), ctx.params.get("episodes")
    groups = ctx.params.get("groups") or [*DIMENSION_GROUPS, "all"]
    bad = [g for g in groups if g not in DIMENSION_GROUPS and g != "all"]
    if bad:
        raise ValueError(f"params.groups: unknown group(s) {bad}; accepted: {', '.join([*DIMENSION_GROUPS, 'all'])}")
    if not isinstance(levels, list) or not levels:
        raise ValueError(f"params.noise must be a non-empty list of stds >= 0 (action units), got {levels!r}")
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"params.episodes must be a positive integer, got {episodes!r}")
    seed = 1000 * ctx.seed
    done = 0
    for group in groups:
        dims = list(range(7)) if group == "all" else DIMENSION_GROUPS[group]
        for s in levels:
            res = run(episodes, seed=seed, noise=s, noise_dims=dims, **ctx.dataset)
            ctx.log_row({"group": group, "noise": float(s), "episodes": episodes, "success_rate": res["success_rate"],
                         "lift_rate": res["lift_rate"], "mean_return": res["mean_return"]})
            done += 1
            ctx.progress(done, len(groups) * len(levels))
    return {"groups": len(groups), "levels": len(levels), "episodes_per_level": episodes}
