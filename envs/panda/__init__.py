"""The Franka Emika Panda: kinematics, inverse kinematics (thesis Chapter 4) and the pick-and-place task.

Importing this package registers two gymnasium environments (see
:mod:`envs.panda.pick_place`); PyBullet is only loaded when one is made:

* ``PandaPickPlaceWall-v0``: joint-position control.
* ``PandaPickPlaceWallIK-v0``: RL-IK, one action = one target pose reached by the LM iterates.

Both take ``reward="naive"`` (Section 2.1.4.2, default), ``reward="shaped"`` (Section 4.4) or
``reward="staged"`` (Section 4.4 read by stages), and ``observation="euler"`` (default) or ``"relative"``.
"""

import gymnasium as gym

from . import kinematics  # noqa: F401

ENV_IDS = ("PandaPickPlaceWall-v0", "PandaPickPlaceWallIK-v0")

for _id, _entry in zip(ENV_IDS, ("PandaPickPlaceWallEnv", "PandaPickPlaceWallIKEnv")):
    if _id not in gym.registry:  # re-importing must not register twice
        gym.register(id=_id, entry_point=f"envs.panda.pick_place:{_entry}", disable_env_checker=True)
