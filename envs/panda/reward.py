"""The shaped reward of Section 4.4: its weights and the gripper's misalignment with the cube.

Re-exported by :mod:`envs.panda.pick_place`, which computes the terms (it holds the scene's state).

Section 4.4 names four kinds of sub-reward: costs, "critical" rewards (collisions, harsher early
than late), positive rewards ("successfully gripping the target object and moving it towards the
target location") and "ambivalent" rewards ("the distance to the target object and alignment with
the target position", good or bad depending on the stage of the task). The thesis gives no
formula and no weights; the terms below are our reading, one term per named factor:

- gripping is read two ways, both offered: ``grasp_bonus`` is paid once when the cube is first
  held *off the table* (gripped and lifted; the reading of the first quick runs), ``grip_bonus``
  once when the gripper first closes with both fingers on the cube, before any lift. The second
  rewards the grasp itself, one move earlier than the first; its default 0 leaves the reward of
  every earlier record unchanged.
- alignment is the gripper's orientation against the top-down grasp of the cube: its tilt away
  from pointing straight down plus its heading's offset from the nearest pair of cube faces (the
  cube looks the same every quarter turn), in radians (:func:`grasp_misalignment`). Like the
  distance, it enters as progress while the cube is not carried: ``align_gain`` times its
  decrease over the action, positive when the gripper turns towards a grasp, negative when it
  turns away. Default 0, as for ``grip_bonus``.
- "suicidal" behaviour (Sections 2.1.4, 4.4): the progress terms pay for getting closer whatever
  the move ends in, so a move that crashes into the table next to the cube keeps its approach
  reward, and where that exceeds the collision penalty a crash pays (one search trial's policy
  learnt exactly that). ``violation_forfeit`` takes back that share of the episode's progress
  (approach, alignment, transport, this move's included) when a move ends in a violation; 1 is
  potential-based shaping (Ng, Harada and Russell 1999) with a zero potential at a crash, so a
  crashed episode's progress terms sum to 0 and no progress can pay for a crash. Default 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ShapedReward:
    """Weights of the shaped reward of Section 4.4 (per action).

    r = - move_cost - effort_cost * (joint path length of the action [rad])
        - collision penalty, falling linearly from ``collision_early`` at the first
          action to ``collision_late`` at the last allowed one
        + grip_bonus (once, when the gripper first closes with both fingers on the cube)
        + grasp_bonus (once, when the cube is first held off the table)
        + success_bonus on success
        + approach_gain * (decrease of the TCP-cube distance [m]) while the cube is not held
        + align_gain * (decrease of the grasp misalignment [rad]) while the cube is not held
        + transport_gain * (decrease of the cube-tray distance [m]) while it is held or in flight
        - violation_forfeit * (the three progress terms summed over the episode) on a violation

    ``violation_forfeit`` lies in [0, 1]; every other weight is a finite number.
    """

    move_cost: float = 0.1
    effort_cost: float = 0.02
    collision_early: float = 5.0
    collision_late: float = 1.0
    grasp_bonus: float = 2.0
    success_bonus: float = 10.0
    approach_gain: float = 2.0
    transport_gain: float = 4.0
    grip_bonus: float = 0.0
    align_gain: float = 0.0
    violation_forfeit: float = 0.0

    def __post_init__(self):
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"ShapedReward.{name} must be a finite number, got {value!r}")
            object.__setattr__(self, name, float(value))
        if not 0.0 <= self.violation_forfeit <= 1.0:
            raise ValueError(f"ShapedReward.violation_forfeit must lie in [0, 1] (the share of the episode's progress "
                             f"taken back on a violation), got {self.violation_forfeit!r}")


def grasp_misalignment(tcp_rotation, cube_yaw: float) -> float:
    """Radians between the TCP's orientation and the nearest top-down grasp of the cube.

    The tilt (angle between the TCP's z axis, the approach direction between the fingers, and
    the world's -z) plus the absolute offset of the TCP's heading (its x axis in the horizontal
    plane, the direction the fingers close along) from the cube's yaw modulo a quarter turn.
    0 for the scripted policy's grasp pose; at most pi + pi/4.
    """
    r = np.asarray(tcp_rotation, dtype=float)[:3, :3]
    tilt = math.acos(min(1.0, max(-1.0, -float(r[2, 2]))))
    heading = math.atan2(float(r[1, 0]), float(r[0, 0]))
    offset = (heading - cube_yaw + math.pi / 4) % (math.pi / 2) - math.pi / 4
    return tilt + abs(offset)
