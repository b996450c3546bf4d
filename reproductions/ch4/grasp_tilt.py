"""Is the staged reward's grip stage paid for grasps that cannot lift? Harness tasks (issue 37's H8 and H9:
the ``why_grasp_tilt`` and ``why_closed_descent`` experiments).

The staged reward pays its grip stage for any closure with both fingers on the cube, whatever the gripper's
orientation. This task closes the gripper at the scripted grasp's position with its roll or its pitch
tilted off the top-down grasp by a given angle, then lifts by ``params.lift`` with a learner's exploration
noise on the lifting move only, and records whether the grip stage was reached and whether the cube was
held off the table after the lift. :func:`descent_sweep` does the same with the gripper closed *before* the
descent (closed fingers pressed onto the cube's top) or open, at heights above the scripted grasp. No learner.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from envs.panda.check_scripted import noise_std

if TYPE_CHECKING:  # the env modules load pybullet: imported where an episode runs, so that a config lists fast
    from envs.panda.pick_place import PandaPickPlaceWallIKEnv

AXES = ("roll", "pitch")
VIOLATIONS = ("collision", "time_limit")


def _tilts(value) -> list[float]:
    if not isinstance(value, list) or not value or any(
            isinstance(t, bool) or not isinstance(t, (int, float)) or not math.isfinite(t) or not -45 <= t <= 45 for t in value):
        raise ValueError(f"params.tilt must be a non-empty list of angles in degrees in [-45, 45], got {value!r}")
    return [float(t) for t in value]


def _grip_and_lift(env: PandaPickPlaceWallIKEnv, seed: int, open_above: bool, dz: float, lift: float,
                   noise: np.ndarray, roll: float = math.pi, pitch: float = 0.0) -> dict:
    """The episode both tasks share: above the cube (gripper open or closed), down to the scripted grasp's
    position raised by ``dz`` and close, then that pose raised by ``lift`` plus ``noise`` (action units),
    every move with the given roll and pitch. Whether the grip stage was reached, the cube held after the
    lift, a move ended in a violation, and the lifting move's reward."""
    from envs.panda.scene import ik_action
    from envs.panda.scripted import scripted_waypoints

    obs, _ = env.reset(seed=seed)
    (above, yaw0, _), (grasp, yaw, _) = scripted_waypoints(obs)[:2]
    env.step(ik_action(above, yaw=yaw0, gripper_open=open_above, roll=roll, pitch=pitch))
    target = grasp + np.array([0.0, 0.0, dz])
    _, _, term, _, info = env.step(ik_action(target, yaw=yaw, gripper_open=False, roll=roll, pitch=pitch))
    u = env.unwrapped
    row = {"gripped": not term and u._stage(False, False, u._cube_held()) == "grip", "held": False,
           "violation": False, "lift_reward": float("nan")}
    if term:
        row["violation"] = info.get("termination") in VIOLATIONS
        return row
    a = ik_action(target + np.array([0.0, 0.0, lift]), yaw=yaw, gripper_open=False, roll=roll, pitch=pitch) + noise
    _, reward, _, _, info = env.step(np.clip(a, -1.0, 1.0))
    row["violation"] = info.get("termination") in VIOLATIONS
    row["held"] = not row["violation"] and bool(u._cube_held())
    row["lift_reward"] = float(reward)
    return row


def tilted_episode(env: PandaPickPlaceWallIKEnv, seed: int, axis: str, tilt_deg: float, lift: float,
                   noise: np.ndarray) -> dict:
    """One episode: above the cube, down to the scripted grasp with ``axis`` tilted by ``tilt_deg`` and close,
    then the same pose raised by ``lift`` metres plus ``noise`` (action units, one value per dimension)."""
    if axis not in AXES:
        raise ValueError(f"axis must be one of {', '.join(AXES)}, got {axis!r}")
    t = math.radians(tilt_deg)
    roll, pitch = (math.pi + t, 0.0) if axis == "roll" else (math.pi, t)
    return {"axis": axis, "tilt_deg": tilt_deg, **_grip_and_lift(env, seed, True, 0.0, lift, noise, roll, pitch)}


