"""The environments the RL agents act in: the Panda pick-and-place task (chapter 4); the image data sets of
chapters 6 and 7 are the top-level package ``imagedata``.

Importing ``envs`` registers the project's gymnasium environments (``PandaPickPlaceWall-v0``,
``PandaPickPlaceWallIK-v0``); PyBullet itself loads only when one of them is made.
"""

from envs import panda  # noqa: F401  (registration)
