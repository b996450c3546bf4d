"""The Panda pick-and-place task over a wall (Figure 2.1): both gymnasium environments."""

import math
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
pytest.importorskip("pybullet")

import envs.panda  # noqa: E402,F401  (registers the environments)
from envs.panda import pick_place as P  # noqa: E402

JOINT_ID, IK_ID = "PandaPickPlaceWall-v0", "PandaPickPlaceWallIK-v0"


@pytest.fixture(scope="module")
def ik_env():
    env = P.PandaPickPlaceWallIKEnv()
    yield env
    env.close()


@pytest.fixture(scope="module")
def joint_env():
    env = P.PandaPickPlaceWallEnv()
    yield env
    env.close()


def _scripted_episode(env, seed):
    obs, _ = env.reset(seed=seed)
    observations, rewards, infos = [obs], [], []
    while True:
        obs, r, terminated, truncated, info = env.step(P.scripted_ik_policy(obs))
        observations.append(obs)
        rewards.append(r)
        infos.append(info)
        if terminated or truncated:
            return np.array(observations), np.array(rewards), infos, terminated, truncated


def test_registered_with_gymnasium():
    for env_id, n_act in ((JOINT_ID, 8), (IK_ID, 7)):
        env = gym.make(env_id, reward="shaped")
        assert env.action_space.shape == (n_act,)
        assert env.observation_space.shape == (P.OBS_SIZE,)
        assert env.unwrapped.reward_type == "shaped"
        env.close()


@pytest.mark.parametrize("env_id", [JOINT_ID, IK_ID])
def test_check_env_passes(env_id):
    from gymnasium.utils.env_checker import check_env

    env = gym.make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker's warnings count as failures too
        check_env(env.unwrapped)
    env.close()


def test_equal_seeds_give_equal_episodes(ik_env):
    a = _scripted_episode(ik_env, 11)
    ik_env.reset(seed=3)
    ik_env.step(P.ik_action([0.55, 0.05, P.TABLE_TOP + 0.1]))  # an episode in between, ending in a collision
    b = _scripted_episode(ik_env, 11)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    c = _scripted_episode(ik_env, 12)
    assert not np.array_equal(a[0][0], c[0][0])  # another seed, another cube start


def test_equal_seeds_give_equal_joint_episodes(joint_env):
    def run(seed):
        obs, _ = joint_env.reset(seed=seed)
        joint_env.action_space.seed(seed)
        out = [obs]
        for _ in range(30):
            obs, r, terminated, truncated, _ = joint_env.step(joint_env.action_space.sample())
            out.append(np.append(obs, r))
            if terminated or truncated:
                break
        return out

    for x, y in zip(run(4), run(4), strict=True):
        np.testing.assert_array_equal(x, y)


def test_cube_starts_in_its_region(joint_env):
    for seed in range(10):
        obs, _ = joint_env.reset(seed=seed)
        cube = obs[21:24]
        assert P.CUBE_START_LOW[0] <= cube[0] <= P.CUBE_START_HIGH[0]
        assert P.CUBE_START_LOW[1] <= cube[1] <= P.CUBE_START_HIGH[1]
        assert cube[2] == pytest.approx(P.TABLE_TOP + P.CUBE_HALF, abs=1e-3)
        np.testing.assert_allclose(obs[27:30], P.TRAY_CENTER, atol=1e-6)
        assert obs[30] == 0


@pytest.mark.parametrize("scale", [0.0, 0.5])
def test_start_region_shrinks_the_draw_about_its_centre(scale):
    """start_region scales the cube's start (x, y, yaw) about the region's centre; 0 is a fixed start."""
    full, small = P.PandaPickPlaceWallIKEnv(), P.PandaPickPlaceWallIKEnv(start_region=scale)
    centre = 0.5 * (P.CUBE_START_LOW + P.CUBE_START_HIGH)
    try:
        for seed in range(6):
            a, _ = full.reset(seed=seed)
            b, _ = small.reset(seed=seed)
            # the same random stream: the shrunk start is the full start pulled towards the centre
            want = centre + scale * (np.array([a[21], a[22], a[26]]) - centre)
            np.testing.assert_allclose([b[21], b[22], b[26]], want, atol=2e-4)
        # a fixed start is solved by the scripted policy like any other
        obs, _ = small.reset(seed=123)
        for _ in range(P.IK_MAX_MOVES):
            obs, _, terminated, truncated, info = small.step(P.scripted_ik_policy(obs))
            if terminated or truncated:
                break
        assert info["termination"] == "success"
    finally:
        full.close()
        small.close()


