"""What the learners train on: MuJoCo task settings, the Panda pick-and-place task, image data sets.

Importing ``envs`` registers the project's gymnasium environments (``PandaPickPlaceWall-v0``,
``PandaPickPlaceWallIK-v0``); PyBullet itself loads only when one of them is made.
"""

from envs import panda  # noqa: F401  (registration)
