"""Pick-and-place over a wall with the Franka Panda in PyBullet (thesis Figure 2.1, Sections 2.1.4.2, 4.3-4.5).

The robot stands on a table.  A small cube (5 cm, ``cube_small.urdf``) starts in
a region in front of the robot; a red wall separates that region from a tray
(``tray/traybox.urdf`` at half size).  The cube must be picked up, carried over
the wall and released in the tray without the arm or gripper touching the
table, the wall or the tray.  The cube's start (x, y, yaw) is drawn at every reset from
:data:`CUBE_START_LOW` .. :data:`CUBE_START_HIGH`; ``start_region`` (default 1) shrinks that
region about its centre, and ``start_region=0`` starts the cube at the centre every episode (the
thesis does not say whether its object's start varies, so both readings are offered).

Frames and units: metres, radians, the world frame of PyBullet (z up).  The
robot base (``panda_link0``) sits at :data:`ROBOT_BASE` with identity
orientation.  The *tool centre point* (TCP) is PyBullet's ``panda_grasptarget``:
the flange rotated by -45 degrees about z and shifted 0.105 m along z, i.e.
between the fingertips.  Poses are ``[x, y, z, roll, pitch, yaw]`` with the
angles of eq. (4.4) (``R = Rz(yaw) Ry(pitch) Rx(roll)``).

Two environments share the scene:

``PandaPickPlaceWall-v0`` (:class:`PandaPickPlaceWallEnv`), joint control.
    Action, 8 values in [-1, 1]: seven joint-position target *deltas*, scaled by
    :data:`JOINT_DELTA` (0.05 rad) and added to the previous targets (clipped to
    Franka's limits), and a gripper command (> 0 open, <= 0 close).  One control
    step holds the targets for :data:`CONTROL_SUBSTEPS` = 12 physics steps of
    1/240 s, i.e. 0.05 s; at most :data:`JOINT_MAX_MOVES` = 400 control steps
    (20 s) per episode.

``PandaPickPlaceWallIK-v0`` (:class:`PandaPickPlaceWallIKEnv`), RL-IK (Algorithm 4.1).
    Action, 7 values in [-1, 1]: the TCP target pose and a gripper command.
    Position: linearly from [-1, 1] to :data:`IK_WORKSPACE_LOW` ..
    :data:`IK_WORKSPACE_HIGH` (x 0.2..0.8, y -0.45..0.5, z 0.625..1.125, i.e. up
    to 0.5 m above the table top).  Orientation: roll = pi + a3 * pi/2,
    pitch = a4 * pi/2, yaw = a5 * pi (a0 = ... = 0 with roll = pi is the gripper
    pointing straight down).  Gripper: > 0 open, <= 0 close, actuated *after*
    the arm motion.  One action is one *move*: the Levenberg-Marquardt iterates
    (eq. 4.7, :func:`envs.panda.kinematics.ik_iterates`) from the current joint
    configuration are driven through the simulator, each iterate approached at
    no more than :data:`IK_JOINT_SPEED` rad/s per joint under position control,
    with collision and time-limit monitoring on every physics step; a violation
    breaks the move off and ends the episode.  At most 8 moves per episode.

Episode ends (``info["termination"]``):
    ``"success"`` (terminated): the cube rests inside the tray (its centre within
    the tray floor, below the rim, slower than 5 cm/s) and no finger touches it.
    ``"collision"`` (terminated): a link of the arm or gripper (not the base,
    which stands on the table) touched the table, the wall or the tray.
    ``"time_limit"`` (terminated, IK env only): one move took more than
    :data:`IK_MOVE_TIME_LIMIT` s of simulated time.
    ``"cube_dropped"`` (terminated): the cube fell off the table.
    ``"move_limit"`` (truncated): the move budget is used up.
    ``None`` while the episode runs.

Other info keys, at every step (running values over the episode so far, so that an
episode cut off by an outer ``TimeLimit`` wrapper reports them too): ``is_success``,
``moves``, ``sim_time``, ``cube_position``, ``cube_lifted`` (the cube was held off the
table at some point of the episode), ``collision_with`` (``"table"``, ``"wall"`` or
``"tray"`` on a collision, else ``None``) and the smoothness measures of
:class:`JointSmoothness`: ``joint_path_length`` [rad], ``joint_mean_sq_jerk``
[rad^2/s^6] and ``joint_log_dimensionless_jerk``. They are computed from the
simulator's arm joint positions sampled at the fixed rate :data:`SMOOTHNESS_RATE_HZ`
(240 Hz: every physics step), the same for both environments whatever the agent's
decision rate, from the joint state at reset on; ``joint_mean_sq_jerk_20hz`` and
``joint_log_dimensionless_jerk_20hz`` are the same measures from samples every 12
physics steps (20 Hz, the joint env's control rate), which see the commanded
sequence of positions but not how the position servo snaps to each new target.

Observation (``observation=`` keyword, :mod:`envs.panda.observation`): ``"euler"`` (the default),
31 float32: joint positions (7), joint velocities (7), gripper width (1), TCP pose (6), cube pose
(6), tray position (3), moves used (1); its Euler roll wraps at the top-down grasp (roll = +-pi).
``"relative"`` (41 float32): the same state with rotations as their first two columns (no branch
cut), the TCP-to-cube and cube-to-tray vectors, a grasp flag (the grip check below) and the share
of the move budget used.

Grip check (``grip_check=`` keyword): ``"touch"`` (the default, as the first records were made): the
cube counts as gripped when both fingers touch it, which closed fingers pressed onto its top pass too;
``"between"``: both fingers touch it with the fingers at least half the cube's width apart (issue 37's
H9). It decides the grasp flag, the staged reward's grip stage and the shaped reward's grip bonus. ``euler_observation()`` gives the default one whatever the option (the
scripted and hand-written policies read it).

Training-only start (IK env, ``grasped_start=`` share in [0, 1], default 0; issue 37's H4, a
departure from the thesis): that share of the resets continues to the state the scripted solution
reaches after its first three moves (cube grasped and lifted), the three moves counted and not paid.

Rewards (``reward=`` keyword):

``"naive"``, Section 2.1.4.2: ``r = col - d(p_a, p_o) + I_goal + t`` with
``col = -c`` on a collision (``collision_penalty`` c, default 10), ``d`` the
TCP-to-cube distance after the action, ``I_goal`` 1 on success, and
``t = -n (1 - I_goal)`` with n the number of moves (actions) used so far
(in the joint env every control step is an action, so this term grows to -400
per step there; the formula is the thesis's, which counts RL-IK moves).

``"staged"`` (issue 37's H3: Section 4.4 read by the stage a state is in, :class:`StagedReward`,
``staged=``) and ``"shaped"`` (Section 4.4, :class:`ShapedReward`, ``shaped=``; both take the
dataclass or a mapping of its fields): :mod:`envs.panda.reward` describes their terms and says how
each of Section 4.4's factors is read.
"""