@pytest.mark.parametrize("bad", [-0.1, 1.5, float("nan"), True, "0"])
def test_start_region_rejects_bad_values(bad):
    with pytest.raises(ValueError, match="start_region must be a number in \\[0, 1\\]"):
        P.PandaPickPlaceWallEnv(start_region=bad)


def test_ik_move_into_the_wall_ends_in_collision(ik_env):
    ik_env.reset(seed=0)
    _, r, terminated, truncated, info = ik_env.step(P.ik_action([0.55, P.WALL_CENTER[1], P.TABLE_TOP + 0.1]))
    assert terminated and not truncated
    assert info["termination"] == "collision" and info["collision_with"] == "wall"
    assert info["reward_terms"]["collision"] == -10.0
    assert info["moves"] == 1
    with pytest.raises(RuntimeError, match="reset"):
        ik_env.step(np.zeros(7, dtype=np.float32))


def test_joint_control_into_the_wall_ends_in_collision(joint_env):
    joint_env.reset(seed=0)
    action = np.zeros(8, dtype=np.float32)
    action[1] = 1.0  # the shoulder pitches forward: the hand comes down onto the wall top
    action[7] = 1.0
    for _ in range(P.JOINT_MAX_MOVES):
        _, _, terminated, truncated, info = joint_env.step(action)
        if terminated or truncated:
            break
    assert terminated and info["termination"] == "collision" and info["collision_with"] == "wall"


def test_scripted_policy_succeeds(ik_env):
    # the 100-episode check: python -m envs.panda.check_scripted --episodes 100
    for seed in range(5):
        _, rewards, infos, terminated, truncated = _scripted_episode(ik_env, 100 + seed)
        assert terminated and infos[-1]["termination"] == "success", infos[-1]["termination"]
        assert infos[-1]["is_success"] and len(infos) <= P.IK_MAX_MOVES
        assert all(i["ik_converged"] for i in infos)
        # naive reward of Section 2.1.4.2: the goal indicator cancels the move cost on success
        assert infos[-1]["reward_terms"]["goal"] == 1.0 and infos[-1]["reward_terms"]["moves"] == 0.0
        assert infos[0]["reward_terms"]["moves"] == -1.0


def test_move_limit_truncates_after_eight_moves(ik_env):
    obs, _ = ik_env.reset(seed=1)
    home = obs[15:18].astype(float)
    for k in range(P.IK_MAX_MOVES):
        obs, _, terminated, truncated, info = ik_env.step(P.ik_action(home))
        assert not terminated
        assert obs[30] == k + 1
    assert truncated and info["termination"] == "move_limit"


def test_shaped_reward_terms():
    env = P.PandaPickPlaceWallIKEnv(reward="shaped")
    try:
        _, rewards, infos, _, _ = _scripted_episode(env, 7)
        terms = [i["reward_terms"] for i in infos]
        assert sum(t["grasp"] > 0 for t in terms) == 1  # the grasp bonus is paid once
        assert terms[-1]["success"] == env.shaped.success_bonus
        assert terms[0]["approach"] > 0  # the first move brings the gripper to the cube
        assert all(t["effort"] < 0 and t["move_cost"] < 0 for t in terms)
        np.testing.assert_allclose(rewards, [sum(t.values()) for t in terms])
        # collisions cost more early than late
        env.reset(seed=0)
        *_, info = env.step(P.ik_action([0.55, P.WALL_CENTER[1], P.TABLE_TOP + 0.1]))
        assert info["reward_terms"]["collision"] == -env.shaped.collision_early
    finally:
        env.close()


