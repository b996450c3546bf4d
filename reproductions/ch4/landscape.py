"""The return an exploring policy sees on the way to the solution, as a harness task (issue 37's H6; the
``why_landscape`` experiment).

A policy-gradient learner starts at the zero action (an untrained policy's mean: the workspace's centre,
the top-down orientation, the gripper command 0) with Gaussian exploration around it, and moves its mean
where the *noisy* return rises. Along the straight path in action space from the zero action to the scripted
solution (:func:`envs.panda.check_scripted.run`'s ``blend``), this task records the noisy return of each
point under an env's reward; if the first steps from the zero action lose return, the reward pushes the
learner away from the cube however long it trains.
"""

from __future__ import annotations

from envs.panda.check_scripted import noise_std, run
from harness.config import load_chapter, merge_kwargs


def shaped_kwargs(ctx) -> dict:
    """The job's env kwargs, with ``params.shaped_of``'s (an algorithm of the chapter config, e.g. a search
    trial) ``env_kwargs`` merged into a shaped-reward env's, so that the returns are those its runs see."""
    kwargs = dict(ctx.dataset)
    source = ctx.params.get("shaped_of")
    if source and kwargs.get("reward") == "shaped":
        algos = load_chapter(ctx.job.chapter)["algorithms"]
        if source not in algos:
            raise ValueError(f"params.shaped_of: unknown algorithm {source!r} of chapter {ctx.job.chapter}; "
                             f"accepted: {', '.join(sorted(algos))}")
        kwargs = merge_kwargs(kwargs, algos[source].get("env_kwargs") or {})
    return kwargs


def blend_sweep(ctx) -> dict:
    """Harness task: :func:`envs.panda.check_scripted.run` at every ``params.blend`` (numbers in [0, 1]) with
    Gaussian noise of std ``params.noise`` (one number or one per action dimension: a learner's initial
    exploration), ``params.episodes`` episodes each, on the job's env (with ``params.shaped_of``'s weights
    on a shaped reward). Every blend shares the episodes' starts and noise draws (one seed), so two blends'
    returns are paired by episode. One curve row per (blend, episode): its return, termination and lift."""
    blends, episodes = ctx.params.get("blend"), ctx.params.get("episodes")
    if not isinstance(blends, list) or not blends:
        raise ValueError(f"params.blend must be a non-empty list of numbers in [0, 1], got {blends!r}")
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"params.episodes must be a positive integer, got {episodes!r}")
    noise = ctx.params.get("noise", 0.0)
    noise_std(noise)
    kwargs = shaped_kwargs(ctx)
    seed = 1000 * ctx.seed
    for i, b in enumerate(blends):
        res = run(episodes, seed=seed, noise=noise, blend=b, per_episode=True, **kwargs)
        for k, ep in enumerate(res["per_episode"]):
            ctx.log_row({"blend": float(b), "episode": k, **ep})
        ctx.progress(i + 1, len(blends))
    return {"blends": len(blends), "episodes_per_blend": episodes}
