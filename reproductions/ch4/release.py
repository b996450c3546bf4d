"""Does releasing the cube in the tray pay? A harness task (issue 37's H10: the ``why_release`` experiment).

The staged reward's success state needs the cube at rest inside the tray with no finger touching it. A
release from a tilted gripper, or before the cube has come to rest, leaves the cube inside the tray without
that state; the gripper is open, so the cube is no longer held, and without a placed stage
(:class:`envs.panda.reward.StagedReward` ``place``) that state is in the reach stage: the release move takes
back the carry stage's value, and success pays only if a later move leaves the cube untouched.

The episode: the scripted solution's first five moves (above the cube, grasp, lift, over the wall, above the
tray), then the release move (down to the scripted release height raised by ``dz``, the gripper's pitch tilted
by a given angle, the gripper opened), with a learner's exploration noise on the release move only, then one
move straight up with the gripper open. Recorded per episode: the stage after the release move, whether the
cube is inside the tray then, the release move's reward, whether the move up reaches success and its reward.
No learner.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .grasp_tilt import VIOLATIONS, sweep_cases

if TYPE_CHECKING:  # the env modules load pybullet: imported where an episode runs, so that a config lists fast
    from envs.panda.pick_place import PandaPickPlaceWallIKEnv


def release_episode(env: PandaPickPlaceWallIKEnv, seed: int, pitch_deg: float, dz: float, _lift: float,
                    noise: np.ndarray) -> dict:
    """One episode: the scripted moves to above the tray, the release move (the scripted release position raised
    by ``dz`` metres, pitch tilted by ``pitch_deg``, gripper open, plus ``noise`` in action units), then the same
    position raised to the scripted carry height with the gripper open."""
    from envs.panda.scene import ik_action
    from envs.panda.scripted import scripted_waypoints

    env.reset(seed=seed)
    u = env.unwrapped
    row = {"pitch_deg": float(pitch_deg), "dz_cm": round(100 * dz, 3), "carried": False, "stage": "",
           "inside": False, "release_success": False, "release_reward": float("nan"), "violation": False,
           "up_success": False, "up_reward": float("nan")}
    for k in range(5):
        xyz, yaw, open_ = scripted_waypoints(u.euler_observation())[k]
        _, _, term, _, info = env.step(ik_action(xyz, yaw=yaw, gripper_open=open_))
        if term:
            row["violation"] = info.get("termination") in VIOLATIONS
            return row
    row["carried"] = bool(u._cube_held())
    waypoints = scripted_waypoints(u.euler_observation())
    (release, yaw, _), (up, _, _) = waypoints[5], waypoints[6]
    target = release + np.array([0.0, 0.0, dz])
    a = ik_action(target, yaw=yaw, gripper_open=True, pitch=math.radians(pitch_deg)) + noise
    _, reward, term, _, info = env.step(np.clip(a, -1.0, 1.0))
    row["release_reward"] = float(reward)
    row["violation"] = info.get("termination") in VIOLATIONS
    row["release_success"] = info.get("termination") == "success"
    row["inside"] = not row["violation"] and bool(u._cube_inside_tray())
    row["stage"] = u._stage(row["violation"], row["release_success"], bool(u._cube_held()))
    if term:
        return row
    _, reward, _, _, info = env.step(ik_action(np.array([target[0], target[1], up[2]]), yaw=yaw, gripper_open=True))
    row["up_reward"] = float(reward)
    row["violation"] = info.get("termination") in VIOLATIONS
    row["up_success"] = info.get("termination") == "success"
    return row


def release_sweep(ctx) -> dict:
    """Harness task: :func:`release_episode` s (:func:`grasp_tilt.sweep_cases`: ``params.episodes`` per case, the same
    noise draws in every case) for each pitch of ``params.pitch`` (degrees) and each height of ``params.dz_cm``
    (cm above the scripted release position)."""
    pitches = ctx.params.get("pitch")
    if not isinstance(pitches, list) or not pitches or any(
            isinstance(t, bool) or not isinstance(t, (int, float)) or not math.isfinite(t) or not -30 <= t <= 30 for t in pitches):
        raise ValueError(f"params.pitch must be a non-empty list of angles in degrees in [-30, 30], got {pitches!r}")
    heights = ctx.params.get("dz_cm")
    if not isinstance(heights, list) or not heights or any(
            isinstance(h, bool) or not isinstance(h, (int, float)) or not -3 <= h <= 15 for h in heights):
        raise ValueError(f"params.dz_cm must be a non-empty list of heights in cm in [-3, 15], got {heights!r}")
    episodes = sweep_cases(ctx, [(float(t), h / 100.0) for t in pitches for h in heights], release_episode)
    return {"pitches": len(pitches), "heights": len(heights), "episodes_per_case": episodes}
