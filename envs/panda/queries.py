"""What the pick-and-place envs read off the simulation: joint and body states, contacts, and the task's
predicates (held, in the tray, dropped, collided). A mixin of :mod:`envs.panda.pick_place`'s scene, which
holds the PyBullet ids it reads (``_cid``, ``_robot``, ``_cube``, ``_static_bit``)."""

from __future__ import annotations

import numpy as np
import pybullet

from . import kinematics as K
from .scene import (
    ARM_JOINTS,
    CUBE_HALF,
    FINGER_JOINTS,
    FLANGE_TO_TCP,
    TABLE_TOP,
    TRAY_CENTER,
    TRAY_INNER_HALF,
    TRAY_RIM,
    WORLD_T_BASE,
)

STATIC_NAMES = ("table", "wall", "tray")  # the static bodies, in the order of the scene's _static_bit
#: How a grip is recognised (the scene's ``grip_check``): "touch", both fingers touch the cube (as the first
#: records were made; closed fingers pressed onto the cube's top pass it too, issue 37's H9), or "between",
#: both fingers touch it with the fingers at least GRIP_MIN_GAP apart, i.e. the cube between them (a grasp
#: across two faces leaves them 5.1 cm apart, closed fingers on its top about 0).
GRIP_CHECKS = ("touch", "between")
GRIP_MIN_GAP = CUBE_HALF  # half the cube's width


class SceneQueries:
    """State access, contact queries and the task's predicates (methods of the scene)."""

    # -- state access
    def _joint_state(self) -> tuple[np.ndarray, np.ndarray, float]:
        states = pybullet.getJointStates(self._robot, ARM_JOINTS + FINGER_JOINTS, physicsClientId=self._cid)
        q = np.array([s[0] for s in states[:7]])
        dq = np.array([s[1] for s in states[:7]])
        width = states[7][0] + states[8][0]
        return q, dq, width

    def _tcp_pose(self, q: np.ndarray) -> np.ndarray:
        return WORLD_T_BASE @ K.forward_kinematics(q) @ FLANGE_TO_TCP

    def _cube_pose(self) -> tuple[np.ndarray, np.ndarray]:
        pos, orn = pybullet.getBasePositionAndOrientation(self._cube, physicsClientId=self._cid)
        return np.array(pos), np.array(pybullet.getEulerFromQuaternion(orn))

    def grasp_flag(self) -> bool:
        """The cube is gripped by the scene's ``grip_check`` (:data:`GRIP_CHECKS`): both fingers touch it, and
        with ``"between"`` they are at least :data:`GRIP_MIN_GAP` apart. The ``"relative"`` observation's grasp
        entry, the staged reward's grip stage and the shaped reward's grip bonus."""
        if not all(self._fingers_touch_cube()):
            return False
        return self.grip_check == "touch" or self._joint_state()[2] >= GRIP_MIN_GAP

    def _collided(self) -> str | None:
        """Name of a static object that an arm or gripper link touches (the base may touch the table).

        One contact query for the robot per physics step (it was one per static body, three in all);
        with several objects touched, the first of table, wall, tray is named, as before."""
        touched = 0
        for c in pybullet.getContactPoints(self._robot, physicsClientId=self._cid):
            # c[1] is the robot (bodyA), c[2] the other body, c[3] the robot's link (-1: panda_link0, the base)
            if c[3] >= 0 and c[8] <= 1e-3:
                touched |= self._static_bit.get(c[2], 0)
        if not touched:
            return None
        return STATIC_NAMES[(touched & -touched).bit_length() - 1]

    def _fingers_touch_cube(self) -> tuple[bool, bool]:
        left = len(pybullet.getContactPoints(self._robot, self._cube, FINGER_JOINTS[0], -1, physicsClientId=self._cid)) > 0
        right = len(pybullet.getContactPoints(self._robot, self._cube, FINGER_JOINTS[1], -1, physicsClientId=self._cid)) > 0
        return left, right

    def _cube_held(self) -> bool:
        left, right = self._fingers_touch_cube()
        return left and right and self._cube_pose()[0][2] > TABLE_TOP + CUBE_HALF + 0.01

    def _cube_inside_tray(self) -> bool:
        """The cube's centre within the tray floor and below its rim, moving or not, touched or not."""
        pos, _ = self._cube_pose()
        return bool(np.all(np.abs(pos[:2] - TRAY_CENTER[:2]) <= TRAY_INNER_HALF) and pos[2] < TRAY_CENTER[2] + TRAY_RIM)

    def _cube_in_tray(self) -> bool:
        """Success: the cube inside the tray, at rest (slower than 5 cm/s), no finger touching it."""
        if not self._cube_inside_tray():
            return False
        vel, _ = pybullet.getBaseVelocity(self._cube, physicsClientId=self._cid)
        left, right = self._fingers_touch_cube()
        return bool(np.linalg.norm(vel) < 0.05 and not (left or right))

    def _cube_dropped(self) -> bool:
        return self._cube_pose()[0][2] < TABLE_TOP - 0.1