from __future__ import annotations

import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pybullet
import pybullet_data
from gymnasium import spaces

from . import kinematics as K
from .observation import OBSERVATIONS, observation_bounds, relative_observation
from .queries import GRIP_CHECKS, SceneQueries
from .reward import ShapedReward, StagedReward, grasp_misalignment, reward_weights, staged_terms, transport_distance
from .scene import (
    ARM_FORCES,
    ARM_JOINTS,
    BASE_T_WORLD,
    CONTROL_SUBSTEPS,
    CUBE_HALF,
    CUBE_START_HIGH,
    CUBE_START_LOW,
    FINGER_FORCE,
    FINGER_JOINTS,
    FINGER_OPEN,
    FLANGE_TO_TCP,
    FRANKA_MIN_JOINT_SPEED,
    GRIPPER_TIME,
    HOME,
    IK_JOINT_SPEED,
    IK_MAX_ITERATIONS,
    IK_MAX_MOVES,
    IK_MAX_STEP,
    IK_MOVE_TIME_LIMIT,
    IK_SETTLE_TIME,
    IK_WORKSPACE_HIGH,
    IK_WORKSPACE_LOW,
    JOINT_DELTA,
    JOINT_MAX_MOVES,
    OBS_SIZE,
    ROBOT_BASE,
    SETTLED_SPEED,
    TABLE_POSITION,
    TABLE_TOP,
    TCP_TO_FLANGE,
    TIME_STEP,
    TRAY_CENTER,
    TRAY_SCALE,
    WALL_CENTER,
    WALL_SIZE,
    ik_action,
    tcp_pose_from_action,
)
from .scripted import scripted_ik_policy
from .smoothness import JointSmoothness