def descent_episode(env: PandaPickPlaceWallIKEnv, seed: int, closed: bool, dz: float, lift: float,
                    noise: np.ndarray) -> dict:
    """One episode: above the cube with the gripper closed (``closed``) or open, down to the scripted grasp's
    position raised by ``dz`` metres and close, then that pose raised by ``lift`` plus ``noise``."""
    return {"closed_descent": bool(closed), "dz_cm": round(100 * dz, 3),
            **_grip_and_lift(env, seed, not closed, dz, lift, noise)}


def descent_sweep(ctx) -> dict:
    """Harness task: :func:`descent_episode` s (:func:`sweep_cases`) for the gripper closed before the descent and open
    (``params.closed``, booleans) at each height of ``params.dz_cm`` (cm above the scripted grasp's position)."""
    heights = ctx.params.get("dz_cm")
    if not isinstance(heights, list) or not heights or any(
            isinstance(h, bool) or not isinstance(h, (int, float)) or not -3 <= h <= 10 for h in heights):
        raise ValueError(f"params.dz_cm must be a non-empty list of heights in cm in [-3, 10], got {heights!r}")
    closed = ctx.params.get("closed", [True, False])
    if not isinstance(closed, list) or not closed or any(not isinstance(c, bool) for c in closed):
        raise ValueError(f"params.closed must be a non-empty list of booleans, got {closed!r}")
    episodes = sweep_cases(ctx, [(c, h / 100.0) for c in closed for h in heights], descent_episode)
    return {"cases": len(closed), "heights": len(heights), "episodes_per_case": episodes}


def sweep_cases(ctx, cases: list[tuple], episode) -> int:
    """Run ``params.episodes`` episodes of ``episode(env, seed, *case, lift, noise)`` for every case on the job's
    env (episode k reset with seed 1000·seed + k), the lifting move's noise of std ``params.noise`` drawn from
    one generator per case, seeded alike, so that every case sees the same draws; one curve row per episode.
    Returns the episodes per case."""
    from envs.panda.pick_place import PandaPickPlaceWallIKEnv

    episodes, lift = _episodes_and_lift(ctx)
    std = noise_std(ctx.params.get("noise", 0.0))
    env = PandaPickPlaceWallIKEnv(**ctx.dataset)
    try:
        for i, case in enumerate(cases):
            rng = np.random.default_rng(1000 * ctx.seed)
            for k in range(episodes):
                noise = std * rng.normal(size=7)
                ctx.log_row({"episode": k, **episode(env, 1000 * ctx.seed + k, *case, lift, noise)})
            ctx.progress(i + 1, len(cases))
    finally:
        env.close()
    return episodes


def _episodes_and_lift(ctx) -> tuple[int, float]:
    episodes = ctx.params.get("episodes")
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"params.episodes must be a positive integer, got {episodes!r}")
    lift = ctx.params.get("lift", 0.05)
    if isinstance(lift, bool) or not isinstance(lift, (int, float)) or not 0 < lift <= 0.2:
        raise ValueError(f"params.lift must be a height in metres in (0, 0.2], got {lift!r}")
    return episodes, float(lift)


def tilt_sweep(ctx) -> dict:
    """Harness task: :func:`tilted_episode` s (:func:`sweep_cases`) for each axis of ``params.axes`` (roll, pitch) and
    each angle of ``params.tilt`` (degrees), the lifting move's noise a learner's exploration."""
    tilts = _tilts(ctx.params.get("tilt"))
    axes = ctx.params.get("axes", list(AXES))
    if not isinstance(axes, list) or not axes or any(a not in AXES for a in axes):
        raise ValueError(f"params.axes must be a non-empty list of {', '.join(AXES)}, got {axes!r}")
    episodes = sweep_cases(ctx, [(axis, t) for axis in axes for t in tilts], tilted_episode)
    return {"axes": len(axes), "tilts": len(tilts), "episodes_per_tilt": episodes}