def _misalignment_by_search(rotation, cube_yaw):
    """grasp_misalignment computed another way: scipy's rotation algebra and a search over the four
    quarter turns of the cube."""
    from scipy.spatial.transform import Rotation

    rot = Rotation.from_matrix(np.asarray(rotation)[:3, :3])
    z = rot.apply([0.0, 0.0, 1.0])
    tilt = math.acos(np.clip(np.dot(z, [0.0, 0.0, -1.0]), -1.0, 1.0))
    x = rot.apply([1.0, 0.0, 0.0])
    heading = math.atan2(x[1], x[0])
    offsets = [abs(math.remainder(heading - (cube_yaw + k * math.pi / 2), 2 * math.pi)) for k in range(4)]
    return tilt + min(offsets)


def test_check_scripted_with_action_noise(capsys):
    from envs.panda import check_scripted

    clean = check_scripted.run(4, seed=5, reward="shaped")
    assert clean["success_rate"] == 1.0 and clean["lift_rate"] == 1.0
    wild = check_scripted.run(4, seed=5, reward="shaped", noise=0.5)
    assert wild["success_rate"] < 1.0 and wild["mean_return"] < clean["mean_return"]
    runs = [check_scripted.run(2, seed=5, reward="shaped", noise=0.5) for _ in range(2)]
    for r in runs:
        r.pop("seconds")
    assert runs[0] == runs[1]  # the noise is seeded: the same episodes
    with pytest.raises(ValueError, match="noise must be a finite number >= 0"):
        check_scripted.run(1, noise=-0.1)
    with pytest.raises(SystemExit):
        check_scripted.main(["--episodes", "1", "--noise", "nan"])
    assert "--noise must be a finite number >= 0, got nan" in capsys.readouterr().err


def test_check_scripted_blend_and_noise_per_dimension():
    from envs.panda import check_scripted

    kw = {"reward": "staged", "start_region": 0.0}
    # a noise of seven stds equal to one number is that number (the same draws, scaled alike)
    one = check_scripted.run(2, seed=3, noise=0.1, per_episode=True, **kw)
    seven = check_scripted.run(2, seed=3, noise=[0.1] * 7, per_episode=True, **kw)
    assert one["per_episode"] == seven["per_episode"]
    # zero noise on position keeps the scripted solution's position: with orientation-only noise of 0.25 it
    # still succeeds more often than with position-only noise of 0.25 (issue 37's H2, seen the other way round)
    ori = check_scripted.run(6, seed=3, noise=[0, 0, 0, 0.25, 0.25, 0.25, 0], **kw)
    pos = check_scripted.run(6, seed=3, noise=[0.25, 0.25, 0.25, 0, 0, 0, 0], **kw)
    assert ori["success_rate"] > pos["success_rate"]
    # blend 1 is the solution; blend 0 never grips (gripper command 0 is closed from the first move)
    assert check_scripted.run(1, blend=1.0, **kw)["success_rate"] == 1.0
    zero = check_scripted.run(1, blend=0.0, per_episode=True, **kw)
    assert zero["lift_rate"] == 0.0 and zero["per_episode"][0]["termination"] != "success"
    with pytest.raises(ValueError, match="blend must be a number in \\[0, 1\\]"):
        check_scripted.run(1, blend=1.5)
    with pytest.raises(ValueError, match="or a list of seven, one per action dimension, got \\[0.1, 0.1\\]"):
        check_scripted.run(1, noise=[0.1, 0.1])