__all__ = [
    "PandaPickPlaceWallEnv", "PandaPickPlaceWallIKEnv", "ShapedReward", "StagedReward", "transport_distance",
    "grasp_misalignment", "JointSmoothness", "SMOOTHNESS_RATE_HZ", "ROBOT_BASE", "TABLE_TOP", "WALL_CENTER",
    "WALL_SIZE", "TRAY_CENTER", "CUBE_START_LOW", "CUBE_START_HIGH", "IK_WORKSPACE_LOW", "IK_WORKSPACE_HIGH",
    "FLANGE_TO_TCP", "ik_action", "tcp_pose_from_action", "scripted_ik_policy", "OBS_SIZE",
]

# moves of the scripted solution that a grasped start (PandaPickPlaceWallIKEnv's grasped_start) skips
GRASPED_START_MOVES = 3

# ---------------------------------------------------------------- rewards
_REWARDS = ("naive", "shaped", "staged")


# ---------------------------------------------------------------- smoothness
SMOOTHNESS_SAMPLE_STEPS = 1  # sample the arm's joint positions every physics step ...
SMOOTHNESS_RATE_HZ = 1.0 / (SMOOTHNESS_SAMPLE_STEPS * TIME_STEP)  # ... i.e. at 240 Hz
# A second, coarse sampling at the joint env's control rate (every CONTROL_SUBSTEPS physics steps,
# 20 Hz): it sees the sequence of commanded positions rather than how the position servo follows
# each step change of its target between two commands.
SMOOTHNESS_COARSE_STEPS = CONTROL_SUBSTEPS


