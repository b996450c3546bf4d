"""A hand-written solution of the pick-and-place task through the RL-IK interface (a check of the env).

Re-exported by :mod:`envs.panda.pick_place`; ``python -m envs.panda.check_scripted`` runs it.
"""

from __future__ import annotations

import math

import numpy as np

from .scene import CUBE_HALF, TABLE_TOP, WALL_CENTER, WALL_SIZE, ik_action


def scripted_ik_policy(obs) -> np.ndarray:
    """Eight hand-written moves through the RL-IK interface that solve the task.

    Chooses the move from the "moves used" entry of the observation (the default ``"euler"``
    one, :mod:`envs.panda.observation`): above the cube, down to it (then close), lift above the
    wall, over the wall, above the tray, down into the tray (then open), up, and a last hold.
    """
    obs = np.asarray(obs, dtype=float)
    move = int(round(obs[30]))
    xyz, yaw_cmd, open_ = scripted_waypoints(obs)[min(move, 7)]
    return ik_action(xyz, yaw=yaw_cmd, gripper_open=open_)


def scripted_waypoints(obs) -> list[tuple[np.ndarray, float, bool]]:
    """The scripted solution's eight moves as (TCP position, yaw, gripper open) from an ``"euler"``
    observation (the cube's pose in it): the moves of :func:`scripted_ik_policy`."""
    obs = np.asarray(obs, dtype=float)
    cube = obs[21:24]
    cube_yaw = obs[26]
    tray = obs[27:30]
    # the cube looks the same every quarter turn: grasp it on the faces closest to the current yaw
    yaw = (cube_yaw + math.pi / 4) % (math.pi / 2) - math.pi / 4
    safe_z = TABLE_TOP + WALL_SIZE[2] + 0.17  # cube bottom clears the wall top by ~10 cm
    grasp_z = TABLE_TOP + CUBE_HALF + 0.007  # fingertips ~2 cm above the table
    release_z = tray[2] + 0.055
    waypoints = [
        (np.array([cube[0], cube[1], TABLE_TOP + 0.15]), yaw, True),
        (np.array([cube[0], cube[1], grasp_z]), yaw, False),
        (np.array([cube[0], cube[1], safe_z]), yaw, False),
        (np.array([0.5 * (cube[0] + tray[0]), WALL_CENTER[1], safe_z]), 0.5 * yaw, False),
        (np.array([tray[0], tray[1], safe_z]), 0.0, False),
        (np.array([tray[0], tray[1], release_z]), 0.0, True),
        (np.array([tray[0], tray[1], safe_z]), 0.0, True),
        (np.array([tray[0], tray[1], safe_z]), 0.0, True),
    ]
    return waypoints