def test_noise_sweep_task_logs_one_row_a_level_on_shared_draws(tmp_path):
    """The harness task behind chapter 4's narrowness: one row per level, each the same as run() with the
    job's seed on the env entry's settings (so levels share their episodes), and bad params named."""
    from types import SimpleNamespace

    from envs.panda import check_scripted
    from harness.records import Record
    from harness.task import TaskContext
    from reproductions.ch4 import task

    job = SimpleNamespace(seed=2, config={"params": {"noise": [0.0, 0.3], "episodes": 2},
                                          "dataset": {"reward": "shaped", "start_region": 0.0}})
    ctx = TaskContext(job, Record(tmp_path), None)
    metrics = task.noise_sweep(ctx)
    assert metrics == {"levels": 2, "episodes_per_level": 2, "start_region": 0.0}
    assert [r["noise"] for r in ctx.rows] == [0.0, 0.3]
    again = check_scripted.run(2, seed=2000, reward="shaped", noise=0.3, start_region=0.0)
    assert ctx.rows[1]["success_rate"] == again["success_rate"] and ctx.rows[1]["mean_return"] == again["mean_return"]
    assert ctx.rows[0]["success_rate"] == 1.0 and ctx.rows[0]["termination=success"] == 2
    for params, what in (({"noise": [], "episodes": 2}, "params.noise must be a non-empty list"),
                         ({"noise": [0.1], "episodes": 0}, "params.episodes must be a positive integer")):
        with pytest.raises(ValueError, match=what):
            task.noise_sweep(TaskContext(SimpleNamespace(seed=0, config={"params": params, "dataset": {}}),
                                                   Record(tmp_path), None))


def test_grasp_misalignment_against_an_independent_computation():
    from scipy.spatial.transform import Rotation

    from envs.panda import kinematics as K

    rng = np.random.default_rng(3)
    for rotation, cube_yaw in zip(Rotation.random(200, random_state=4).as_matrix(), rng.uniform(-4, 4, 200)):
        assert P.grasp_misalignment(rotation, cube_yaw) == pytest.approx(_misalignment_by_search(rotation, cube_yaw),
                                                                         abs=1e-9)
    # zero at the scripted grasp (top-down, heading on a pair of faces), whatever quarter turn is used
    for cube_yaw in (-2.0, 0.0, 0.4, 1.2):
        for quarter in range(-2, 3):
            pose = P.tcp_pose_from_action(P.ik_action([0.5, 0.0, 0.7], yaw=cube_yaw + quarter * math.pi / 2))
            assert P.grasp_misalignment(K.pose_matrix(pose), cube_yaw) == pytest.approx(0.0, abs=1e-6)  # float32 actions
    # a quarter-turn's half off is the largest heading offset; upside down is pi of tilt
    pose = P.tcp_pose_from_action(P.ik_action([0.5, 0.0, 0.7], yaw=0.3 + math.pi / 4))
    assert P.grasp_misalignment(K.pose_matrix(pose), 0.3) == pytest.approx(math.pi / 4, abs=1e-6)
    assert P.grasp_misalignment(np.diag([1.0, -1.0, -1.0]) @ np.diag([1.0, -1.0, -1.0]), 0.0) == pytest.approx(math.pi)


def test_grip_bonus_and_alignment_progress():
    from envs.panda import kinematics as K

    weights = {"grip_bonus": 3.0, "align_gain": 1.5}
    env = P.PandaPickPlaceWallIKEnv(reward="shaped", shaped=weights)
    try:
        observations, rewards, infos, terminated, _ = _scripted_episode(env, 11)
        assert terminated and infos[-1]["is_success"]
        terms = [i["reward_terms"] for i in infos]
        # the grip is paid once, when the gripper closes on the cube (the second move), a move before the lift
        assert [t["grip"] for t in terms][:3] == [0.0, 3.0, 0.0] and sum(t["grip"] for t in terms) == 3.0
        assert [t["grasp"] > 0 for t in terms].index(True) == 2
        # alignment: gain times the decrease of the misalignment read from the observations' TCP pose and cube yaw
        mis = [_misalignment_by_search(K.pose_matrix(o[15:21].astype(float)), float(o[26])) for o in observations]
        for k, t in enumerate(terms):
            if k < 2:  # not carrying yet
                assert t["align"] == pytest.approx(1.5 * (mis[k] - mis[k + 1]), abs=1e-4)
            else:
                assert t["align"] == 0.0
        assert mis[0] > 0.1 and mis[1] < 0.02  # the first move turns the gripper from home onto the cube's faces
        np.testing.assert_allclose(rewards, [sum(t.values()) for t in terms])
    finally:
        env.close()
    # the defaults pay neither: the reward of the earlier records is unchanged
    env = P.PandaPickPlaceWallIKEnv(reward="shaped")
    try:
        _, _, infos, _, _ = _scripted_episode(env, 11)
        assert all(i["reward_terms"]["grip"] == 0.0 and i["reward_terms"]["align"] == 0.0 for i in infos)
    finally:
        env.close()


