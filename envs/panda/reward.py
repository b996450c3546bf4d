"""The shaped and staged rewards of Section 4.4: their weights, the staged reward's terms and the
gripper's misalignment with the cube.

Re-exported by :mod:`envs.panda.pick_place`, which computes the terms (it holds the scene's state).

``"shaped"`` (:class:`ShapedReward`): costs (a constant per move and the joint path length of the
move), a collision penalty that is harsher early in the episode than late, one-off bonuses for
gripping the cube (off by default) and for lifting it, a success bonus, and "ambivalent" progress
terms: progress of the TCP towards the cube and (off by default) of its alignment with a grasp while
the cube is not held, progress of the cube towards the tray while it is held (in a straight line, or
optionally along the shortest path over the wall), and (off by default) the episode's progress taken
back when a move ends in a violation. ``"staged"`` (:class:`StagedReward`, issue 37's H3): the change
of a stage potential (reach, grip, held and carried over the wall, optionally placed, success) less costs, a crash ending
in potential 0 and a collision penalty.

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
- "moving it towards the target location" is read two ways, both offered (``transport_path``):
  ``"straight"`` (the default, the reading of every earlier record) pays for the decrease of the
  straight-line distance from the cube to the tray; but the straight line from the cube's start
  to the tray runs through the wall, so lifting the cube over the wall first makes that distance
  *grow* and carrying it low towards the wall pays until the crash. ``"over_wall"`` measures the
  length of the shortest path that clears the wall's crest instead (:func:`transport_distance`):
  the cube gains by going up before it goes across, and the two readings agree wherever the
  straight line clears the wall (above it, or on the tray's side).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .scene import CUBE_HALF, TRAY_CENTER, WALL_CENTER, WALL_SIZE

#: the cube's centre must pass this high over the wall's crest: half the cube plus 2 cm of margin
WALL_CLEARANCE = CUBE_HALF + 0.02
TRANSPORT_PATHS = ("straight", "over_wall")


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
        + transport_gain * (decrease of the cube-tray distance [m]) while it is held or in flight,
          the distance measured along ``transport_path`` (:func:`transport_distance`)
        - violation_forfeit * (the three progress terms summed over the episode) on a violation

    ``violation_forfeit`` lies in [0, 1]; ``transport_path`` is ``"straight"`` or ``"over_wall"``;
    every other field is a finite number.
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
    transport_path: str = "straight"

    def __post_init__(self):
        if self.transport_path not in TRANSPORT_PATHS:
            raise ValueError(f"ShapedReward.transport_path must be one of {', '.join(map(repr, TRANSPORT_PATHS))}, "
                             f"got {self.transport_path!r}")
        for name in self.__dataclass_fields__:
            if name == "transport_path":
                continue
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


def transport_distance(cube_pos, path: str = "straight") -> float:
    """Distance [m] from the cube's centre to its place in the tray (the tray's centre, a half cube up).

    ``"straight"``: the straight-line distance. ``"over_wall"``: the length of the shortest path
    that passes over the wall's crest, a line along x at the wall's centre plane raised by
    :data:`WALL_CLEARANCE`, wherever the cube is on the start side of the wall and the straight
    line would pass below that crest; elsewhere the straight-line distance. The path over a line
    unfolds into a plane (the two legs' distances to the line add up), so its length is
    ``sqrt(dx**2 + (r_cube + r_tray)**2)``, with dx the x offset and r each point's distance to the
    crest line in the y-z plane. The two readings meet where the straight line touches the crest,
    so the distance is continuous.
    """
    a = np.asarray(cube_pos, dtype=float)
    straight = float(np.linalg.norm(a - TRAY_CENTER - [0, 0, CUBE_HALF]))  # as the env always computed it
    if path == "straight":
        return straight
    if path != "over_wall":
        raise ValueError(f"transport path must be one of {', '.join(map(repr, TRANSPORT_PATHS))}, got {path!r}")
    b = TRAY_CENTER + np.array([0.0, 0.0, CUBE_HALF])
    wall_y = float(WALL_CENTER[1])
    crest_z = float(WALL_CENTER[2] + WALL_SIZE[2] / 2) + WALL_CLEARANCE
    if a[1] >= wall_y:  # on the tray's side (or over the wall's centre plane): nothing left to clear
        return straight
    z_at_wall = a[2] + (b[2] - a[2]) * (wall_y - a[1]) / (b[1] - a[1])
    if z_at_wall >= crest_z:
        return straight
    r_a = math.hypot(wall_y - a[1], crest_z - a[2])
    r_b = math.hypot(b[1] - wall_y, crest_z - b[2])
    return math.hypot(b[0] - a[0], r_a + r_b)


@dataclass(frozen=True)
class StagedReward:
    """Weights of the staged reward (issue 37's H3; ``reward="staged"``): Section 4.4's factors paid by
    the *stage* the state is in, as robosuite's staged rewards (reach, grasp, lift, hover), rather than
    by one-off bonuses that are kept whatever happens next.

    Each state has a potential Φ (its stage's value):

    - not gripped: ``reach * (1 - tanh(reach_scale * d))``, d the TCP-to-cube distance [m] (the
      "ambivalent" distance term: it counts only in this stage). robosuite's reach stage uses a scale
      of 10, which is flat beyond about 25 cm; the default 3 still slopes at the distance of the
      workspace's centre from the cube (about 0.35 m: 1 - tanh(1.05) = 0.22), where an untrained
      policy's targets lie;
    - gripped (the gripper closed with both fingers on the cube, the cube on the table): ``grip``;
    - held (gripped and off the table): from ``lift`` up to ``carry`` as the cube's distance to the tray,
      measured along the shortest path over the wall (:func:`transport_distance`, ``"over_wall"``),
      shrinks from its value at the episode's start to 0: ``lift + (carry - lift) * clip(1 - D / D0, 0, 1)``;
    - placed (issue 37's H10; only where ``place`` is set): the gripper open and the cube inside the tray
      (its centre within the floor, below the rim) but not yet the success state, because a finger still
      touches it or it still moves: ``place``. Without it (``place=None``, the default, as the first
      staged records were made) such a state is in the reach stage, so releasing the cube in the tray
      takes back the carry stage's value until a later move leaves it at rest and untouched;
    - the success state: ``success``.

    A move is paid ``Φ(after) - Φ(before) - move_cost - effort_cost * (joint path length [rad])``, so an
    episode's progress terms telescope to Φ(end) - Φ(start): losing a stage (dropping the cube) takes its
    value back, and no stage pays twice. A move that ends in a violation (collision, move time-out) ends
    in Φ = 0 and costs the collision penalty on top, falling linearly from ``collision_early`` at the
    first move to ``collision_late`` at the last ("heavily penalized", harsher early than late,
    Section 4.4): a crash keeps no progress, so every crash returns less than any episode that ends
    without one, as long as the penalty exceeds the move costs of the moves the crash saves (checked:
    ``collision_late > move_cost * 8``, the IK env's move budget). This is potential-based shaping (Ng,
    Harada and Russell 1999) of the sparse reward "success minus collision".

    Checks: every field a finite number >= 0 (``place`` may be None), ``reach < grip < lift <= carry <
    success`` and, where set, ``carry < place < success``.
    """

    move_cost: float = 0.1
    effort_cost: float = 0.02
    collision_early: float = 5.0
    collision_late: float = 2.0
    reach: float = 1.0
    reach_scale: float = 3.0
    grip: float = 2.0
    lift: float = 3.0
    carry: float = 7.0
    success: float = 10.0
    place: float | None = None

    def __post_init__(self):
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            if name == "place" and value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise ValueError(f"StagedReward.{name} must be a finite number >= 0, got {value!r}")
            object.__setattr__(self, name, float(value))
        if not self.reach < self.grip < self.lift <= self.carry < self.success:
            raise ValueError(f"StagedReward's stage values must rise with the stage, reach < grip < lift <= carry < "
                             f"success; got {self.reach}, {self.grip}, {self.lift}, {self.carry}, {self.success}")
        if self.place is not None and not self.carry < self.place < self.success:
            raise ValueError(f"StagedReward.place must lie between carry and success ({self.carry} < place < "
                             f"{self.success}), got {self.place}")
        if min(self.collision_early, self.collision_late) <= 8 * self.move_cost:
            raise ValueError(f"StagedReward's collision penalties ({self.collision_early}, {self.collision_late}) must "
                             f"exceed 8 moves' cost (8 x {self.move_cost}), or a crash could save more than it costs")

    def potential(self, stage: str, d_tcp_cube: float = 0.0, transport: float = 0.0, transport_start: float = 1.0) -> float:
        """Φ of a state in ``stage`` (``"reach"``, ``"grip"``, ``"held"``, ``"placed"``, ``"success"`` or
        ``"violation"``)."""
        if stage == "reach":
            return self.reach * (1.0 - math.tanh(self.reach_scale * d_tcp_cube))
        if stage == "grip":
            return self.grip
        if stage == "held":
            share = 1.0 - transport / transport_start if transport_start > 0 else 1.0
            return self.lift + (self.carry - self.lift) * min(1.0, max(0.0, share))
        if stage == "placed":
            if self.place is None:
                raise ValueError("stage 'placed' needs StagedReward.place (None: this reward has no placed stage)")
            return self.place
        if stage == "success":
            return self.success
        if stage == "violation":
            return 0.0
        raise ValueError(f"unknown stage {stage!r}; accepted: reach, grip, held, placed, success, violation")


def reward_weights(cls: type, value, name: str):
    """A reward's weights from an env keyword: ``None`` (the defaults), an instance of ``cls``, or a
    mapping of its fields (e.g. from a YAML config; an unknown field is an error naming it)."""
    if value is None:
        return cls()
    if isinstance(value, dict):
        fields = set(cls.__dataclass_fields__)
        bad = sorted(set(value) - fields)
        if bad:
            raise ValueError(f"unknown {cls.__name__} field(s) {bad}; accepted: {', '.join(sorted(fields))}")
        return cls(**value)  # checks and converts each value
    if not isinstance(value, cls):
        raise ValueError(f"{name} must be a {cls.__name__} or a mapping of its fields, got {type(value).__name__}")
    return value


def staged_terms(w: StagedReward, stage: str, move_share: float, path_length: float, d_tcp_cube: float,
                 transport: float, transport_start: float, potential_before: float) -> tuple[dict, float]:
    """The staged reward's terms for a move ending in ``stage`` (``move_share``: (moves - 1) / (max
    moves - 1), where the collision penalty lies between its early and late values) and the potential
    after the move."""
    collision = w.collision_early + (w.collision_late - w.collision_early) * move_share
    phi = w.potential(stage, d_tcp_cube, transport, transport_start)
    terms = {
        "move_cost": -w.move_cost,
        "effort": -w.effort_cost * path_length,
        "collision": -collision if stage == "violation" else 0.0,
        "stage": phi - potential_before,
    }
    return terms, phi
