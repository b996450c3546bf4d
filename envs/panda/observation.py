"""The two observations of the pick-and-place envs (both envs offer both; ``observation=`` keyword).

``"euler"`` (the default, every earlier record's), 31 float32:
    joint positions (7), joint velocities (7), gripper width (1), TCP pose ``[x, y, z, roll, pitch,
    yaw]`` (6), cube pose ``[x, y, z, roll, pitch, yaw]`` (6), tray position (3), moves used (1).
    Its angles are Euler angles in (-pi, pi]: the top-down grasp has roll = +-pi, where the angle
    wraps, so a change of the pose by 1e-3 rad can move the roll entry by 2 pi (a branch cut).

``"relative"`` (issue 37's H1), :data:`RELATIVE_SIZE` = 41 float32, no entry with a branch cut:
    joint positions (7; Franka's joint ranges lie inside (-pi, pi), so they never wrap), joint
    velocities (7), gripper width (1), TCP position (3), the TCP rotation's first two columns (6:
    its x and y axes in the world frame, a continuous representation of a rotation, Zhou et al.
    2019), cube position (3), the cube rotation's first two columns (6), the vector from the TCP to
    the cube (3), the vector from the cube to its place in the tray (3: the tray's centre a half cube
    up, the point the shaped reward's transport distance is measured to), a grasp flag (1: both
    fingers touch the cube) and the share of the move budget used (1: moves / max_moves, in [0, 1],
    so that both envs' counters have one scale).

:func:`relative_observation` is a pure function of the state, so that its continuity can be
tested without a simulator.
"""

from __future__ import annotations

import math

import numpy as np

from .scene import CUBE_HALF, OBS_SIZE, TRAY_CENTER

OBSERVATIONS = ("euler", "relative")
RELATIVE_SIZE = 41
#: where the cube's place in the tray is (the transport distance's end point)
TRAY_PLACE = TRAY_CENTER + np.array([0.0, 0.0, CUBE_HALF])


def observation_bounds(kind: str, max_moves: int) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) of the observation space of ``kind``."""
    big = np.float32(1e3)
    if kind == "euler":
        low = np.full(OBS_SIZE, -big, dtype=np.float32)
        high = np.full(OBS_SIZE, big, dtype=np.float32)
        low[0:7], high[0:7] = -2 * math.pi, 2 * math.pi
        low[14], high[14] = 0.0, 0.1
        low[30], high[30] = 0.0, float(max_moves)
        return low, high
    if kind != "relative":
        raise ValueError(f"unknown observation {kind!r}; accepted: {', '.join(OBSERVATIONS)}")
    low = np.full(RELATIVE_SIZE, -big, dtype=np.float32)
    high = np.full(RELATIVE_SIZE, big, dtype=np.float32)
    low[0:7], high[0:7] = -2 * math.pi, 2 * math.pi
    low[14], high[14] = 0.0, 0.1
    for start in (18, 27):  # the rotations' columns
        low[start:start + 6], high[start:start + 6] = -1.0, 1.0
    low[39:41], high[39:41] = 0.0, 1.0
    return low, high


def relative_observation(q, dq, width: float, tcp: np.ndarray, cube_pos, cube_rotation, grasp: bool,
                         moves_share: float) -> np.ndarray:
    """The ``"relative"`` observation (float64; the env clips and casts it) from the state:
    ``tcp`` the TCP's 4x4 pose in the world frame, ``cube_rotation`` the cube's 3x3 rotation."""
    tcp = np.asarray(tcp, dtype=float)
    cube_pos = np.asarray(cube_pos, dtype=float)
    rot = np.asarray(cube_rotation, dtype=float)
    tcp_pos = tcp[:3, 3]
    return np.concatenate([
        np.asarray(q, dtype=float), np.asarray(dq, dtype=float), [width],
        tcp_pos, tcp[:3, 0], tcp[:3, 1],
        cube_pos, rot[:, 0], rot[:, 1],
        cube_pos - tcp_pos, TRAY_PLACE - cube_pos,
        [1.0 if grasp else 0.0], [moves_share],
    ])