def _crash_next_to_the_cube(env, seed):
    """Above the cube, then down into the table beside it: the terms of both moves."""
    obs, _ = env.reset(seed=seed)
    cube = obs[21:24].astype(float)
    *_, first = env.step(P.ik_action([cube[0], cube[1], P.TABLE_TOP + 0.15]))
    *_, second = env.step(P.ik_action([cube[0] + 0.07, cube[1], P.TABLE_TOP]))
    assert first["termination"] is None and second["termination"] == "collision"
    return [first["reward_terms"], second["reward_terms"]]


@pytest.mark.parametrize("share", [1.0, 0.5])
def test_violation_forfeit_takes_back_the_episodes_progress(share):
    weights = {"align_gain": 0.7, "violation_forfeit": share}
    env, plain = P.PandaPickPlaceWallIKEnv(reward="shaped", shaped=weights), \
        P.PandaPickPlaceWallIKEnv(reward="shaped", shaped={"align_gain": 0.7})
    try:
        terms, base = _crash_next_to_the_cube(env, 4), _crash_next_to_the_cube(plain, 4)
        progress = sum(t["approach"] + t["align"] + t["transport"] for t in terms)
        assert progress > 0.5  # the crash came with progress towards the cube ...
        assert "forfeit" not in terms[0] and terms[1]["forfeit"] == pytest.approx(-share * progress, abs=1e-12)
        # ... which the forfeit takes back; everything else is the reward without it
        assert progress + terms[1]["forfeit"] == pytest.approx((1.0 - share) * progress, abs=1e-12)
        assert [{k: v for k, v in t.items() if k != "forfeit"} for t in terms] == base
        # a successful episode has no violation: its rewards are the plain ones, bit for bit
        _, rewards, infos, terminated, _ = _scripted_episode(env, 9)
        _, plain_rewards, _, _, _ = _scripted_episode(plain, 9)
        assert terminated and infos[-1]["is_success"]
        np.testing.assert_array_equal(rewards, plain_rewards)
        assert all("forfeit" not in i["reward_terms"] for i in infos)
    finally:
        env.close()
        plain.close()


def test_shaped_reward_weights_are_checked():
    for bad in (-0.1, 1.5):
        with pytest.raises(ValueError, match=r"ShapedReward.violation_forfeit must lie in \[0, 1\]"):
            P.ShapedReward(violation_forfeit=bad)
    for bad in (float("nan"), "2", True, None):
        with pytest.raises(ValueError, match="ShapedReward.align_gain must be a finite number"):
            P.ShapedReward(align_gain=bad)
    with pytest.raises(ValueError, match="ShapedReward.grip_bonus must be a finite number, got 'x'"):
        P.PandaPickPlaceWallIKEnv(reward="shaped", shaped={"grip_bonus": "x"})
    assert P.ShapedReward(grip_bonus=2).grip_bonus == 2.0 and isinstance(P.ShapedReward(grip_bonus=2).grip_bonus, float)


def test_action_mapping_round_trip():
    a = P.ik_action([0.5, -0.2, 0.8], yaw=0.3, gripper_open=False)
    pose = P.tcp_pose_from_action(a)
    np.testing.assert_allclose(pose[:3], [0.5, -0.2, 0.8], atol=1e-6)
    np.testing.assert_allclose(pose[3:], [math.pi, 0.0, 0.3], atol=1e-6)
    assert a[6] < 0
    np.testing.assert_allclose(P.tcp_pose_from_action(-np.ones(7))[:3], P.IK_WORKSPACE_LOW)
    np.testing.assert_allclose(P.tcp_pose_from_action(np.ones(7))[:3], P.IK_WORKSPACE_HIGH)
    with pytest.raises(ValueError, match="outside the action range"):
        P.ik_action([2.0, 0.0, 0.8])