# ---------------------------------------------------------------- the scene
class _PandaPickPlaceScene(SceneQueries, gym.Env):
    """Scene, bookkeeping, rewards and observations shared by both environments."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}
    max_moves: int

    def __init__(self, reward: str = "naive", collision_penalty: float = 10.0, shaped: ShapedReward | None = None,
                 start_region: float = 1.0, render_mode: str | None = None, observation: str = "euler",
                 staged: StagedReward | None = None, grip_check: str = "touch"):
        if grip_check not in GRIP_CHECKS:
            raise ValueError(f"unknown grip_check {grip_check!r}; accepted: {', '.join(GRIP_CHECKS)}")
        self.grip_check = grip_check
        if reward not in _REWARDS:
            raise ValueError(f"unknown reward {reward!r}; accepted: {', '.join(_REWARDS)}")
        if observation not in OBSERVATIONS:
            raise ValueError(f"unknown observation {observation!r}; accepted: {', '.join(OBSERVATIONS)}")
        if not isinstance(collision_penalty, (int, float)) or not math.isfinite(collision_penalty) or collision_penalty < 0:
            raise ValueError(f"collision_penalty must be a finite number >= 0, got {collision_penalty!r}")
        shaped, staged = reward_weights(ShapedReward, shaped, "shaped"), reward_weights(StagedReward, staged, "staged")
        if isinstance(start_region, bool) or not isinstance(start_region, (int, float)) \
                or not 0.0 <= start_region <= 1.0:
            raise ValueError(f"start_region must be a number in [0, 1] (1: the whole start region, 0: a fixed start at "
                             f"its centre), got {start_region!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"unknown render_mode {render_mode!r}; accepted: None, rgb_array")
        self.start_region = float(start_region)
        self.reward_type = reward
        self.collision_penalty = float(collision_penalty)
        self.shaped, self.staged = shaped, staged
        self.observation_kind = observation
        self.render_mode = render_mode

        low, high = observation_bounds(observation, self.max_moves)
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self._euler_low, self._euler_high = observation_bounds("euler", self.max_moves)

        self._cid = pybullet.connect(pybullet.DIRECT)
        self._build_scene()
        self._reset_bodies([0.5, -0.2, TABLE_TOP + CUBE_HALF], 0.0)
        self._moves = 0
        self._terminal = True
        self._smooth = JointSmoothness(SMOOTHNESS_SAMPLE_STEPS * TIME_STEP)
        self._smooth_coarse = JointSmoothness(SMOOTHNESS_COARSE_STEPS * TIME_STEP)
        self._n_physics = 0
        self._cube_lifted = False
        self._sim_time = 0.0

    # -- construction
    def _build_scene(self) -> None:
        cid = self._cid
        pybullet.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=cid)
        pybullet.setGravity(0, 0, -9.81, physicsClientId=cid)
        pybullet.setTimeStep(TIME_STEP, physicsClientId=cid)
        # sorted overlapping pairs make the contact solve independent of the previous episodes
        pybullet.setPhysicsEngineParameter(deterministicOverlappingPairs=1, physicsClientId=cid)
        data = Path(pybullet_data.getDataPath())
        self._table = pybullet.loadURDF(str(data / "table/table.urdf"), TABLE_POSITION.tolist(), useFixedBase=True, physicsClientId=cid)
        self._robot = pybullet.loadURDF(str(data / "franka_panda/panda.urdf"), ROBOT_BASE.tolist(), useFixedBase=True, physicsClientId=cid)
        self._tray = pybullet.loadURDF(str(data / "tray/traybox.urdf"), TRAY_CENTER.tolist(), globalScaling=TRAY_SCALE,
                                       useFixedBase=True, physicsClientId=cid)
        wall_col = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=(WALL_SIZE / 2).tolist(), physicsClientId=cid)
        wall_vis = pybullet.createVisualShape(pybullet.GEOM_BOX, halfExtents=(WALL_SIZE / 2).tolist(), rgbaColor=[0.8, 0.1, 0.1, 1],
                                              physicsClientId=cid)
        self._wall = pybullet.createMultiBody(0, wall_col, wall_vis, WALL_CENTER.tolist(), physicsClientId=cid)
        self._cube_urdf = str(data / "cube_small.urdf")
        self._cube = None
        self._static = (self._table, self._wall, self._tray)
        self._static_bit = {body: 1 << i for i, body in enumerate(self._static)}  # in queries.STATIC_NAMES's order
        for j in FINGER_JOINTS:
            pybullet.changeDynamics(self._robot, j, lateralFriction=1.0, physicsClientId=cid)

    def _reset_bodies(self, cube_xyz, cube_yaw: float) -> None:
        cid = self._cid
        for j, q in zip(ARM_JOINTS, HOME):
            pybullet.resetJointState(self._robot, j, q, 0.0, physicsClientId=cid)
        for j in FINGER_JOINTS:
            pybullet.resetJointState(self._robot, j, FINGER_OPEN, 0.0, physicsClientId=cid)
        # A fresh cube: moving the old one would keep its contact manifolds, whose warm-start
        # impulses from the last episode make equal seeds give (slightly) unequal episodes.
        if self._cube is not None:
            pybullet.removeBody(self._cube, physicsClientId=cid)
        self._cube = pybullet.loadURDF(
            self._cube_urdf, list(cube_xyz), pybullet.getQuaternionFromEuler([0, 0, cube_yaw]), physicsClientId=cid
        )

    def close(self) -> None:
        if getattr(self, "_cid", None) is not None:
            try:
                pybullet.disconnect(self._cid)
            except pybullet.error:
                pass
            self._cid = None

    def __del__(self):
        try:
            self.close()
        except Exception:  # at interpreter exit pybullet may already be gone
            pass

    def euler_observation(self) -> np.ndarray:
        """The ``"euler"`` observation (the default one) whatever ``observation`` the env gives: the
        scripted and hand-written policies read it."""
        q, dq, width = self._joint_state()
        tcp = K.pose_vector(self._tcp_pose(q))
        cube_pos, cube_rpy = self._cube_pose()
        obs = np.concatenate([q, dq, [width], tcp, cube_pos, cube_rpy, TRAY_CENTER, [self._moves]])
        return np.clip(obs, self._euler_low, self._euler_high).astype(np.float32)

    def _observation(self) -> np.ndarray:
        if self.observation_kind == "euler":
            return self.euler_observation()
        q, dq, width = self._joint_state()
        pos, orn = pybullet.getBasePositionAndOrientation(self._cube, physicsClientId=self._cid)
        rot = np.array(pybullet.getMatrixFromQuaternion(orn)).reshape(3, 3)
        obs = relative_observation(q, dq, width, self._tcp_pose(q), pos, rot, self.grasp_flag(),
                                   self._moves / self.max_moves)
        return np.clip(obs, self.observation_space.low, self.observation_space.high).astype(np.float32)

    def _transport_distance(self, cube_pos) -> float:
        """The cube's distance to the tray along the shaped reward's ``transport_path``."""
        return transport_distance(cube_pos, self.shaped.transport_path)

    # -- physics
    def _command_arm(self, q_target: np.ndarray) -> None:
        pybullet.setJointMotorControlArray(
            self._robot, ARM_JOINTS, pybullet.POSITION_CONTROL, targetPositions=q_target.tolist(), forces=ARM_FORCES,
            physicsClientId=self._cid,
        )

    def _command_gripper(self, open_: bool) -> None:
        target = FINGER_OPEN if open_ else 0.0
        pybullet.setJointMotorControlArray(
            self._robot, FINGER_JOINTS, pybullet.POSITION_CONTROL, targetPositions=[target, target],
            forces=[FINGER_FORCE, FINGER_FORCE], physicsClientId=self._cid,
        )

    def _physics_step(self) -> bool:
        """One physics step; True when it ended in a collision (then ``_collision_with`` names the object)."""
        cid = self._cid
        pybullet.stepSimulation(physicsClientId=cid)
        self._sim_time += TIME_STEP
        n = self._n_physics = self._n_physics + 1
        fine, coarse = n % SMOOTHNESS_SAMPLE_STEPS == 0, n % SMOOTHNESS_COARSE_STEPS == 0
        if fine or coarse:
            q = [st[0] for st in pybullet.getJointStates(self._robot, ARM_JOINTS, physicsClientId=cid)]
            if fine:
                self._smooth.add(q)
            if coarse:
                self._smooth_coarse.add(q)
        self._collision_with = self._collided()
        return self._collision_with is not None

    # -- gym API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        start = self.np_random.uniform(CUBE_START_LOW, CUBE_START_HIGH)
        if self.start_region != 1.0:  # shrink the draw towards the region's centre (the same random stream)
            centre = 0.5 * (CUBE_START_LOW + CUBE_START_HIGH)
            start = centre + self.start_region * (start - centre)
        x, y, yaw = start
        self._reset_bodies([x, y, TABLE_TOP + CUBE_HALF], yaw)
        self._q_target = HOME.copy()
        self._gripper_open = True
        self._command_arm(self._q_target)
        self._command_gripper(True)
        self._moves = 0
        self._sim_time = 0.0
        self._grasp_rewarded = False
        self._grip_rewarded = False
        self._progress_paid = 0.0  # approach + align + transport paid so far this episode (violation_forfeit)
        self._collision_with = None
        self._terminal = False
        q, _, _ = self._joint_state()
        self._n_physics = 0
        self._smooth.reset(q)
        self._smooth_coarse.reset(q)
        self._cube_lifted = False
        cube_pos, cube_rpy = self._cube_pose()
        tcp = self._tcp_pose(q)
        self._d_tcp_cube = float(np.linalg.norm(tcp[:3, 3] - cube_pos))
        self._d_cube_tray = self._transport_distance(cube_pos)
        self._misalignment = grasp_misalignment(tcp, float(cube_rpy[2]))
        if self.reward_type == "staged":
            self._transport_start = transport_distance(cube_pos, "over_wall")
            self._potential = self.staged.potential("reach", self._d_tcp_cube)
        return self._observation(), self._info(None)

    def _info(self, termination, **extra) -> dict:
        cube_pos, _ = self._cube_pose()
        info = {
            "termination": termination,
            "is_success": termination == "success",
            "moves": self._moves,
            "sim_time": self._sim_time,
            "cube_position": cube_pos,
            "cube_lifted": self._cube_lifted,
        }
        info.update(self._smooth.info())
        info.update({f"{k}_20hz": v for k, v in self._smooth_coarse.info().items() if k != "joint_path_length"})
        info.update(extra)
        return info

    def _finish(self, collided: bool, timed_out: bool, path_length: float, extra: dict):
        """Shared end of a step: termination, reward, observation, info."""
        self._moves += 1
        success = not collided and not timed_out and self._cube_in_tray()
        dropped = not success and not collided and self._cube_dropped()
        if collided:
            termination = "collision"
        elif timed_out:
            termination = "time_limit"
        elif success:
            termination = "success"
        elif dropped:
            termination = "cube_dropped"
        elif self._moves >= self.max_moves:
            termination = "move_limit"
        else:
            termination = None
        terminated = termination in ("collision", "time_limit", "success", "cube_dropped")
        truncated = termination == "move_limit"
        reward, terms = self._reward(collided or timed_out, success, path_length)
        self._terminal = terminated or truncated
        info = self._info(termination, reward_terms=terms, collision_with=self._collision_with if collided else None, **extra)
        return self._observation(), reward, terminated, truncated, info

    def _reward(self, violation: bool, success: bool, path_length: float) -> tuple[float, dict]:
        q, _, _ = self._joint_state()
        tcp_t = self._tcp_pose(q)
        tcp = tcp_t[:3, 3]
        cube_pos, cube_rpy = self._cube_pose()
        d_tcp_cube = float(np.linalg.norm(tcp - cube_pos))
        d_cube_tray = self._transport_distance(cube_pos)
        held = self._cube_held()
        self._cube_lifted = self._cube_lifted or bool(held)
        misalignment = self._misalignment
        if self.reward_type == "naive":
            # Section 2.1.4.2: r = col - d(p_a, p_o) + I_goal + t,  t = -n (1 - I_goal)
            goal = 1.0 if success else 0.0
            terms = {
                "collision": -self.collision_penalty if violation else 0.0,
                "distance": -d_tcp_cube,
                "goal": goal,
                "moves": -self._moves * (1.0 - goal),
            }
        elif self.reward_type == "staged":
            terms = self._staged_terms(violation, success, path_length, held, d_tcp_cube, cube_pos)
        else:
            w = self.shaped
            # earlier collisions point at worse plans and cost more (Section 4.4, "critical rewards")
            frac = (self._moves - 1) / max(self.max_moves - 1, 1)
            collision = w.collision_early + (w.collision_late - w.collision_early) * frac
            grasp = grip = 0.0
            if held and not self._grasp_rewarded:
                grasp, self._grasp_rewarded = w.grasp_bonus, True
            if w.grip_bonus and not self._grip_rewarded and not self._gripper_open and self.grasp_flag():
                grip, self._grip_rewarded = w.grip_bonus, True
            carrying = held or (self._grasp_rewarded and not success)
            if w.align_gain:  # the misalignment is only computed where it is paid for
                misalignment = grasp_misalignment(tcp_t, float(cube_rpy[2]))
            terms = {
                "move_cost": -w.move_cost,
                "effort": -w.effort_cost * path_length,
                "collision": -collision if violation else 0.0,
                "grasp": grasp,
                "success": w.success_bonus if success else 0.0,
                "approach": 0.0 if carrying or success else w.approach_gain * (self._d_tcp_cube - d_tcp_cube),
                "transport": w.transport_gain * (self._d_cube_tray - d_cube_tray) if carrying or success else 0.0,
                "grip": grip,
                "align": 0.0 if carrying or success else w.align_gain * (self._misalignment - misalignment),
            }
            progress = terms["approach"] + terms["transport"] + terms["align"]
            self._progress_paid += progress
            if w.violation_forfeit and violation:  # only added where it is used: the default reward is unchanged
                terms["forfeit"] = -w.violation_forfeit * self._progress_paid
        self._d_tcp_cube, self._d_cube_tray, self._misalignment = d_tcp_cube, d_cube_tray, misalignment
        return float(sum(terms.values())), terms

    def _stage(self, violation: bool, success: bool, held: bool) -> str:
        if violation:
            return "violation"
        if success:
            return "success"
        if held:
            return "held"
        if self.staged.place is not None and self._gripper_open and self._cube_inside_tray():
            return "placed"
        return "grip" if not self._gripper_open and self.grasp_flag() else "reach"

    def _staged_terms(self, violation: bool, success: bool, path_length: float, held: bool, d_tcp_cube: float,
                      cube_pos) -> dict:
        terms, self._potential = staged_terms(
            self.staged, self._stage(violation, success, held), (self._moves - 1) / max(self.max_moves - 1, 1),
            path_length, d_tcp_cube, transport_distance(cube_pos, "over_wall"), self._transport_start, self._potential)
        return terms

    def _check_action(self, action) -> np.ndarray:
        if self._terminal:
            raise RuntimeError("step() called on a finished episode; call reset() first")
        a = np.asarray(action, dtype=float)
        if a.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape}, got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite, got {a.tolist()}")
        return np.clip(a, -1.0, 1.0)  # like most continuous-control envs, out-of-range actions saturate

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return self.camera_image()

    def camera_image(self, width: int = 320, height: int = 240, target=(0.45, 0.05, TABLE_TOP), distance: float = 1.6,
                     yaw: float = 50.0, pitch: float = -35.0, fov: float = 60.0) -> np.ndarray:
        """An RGB image (height, width, 3) of the scene from PyBullet's software renderer
        (``ER_TINY_RENDERER``, which needs no display or GPU); the defaults are what ``render()`` shows."""
        view = pybullet.computeViewMatrixFromYawPitchRoll(list(target), distance, yaw, pitch, 0, 2, physicsClientId=self._cid)
        proj = pybullet.computeProjectionMatrixFOV(fov, width / height, 0.05, 5, physicsClientId=self._cid)
        _, _, rgba, _, _ = pybullet.getCameraImage(width, height, view, proj, renderer=pybullet.ER_TINY_RENDERER,
                                                  physicsClientId=self._cid)
        return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3]


class PandaPickPlaceWallEnv(_PandaPickPlaceScene):
    """Joint-position control of the pick-and-place task (``PandaPickPlaceWall-v0``); see the module docstring."""

    max_moves = JOINT_MAX_MOVES

    def __init__(self, reward: str = "naive", **kwargs):
        super().__init__(reward=reward, **kwargs)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(8,), dtype=np.float32)

    def step(self, action):
        a = self._check_action(action)
        q_before, _, _ = self._joint_state()
        self._q_target = np.clip(self._q_target + JOINT_DELTA * a[:7], K.Q_MIN, K.Q_MAX)
        self._command_arm(self._q_target)
        self._gripper_open = bool(a[7] > 0)
        self._command_gripper(self._gripper_open)
        collided = False
        for _ in range(CONTROL_SUBSTEPS):
            if self._physics_step():
                collided = True
                break
        q_after, _, _ = self._joint_state()
        return self._finish(collided, False, float(np.abs(q_after - q_before).sum()), {})


class PandaPickPlaceWallIKEnv(_PandaPickPlaceScene):
    """RL-IK version (``PandaPickPlaceWallIK-v0``): each action is a TCP target pose and a gripper command.

    ``ik_options`` are passed to :func:`envs.panda.kinematics.ik_iterates`
    (defaults: LM, tolerance 1e-4 m / 1e-3 rad, at most 150 iterations, steps
    of at most 0.2 rad).
    """

    max_moves = IK_MAX_MOVES

    def __init__(self, reward: str = "naive", ik_options: dict | None = None, joint_speed: float = IK_JOINT_SPEED,
                 grasped_start: float = 0.0, **kwargs):
        if isinstance(grasped_start, bool) or not isinstance(grasped_start, (int, float)) \
                or not 0.0 <= grasped_start <= 1.0:
            raise ValueError(f"grasped_start must be a share in [0, 1] (of the resets that start from the scripted "
                             f"grasp), got {grasped_start!r}")
        self.grasped_start = float(grasped_start)
        if isinstance(joint_speed, bool) or not isinstance(joint_speed, (int, float)) or not math.isfinite(joint_speed) \
                or not 0 < joint_speed <= FRANKA_MIN_JOINT_SPEED:
            raise ValueError(f"joint_speed must lie in (0, {FRANKA_MIN_JOINT_SPEED}] rad/s (Franka's smallest joint "
                             f"speed limit); got {joint_speed!r}")
        self.joint_speed = float(joint_speed)
        super().__init__(reward=reward, **kwargs)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(7,), dtype=np.float32)
        self.ik_options = {
            "method": "lm",
            "tolerance": 1e-4,
            "orientation_tolerance": 1e-3,
            "max_iterations": IK_MAX_ITERATIONS,
            "max_step": IK_MAX_STEP,
        }
        if ik_options:
            self.ik_options.update(ik_options)
        # fail on bad options now rather than in the middle of an episode
        next(K.ik_iterates(K.forward_kinematics(HOME), HOME, **self.ik_options))

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """The task's start; with ``grasped_start`` > 0 that share of the resets (drawn from the env's
        random stream after the cube's start, and only then) goes on to the state the scripted solution
        reaches after its first :data:`GRASPED_START_MOVES` moves (above the cube, grasp, lift above
        the wall's height), with those moves counted and their rewards not paid: the episode is the rest
        of a task episode. Should the scripted grasp fail, the reset falls back to a fresh task start."""
        obs, info = super().reset(seed=seed, options=options)
        if self.grasped_start and self.np_random.uniform() < self.grasped_start:
            for _ in range(GRASPED_START_MOVES):
                obs, _, terminated, truncated, _ = self.step(scripted_ik_policy(self.euler_observation()))
                if terminated or truncated:
                    break
            if self._terminal or not self._cube_held():
                return super().reset(options=options)
            obs, info = self._observation(), self._info(None, grasped_start=True)
        return obs, info

    def _drive_to(self, q_goal: np.ndarray, deadline: float) -> tuple[bool, bool]:
        """Move the joint targets to ``q_goal`` at ``joint_speed``; returns (collided, timed_out).

        The targets of every physics step of the stretch are computed at once (the same numbers as
        one at a time: (k / ticks) * (q_goal - q_from) + q_from, elementwise)."""
        q_from = self._q_target
        delta = q_goal - q_from
        span = float(np.abs(delta).max())
        ticks = max(1, math.ceil(span / (self.joint_speed * TIME_STEP)))
        targets = (q_from + np.outer(np.arange(1, ticks + 1) / ticks, delta)).tolist()
        robot, cid, control = self._robot, self._cid, pybullet.POSITION_CONTROL
        for target in targets:
            pybullet.setJointMotorControlArray(robot, ARM_JOINTS, control, targetPositions=target, forces=ARM_FORCES,
                                               physicsClientId=cid)
            if self._physics_step():
                return True, False
            if self._sim_time > deadline:
                return False, True
        self._q_target = q_goal
        return False, False

    def _hold(self, seconds: float, deadline: float | None, joints: list[int], min_seconds: float = 0.1) -> tuple[bool, bool]:
        """Keep the commands for up to ``seconds``, or until ``joints`` have come to rest."""
        for k in range(max(1, round(seconds / TIME_STEP))):
            if self._physics_step():
                return True, False
            if deadline is not None and self._sim_time > deadline:
                return False, True
            if (k + 1) * TIME_STEP >= min_seconds and k % 6 == 5:
                speeds = [s[1] for s in pybullet.getJointStates(self._robot, joints, physicsClientId=self._cid)]
                if max(abs(v) for v in speeds) < SETTLED_SPEED:
                    break
        return False, False

    def step(self, action):
        a = self._check_action(action)
        target_tcp = K.pose_matrix(tcp_pose_from_action(a))
        target_flange = BASE_T_WORLD @ target_tcp @ TCP_TO_FLANGE
        q_start, _, _ = self._joint_state()
        deadline = self._sim_time + IK_MOVE_TIME_LIMIT
        collided = timed_out = False
        last = None
        # Algorithm 4.1, lines 8-14: LM iterates driven through the simulator, broken off on a violation
        for it in K.ik_iterates(target_flange, self._q_target, **self.ik_options):
            last = it
            collided, timed_out = self._drive_to(it.q, deadline)
            if collided or timed_out:
                break
        if not (collided or timed_out):
            collided, timed_out = self._hold(IK_SETTLE_TIME, deadline, ARM_JOINTS)
        want_open = bool(a[6] > 0)
        if not (collided or timed_out) and want_open != self._gripper_open:
            self._gripper_open = want_open
            self._command_gripper(want_open)
            # the gripper's own time is not part of the move's time limit
            collided, _ = self._hold(GRIPPER_TIME, None, FINGER_JOINTS, min_seconds=0.15)
        q_end, _, _ = self._joint_state()
        extra = {
            "ik_converged": bool(last is not None and last.converged),
            "ik_iterations": 0 if last is None else last.iteration,
            "ik_position_error": float("nan") if last is None else last.position_error,
            "target_tcp": K.pose_vector(target_tcp),
        }
        return self._finish(collided, timed_out, float(np.abs(q_end - q_start).sum()), extra)