def test_bad_inputs_raise(ik_env):
    with pytest.raises(ValueError, match="accepted: naive, shaped"):
        P.PandaPickPlaceWallIKEnv(reward="sparse")
    with pytest.raises(ValueError, match="collision_penalty"):
        P.PandaPickPlaceWallEnv(collision_penalty=-1)
    with pytest.raises(ValueError, match="unknown IK method"):
        P.PandaPickPlaceWallIKEnv(ik_options={"method": "newton"})
    ik_env.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(7,\)"):
        ik_env.step(np.zeros(8))
    with pytest.raises(ValueError, match="finite"):
        ik_env.step(np.full(7, np.nan))


def test_render_rgb_array():
    env = P.PandaPickPlaceWallIKEnv(render_mode="rgb_array")
    try:
        env.reset(seed=0)
        img = env.render()
        assert img.shape == (240, 320, 3) and img.dtype == np.uint8 and img.std() > 0
    finally:
        env.close()


def test_joint_smoothness_measures():
    dt = 0.01
    t = np.arange(0, 1.0 + 1e-9, dt)
    line = P.JointSmoothness(dt)
    for x in t:
        line.add([0.5 * x, -0.5 * x])
    assert line.path_length == pytest.approx(math.hypot(0.5, 0.5), rel=1e-9)
    assert line.mean_sq_jerk == pytest.approx(0.0, abs=1e-6)
    # q = t^3: the third difference is exact, jerk 6 everywhere; samples folded in uneven batches
    cubic, whole = P.JointSmoothness(dt), P.JointSmoothness(dt)
    for k, x in enumerate(t):
        cubic.add([x**3])
        whole.add([x**3])
        if k % 7 == 0:
            cubic.info()  # reading in between must not change the result
    assert cubic.mean_sq_jerk == pytest.approx(36.0, rel=1e-6) and cubic.info() == whole.info()
    # dimensionless jerk: T^5 / L^2 * integral of jerk^2 = 1 / 1 * 36 * (N - 2) dt
    assert cubic.log_dimensionless_jerk == pytest.approx(math.log10(36.0 * (len(t) - 3) * dt), rel=1e-6)
    still = P.JointSmoothness(dt)
    for _ in range(10):
        still.add([0.0, 0.0])
    assert still.path_length == 0.0 and "joint_log_dimensionless_jerk" not in still.info()
    with pytest.raises(ValueError, match="dt must be > 0, got 0"):
        P.JointSmoothness(0)


def test_episode_info_for_smoothness_and_lifting(ik_env):
    obs, info = ik_env.reset(seed=5)
    assert info["joint_path_length"] == 0.0 and info["cube_lifted"] is False
    for _ in range(3):  # above the cube, down and close, lift
        obs, _, _, _, info = ik_env.step(P.scripted_ik_policy(obs))
    assert info["cube_lifted"] is True
    assert info["joint_path_length"] > 0.1 and info["joint_mean_sq_jerk"] > 0
    assert {"joint_log_dimensionless_jerk", "joint_mean_sq_jerk_20hz", "joint_log_dimensionless_jerk_20hz"} <= set(info)


def test_shaped_reward_from_a_mapping():
    env = P.PandaPickPlaceWallEnv(reward="shaped", shaped={"move_cost": 0.002})
    try:
        assert env.shaped == P.ShapedReward(move_cost=0.002)
    finally:
        env.close()
    with pytest.raises(ValueError, match="unknown ShapedReward field"):
        P.PandaPickPlaceWallEnv(reward="shaped", shaped={"move_costs": 0.002})


def _path_over_the_crest(a, b, wall_y, crest_z):
    """Shortest a -> b path through a point of the crest line (x free), by dense search: independent of the unfolding."""
    xs = np.linspace(-1.0, 2.0, 300001)
    legs = np.hypot(np.hypot(xs - a[0], wall_y - a[1]), crest_z - a[2]) + np.hypot(np.hypot(b[0] - xs, b[1] - wall_y), b[2] - crest_z)
    return float(legs.min())


def test_transport_distance_over_the_wall():
    from envs.panda.reward import WALL_CLEARANCE

    b = P.TRAY_CENTER + [0.0, 0.0, 0.025]
    wall_y, crest_z = float(P.WALL_CENTER[1]), float(P.WALL_CENTER[2] + P.WALL_SIZE[2] / 2) + WALL_CLEARANCE
    rng = np.random.default_rng(0)
    below = 0
    for _ in range(200):
        a = rng.uniform([0.3, -0.35, P.TABLE_TOP], [0.7, 0.35, P.TABLE_TOP + 0.45])
        straight = float(np.linalg.norm(a - b))
        assert P.transport_distance(a) == pytest.approx(straight, abs=1e-12)  # the default reading: the straight line
        over = P.transport_distance(a, "over_wall")
        z_at_wall = a[2] + (b[2] - a[2]) * (wall_y - a[1]) / (b[1] - a[1])
        if a[1] < wall_y and z_at_wall < crest_z:  # the straight line would pass under the crest
            below += 1
            assert over == pytest.approx(_path_over_the_crest(a, b, wall_y, crest_z), abs=1e-6)
            assert over > straight
        else:
            assert over == P.transport_distance(a)
    assert 50 < below < 200  # both cases were drawn
    # continuous where the straight line grazes the crest: approach that point from below and above
    a0 = np.array([0.45, -0.2, 0.0])
    a0[2] = b[2] + (crest_z - b[2]) * (b[1] - a0[1]) / (b[1] - wall_y)  # the straight line a0 -> b touches the crest
    for eps in (1e-4, -1e-4):
        a = a0 + [0.0, 0.0, eps]
        assert P.transport_distance(a, "over_wall") == pytest.approx(float(np.linalg.norm(a - b)), abs=1e-3)
    with pytest.raises(ValueError, match="transport path must be one of 'straight', 'over_wall', got 'around'"):
        P.transport_distance(a0, "around")
    with pytest.raises(ValueError, match="ShapedReward.transport_path must be one of 'straight', 'over_wall', got 'up'"):
        P.ShapedReward(transport_path="up")


def test_over_wall_transport_pays_for_lifting_the_cube_first():
    """The scripted solution lifts the cube straight up before it crosses the wall: the straight-line reading charges
    that move (the distance to the tray grows), the over-the-wall reading pays for every move of the carry."""
    transport = {}
    for path in ("straight", "over_wall"):
        env = P.PandaPickPlaceWallIKEnv(reward="shaped", start_region=0.0, shaped={"transport_path": path})
        try:
            _, rewards, infos, terminated, _ = _scripted_episode(env, 0)
        finally:
            env.close()
        assert terminated and infos[-1]["is_success"]
        transport[path] = [i["reward_terms"]["transport"] for i in infos]
        carried = [t for t in transport[path] if t != 0.0]
        assert len(carried) >= 3
    assert min(transport["straight"]) < -0.1  # the lift: the straight line to the tray runs through the wall
    assert min(t for t in transport["over_wall"]) >= 0.0 and max(transport["over_wall"]) > 0.5
    # both readings pay the same in total for the same carry from the same start (the potentials' difference at the
    # start and end: 0 at the end, inside the tray; at the start the over-the-wall distance is the longer one)
    d0 = P.transport_distance(np.array([0.5, -0.225, P.TABLE_TOP + 0.025]), "over_wall")
    s0 = P.transport_distance(np.array([0.5, -0.225, P.TABLE_TOP + 0.025]))
    assert sum(transport["over_wall"]) - sum(transport["straight"]) == pytest.approx(4.0 * (d0 - s0), abs=0.02)
