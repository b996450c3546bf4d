"""Issue 37's options for the pick-and-place task: the continuous observation (H1), the staged reward and
the return order of hand-written policies (H3), per-dimension exploration (H2) and the grasped start (H4)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from envs.panda import kinematics as K
from envs.panda.handwritten import CRASHES, ORDER, POLICIES, handwritten_action, run_episode
from envs.panda.observation import RELATIVE_SIZE, TRAY_PLACE, relative_observation
from envs.panda.pick_place import PandaPickPlaceWallEnv, PandaPickPlaceWallIKEnv, StagedReward, scripted_ik_policy
from envs.panda.reward import transport_distance
from harness.algorithms import build_kwargs, check_hyperparams
from harness.errors import ConfigError

# ppo_ik_t25's shaped-reward weights as the claim arms run them are read from the chapter config (not copied)
START_SEEDS = (0, 3)  # a fixed start and one random start


def _scripted_episode(env, seed):
    """Observations (reset first) and grasp flags along the scripted solution's episode."""
    obs, _ = env.reset(seed=seed)
    observations, flags = [obs], [env.grasp_flag()]
    while True:
        obs, _, terminated, truncated, info = env.step(scripted_ik_policy(env.euler_observation()))
        observations.append(obs)
        flags.append(env.grasp_flag())
        if terminated or truncated:
            return np.array(observations), flags, info


# ---------------------------------------------------------------- H1: the observation
@pytest.mark.parametrize("start_region,seed", [(0.0, 0), (1.0, 3), (1.0, 7)])
def test_relative_observation_has_no_branch_cut_along_the_scripted_solution(start_region, seed):
    env = PandaPickPlaceWallIKEnv(reward="shaped", observation="relative", start_region=start_region)
    obs, _, info = _scripted_episode(env, seed)
    env.close()
    assert info["termination"] == "success"
    assert obs.shape[1] == RELATIVE_SIZE
    jumps = np.abs(np.diff(obs, axis=0))
    assert jumps.max() < math.pi, f"entry {np.unravel_index(jumps.argmax(), jumps.shape)[1]} jumps by {jumps.max():.3f}"
    # the default observation, on the same episode, does jump by 2 pi (its TCP roll at the top-down grasp)
    env = PandaPickPlaceWallIKEnv(reward="shaped", start_region=start_region)
    euler, _, _ = _scripted_episode(env, seed)
    env.close()
    assert np.abs(np.diff(euler, axis=0)).max() > 1.9 * math.pi


def _pose(rpy, xyz=(0.5, -0.2, 0.7)):
    return K.pose_matrix(np.concatenate([xyz, rpy]))


@pytest.mark.parametrize("rpy", [(math.pi, 0.0, 0.0), (math.pi, 0.0, 0.7), (-math.pi + 1e-4, 0.2, -2.0)])
def test_a_small_change_of_the_tcp_pose_changes_the_relative_observation_a_little(rpy):
    state = dict(q=np.zeros(7), dq=np.zeros(7), width=0.04, cube_pos=np.array([0.5, -0.22, 0.65]),
                 cube_rotation=np.eye(3), grasp=False, moves_share=0.25)
    base = relative_observation(tcp=_pose(rpy), **state)
    rng = np.random.default_rng(0)
    for _ in range(20):
        d = rng.standard_normal(6)
        d *= 1e-3 / np.abs(d).max()  # every angle and position changes by at most 1e-3 (rad, m)
        moved = relative_observation(tcp=_pose(np.asarray(rpy) + d[3:], np.array([0.5, -0.2, 0.7]) + d[:3]), **state)
        assert np.abs(moved - base).max() < 1e-2
    # the Euler angles of the same pose jump: roll = pi + 1e-3 reads as -pi + 1e-3
    tilted = K.pose_vector(_pose((math.pi + 1e-3, 0.0, 0.0)))
    assert abs(tilted[3] - K.pose_vector(_pose((math.pi - 1e-3, 0.0, 0.0)))[3]) > 6.0


def test_relative_observation_layout_against_the_state():
    tcp = _pose((math.pi, 0.0, 0.3))
    cube, rot = np.array([0.45, -0.2, 0.65]), K.pose_matrix([0, 0, 0, 0, 0, 0.4])[:3, :3]
    obs = relative_observation(np.arange(7.0), -np.arange(7.0), 0.03, tcp, cube, rot, True, 0.5)
    assert obs.shape == (RELATIVE_SIZE,)
    np.testing.assert_allclose(obs[15:18], tcp[:3, 3])
    np.testing.assert_allclose(obs[18:24], np.concatenate([tcp[:3, 0], tcp[:3, 1]]))
    np.testing.assert_allclose(obs[27:33], [math.cos(0.4), math.sin(0.4), 0, -math.sin(0.4), math.cos(0.4), 0], atol=1e-12)
    np.testing.assert_allclose(obs[33:36], cube - tcp[:3, 3])
    np.testing.assert_allclose(obs[36:39], TRAY_PLACE - cube)
    assert obs[39] == 1.0 and obs[40] == 0.5


def test_grasp_flag_is_one_while_held_and_zero_on_the_table():
    env = PandaPickPlaceWallIKEnv(reward="shaped", observation="relative", start_region=0.0)
    obs, flags, info = _scripted_episode(env, 0)
    env.close()
    # reset, above the cube, closed on it, lifted, over the wall, above the tray, released in the tray
    assert flags[:7] == [False, False, True, True, True, True, False]
    np.testing.assert_array_equal(obs[:7, 39], [0, 0, 1, 1, 1, 1, 0])
    assert info["termination"] == "success"


@pytest.mark.parametrize("cls", [PandaPickPlaceWallEnv, PandaPickPlaceWallIKEnv])
def test_both_envs_offer_the_relative_observation_and_keep_the_default(cls):
    env = cls(reward="shaped", observation="relative")
    obs, _ = env.reset(seed=1)
    assert env.observation_space.shape == (RELATIVE_SIZE,) and env.observation_space.contains(obs)
    assert obs[39] == 0.0 and obs[40] == 0.0
    obs, *_ = env.step(env.action_space.sample() * 0)
    assert env.observation_space.contains(obs) and obs[40] == pytest.approx(1 / env.max_moves)
    env.close()
    default = cls(reward="shaped")
    obs, _ = default.reset(seed=1)
    np.testing.assert_array_equal(obs, default.euler_observation())
    assert obs.shape == (31,)
    default.close()
    with pytest.raises(ValueError, match="unknown observation 'polar'"):
        cls(observation="polar")


# ---------------------------------------------------------------- H3: the staged reward and the return order
def _returns(env, seed) -> dict[str, dict]:
    return {name: run_episode(env, name, seed) for name in POLICIES}


@pytest.mark.parametrize("seed,start_region", [(0, 0.0), (3, 1.0)])
def test_staged_reward_ranks_the_hand_written_policies_in_the_task_order(seed, start_region):
    env = PandaPickPlaceWallIKEnv(reward="staged", start_region=start_region)
    out = _returns(env, seed)
    env.close()
    assert out["success"]["termination"] == "success"
    for name in CRASHES:
        assert out[name]["termination"] == "collision", name
    for name in ORDER[1:]:
        assert out[name]["termination"] == "move_limit", name
    stops = [out[name]["return"] for name in ORDER]
    assert all(a > b for a, b in zip(stops, stops[1:])), dict(zip(ORDER, stops))
    assert max(out[name]["return"] for name in CRASHES) < stops[-1]


def test_staged_reward_telescopes_to_the_end_stage_minus_the_start_stage():
    w = StagedReward()
    env = PandaPickPlaceWallIKEnv(reward="staged", start_region=0.0)
    obs, _ = env.reset(seed=0)
    # the start's potential from the state, independently: TCP-to-cube distance of the reset pose
    tcp = K.pose_vector(env._tcp_pose(np.asarray(obs[:7], dtype=float)))[:3]
    d0 = float(np.linalg.norm(tcp - obs[21:24]))
    stage, costs, last = 0.0, 0.0, None
    while True:
        obs, r, terminated, truncated, info = env.step(scripted_ik_policy(env.euler_observation()))
        t = info["reward_terms"]
        assert r == pytest.approx(sum(t.values()))
        stage += t["stage"]
        costs += t["move_cost"] + t["effort"]
        last = info
        if terminated or truncated:
            break
    env.close()
    assert last["termination"] == "success"
    assert stage == pytest.approx(w.success - w.reach * (1 - math.tanh(w.reach_scale * d0)), abs=1e-3)
    assert costs < 0


def test_staged_held_potential_rises_with_transport_over_the_wall():
    w = StagedReward()
    start = transport_distance([0.5, -0.225, 0.65], "over_wall")
    lifted = transport_distance([0.5, -0.225, 0.95], "over_wall")
    assert w.potential("held", transport=start, transport_start=start) == w.lift
    assert w.lift < w.potential("held", transport=lifted, transport_start=start) < w.carry
    assert w.potential("held", transport=0.0, transport_start=start) == w.carry
    assert w.potential("violation") == 0.0 and w.potential("success") == w.success


@pytest.mark.parametrize("bad,match", [
    ({"grip": 0.5}, "must rise with the stage"),
    ({"carry": 20.0}, "must rise with the stage"),
    ({"collision_late": 0.5}, "exceed 8 moves' cost"),
    ({"move_cost": -1.0}, "finite number >= 0"),
    ({"reach": float("nan")}, "finite number >= 0"),
])
def test_staged_reward_rejects_bad_weights(bad, match):
    with pytest.raises(ValueError, match=match):
        StagedReward(**bad)
    with pytest.raises(ValueError, match="unknown StagedReward field"):
        PandaPickPlaceWallIKEnv(reward="staged", staged={"bonus": 1.0})


def test_hand_written_policy_rejects_unknown_names():
    with pytest.raises(ValueError, match="unknown hand-written policy 'dance'"):
        handwritten_action("dance", np.zeros(31))


def test_reward_order_task_logs_one_row_a_policy_and_reward_and_the_section_reads_it(tmp_path):
    from harness.config import jobs_for
    from harness.records import Record, read_csv, read_json
    from harness.report import ReportContext
    from harness.runner import run_job
    from reproductions.ch4 import why_no_learning

    cfg, jobs = jobs_for("ch4/reward_order", "smoke")
    assert {j.env for j in jobs} == {"PandaPickPlaceWallIK-shaped-fixed-overwall-v0", "PandaPickPlaceWallIK-staged-fixed-v0"}
    for job in jobs:
        run_job(job, tmp_path)
        rec = Record(job.record_dir(tmp_path))
        rows = read_csv(rec.curve_path)
        assert [r["policy"] for r in rows] == list(POLICIES)
        metrics = read_json(rec.summary_path)["metrics"]
        assert metrics["policies"] == len(POLICIES)
        staged = job.config["dataset"]["reward"] == "staged"
        assert metrics["strict_order"] == staged  # the staged reward keeps the order, the claim arms' reward breaks it
    md = why_no_learning.section(ReportContext("ch4", "smoke", tmp_path, cfg, {}, tmp_path))
    assert "## Why no agent learns the task" in md
    assert "under the staged reward it holds on every start: **confirmed**" in md
    # eight training arms, the scripted-noise half of H2, H6 and its fix, H8, H9 and H10
    assert md.count("**not run yet**") == 14
    assert "`crash_tray_rim`" in md and "the order breaks" in md
    # the probes' entries follow the recorded ones, in their order, each with its outcome
    names = ["**H10, a release cliff.**", "**H11, the open command out of reach.**", "**H12, a wedged cube.**",
             "**H13, a drop every twenty moves.**", "**H14, out of moves.**", "**H15, the crest as a trap.**",
             "**H4 (c), grasped starts from the plateau.**", "**H16, the trust region.**",
             "**H17, too large or too noisy a step.**"]
    at = [md.index(n) for n in names]
    assert at == sorted(at)
    for n, nxt in zip(names[2:], names[3:] + ["### "]):
        body = md[md.index(n):md.index(nxt, md.index(n))]
        assert "Outcome" in body or "Read as" in body, n


# ---------------------------------------------------------------- H2: exploration per action dimension
def test_ppo_log_std_init_per_dimension_round_trips(tmp_path):
    from stable_baselines3 import PPO

    values = [-2.3, -2.3, -2.3, -1.0, -1.0, -1.0, -0.5]
    hp = {"n_steps": 8, "batch_size": 8, "policy_kwargs": {"log_std_init": values}}
    check_hyperparams("ppo", hp, where="test")
    env = PandaPickPlaceWallIKEnv(reward="shaped")
    model = PPO("MlpPolicy", env, seed=0, device="cpu", **build_kwargs(hp, 7))
    np.testing.assert_allclose(model.policy.log_std.detach().numpy(), values, rtol=1e-6)
    model.save(tmp_path / "m.zip")
    loaded = PPO.load(tmp_path / "m.zip", device="cpu")
    np.testing.assert_allclose(loaded.policy.log_std.detach().numpy(), values, rtol=1e-6)
    # a scalar keeps SB3's behaviour: every dimension alike
    scalar = PPO("MlpPolicy", env, seed=0, device="cpu", **build_kwargs({"policy_kwargs": {"log_std_init": -1.0}}, 7))
    np.testing.assert_allclose(scalar.policy.log_std.detach().numpy(), [-1.0] * 7)
    env.close()


def test_td3_action_noise_per_dimension():
    sigma = [0.05, 0.05, 0.05, 0.2, 0.2, 0.2, 0.3]
    kw = build_kwargs({"action_noise": {"type": "normal", "sigma": sigma}}, 7)
    np.testing.assert_allclose(kw["action_noise"]._sigma, sigma)
    draws = np.array([kw["action_noise"]() for _ in range(4000)])
    np.testing.assert_allclose(draws.std(axis=0), sigma, rtol=0.1)
    np.testing.assert_allclose(build_kwargs({"action_noise": {"type": "normal", "sigma": 0.1}}, 3)["action_noise"]._sigma, [0.1] * 3)


@pytest.mark.parametrize("hp,match", [
    ({"action_noise": {"type": "normal", "sigma": [0.1, -0.1]}}, "sigma must be a number > 0 or a list"),
    ({"action_noise": {"type": "normal", "sigma": []}}, "sigma must be a number > 0 or a list"),
    ({"policy_kwargs": {"log_std_init": ["a"]}}, "log_std_init must be a number or a list"),
])
def test_per_dimension_values_are_checked_when_the_config_loads(hp, match):
    algo = "td3" if "action_noise" in hp else "ppo"
    with pytest.raises(ConfigError, match=match):
        check_hyperparams(algo, hp, where="test")


def test_per_dimension_list_of_the_wrong_length_names_both_lengths():
    with pytest.raises(ConfigError, match="has 2 values .* 7 dimensions"):
        build_kwargs({"policy_kwargs": {"log_std_init": [-1.0, -2.0]}}, 7)
    with pytest.raises(ConfigError, match="has 3 values .* 7 dimensions"):
        build_kwargs({"action_noise": {"type": "normal", "sigma": [0.1, 0.1, 0.1]}}, 7)


# ---------------------------------------------------------------- H4: resets from a grasped state
def test_grasped_start_begins_with_the_cube_held_after_three_moves():
    env = PandaPickPlaceWallIKEnv(reward="shaped", grasped_start=1.0, observation="relative", start_region=0.0)
    obs, info = env.reset(seed=0)
    assert info["grasped_start"] and info["moves"] == 3 and env._cube_held()
    assert obs[39] == 1.0 and obs[40] == pytest.approx(3 / 8)
    # the rest of the scripted solution finishes the task from there
    while True:
        obs, _, terminated, truncated, info = env.step(scripted_ik_policy(env.euler_observation()))
        if terminated or truncated:
            break
    assert info["termination"] == "success" and info["moves"] == 6
    env.close()


def test_grasped_start_zero_keeps_the_task_start_and_its_random_stream():
    a = PandaPickPlaceWallIKEnv(reward="shaped", grasped_start=0.0)
    b = PandaPickPlaceWallIKEnv(reward="shaped")
    for seed in (0, 1):
        np.testing.assert_array_equal(a.reset(seed=seed)[0], b.reset(seed=seed)[0])
    a.close()
    b.close()
    half = PandaPickPlaceWallIKEnv(reward="shaped", grasped_start=0.5)
    half.reset(seed=0)
    starts = [half.reset()[1].get("grasped_start", False) for _ in range(12)]
    half.close()
    assert 0 < sum(starts) < 12
    with pytest.raises(ValueError, match="grasped_start must be a share in"):
        PandaPickPlaceWallIKEnv(grasped_start=1.5)


def test_eval_env_kwargs_reach_only_the_evaluation_envs():
    from harness.config import jobs_for
    from harness.rl import eval_env_kwargs

    _, jobs = jobs_for("ch4/why_grasped_start", "smoke")
    cfg = jobs[0].config
    assert cfg["env_kwargs"]["grasped_start"] > 0
    assert eval_env_kwargs(cfg)["grasped_start"] == 0.0
    assert {k: v for k, v in eval_env_kwargs(cfg).items() if k != "grasped_start"} == \
        {k: v for k, v in cfg["env_kwargs"].items() if k != "grasped_start"}
    # a job without the key evaluates on its training env's kwargs
    _, plain = jobs_for("ch4/ppo_ik", "smoke")
    assert "eval_env_kwargs" not in plain[0].config
    assert eval_env_kwargs(plain[0].config) == plain[0].config["env_kwargs"]


# ---------------------------------------------------------------- the report section's rules
def _arm_curve(successes: list[list[float]], lifts: list[list[float]]) -> pd.DataFrame:
    rows = []
    for seed, (ss, ls) in enumerate(zip(successes, lifts)):
        for i, (s, lift) in enumerate(zip(ss, ls)):
            rows.append({"seed": 200 + seed, "step": 512 * (i + 1), "eval_is_success": s, "eval_cube_lifted": lift,
                         "eval_return_mean": 10 * s + lift})
    return pd.DataFrame(rows)


def test_training_arm_rule():
    from reproductions.ch4.why_no_learning import arm_stats, training_outcome

    learns = arm_stats(_arm_curve([[0, 0, 1, 0], [0, 0.5, 0, 0], [0, 0, 0, 0]], [[1] * 4] * 3))
    assert learns["reached"] == 2 and learns["runs"] == 3
    assert training_outcome(learns, base_lift=1.0) == "**learns the task**"
    lifts = arm_stats(_arm_curve([[0, 0, 1, 0], [0] * 4, [0] * 4], [[0, 1, 1, 1], [0, 0, 0, 1], [0, 0, 0, 0]]))
    assert lifts["lift_last"] == pytest.approx((1 + 1 / 3 + 0) / 3)
    assert training_outcome(lifts, base_lift=0.2) == "**lifts more, does not learn**"
    assert training_outcome(lifts, base_lift=0.5) == "**not shown at this budget**"
    two = arm_stats(_arm_curve([[1, 1], [1, 1]], [[1, 1], [1, 1]]))
    assert training_outcome(two, base_lift=0.0).startswith("**not resolved**")
    assert training_outcome(None, base_lift=0.0).startswith("**not run yet**")
    # a budget keeps only the evaluations at or before it
    early = arm_stats(_arm_curve([[0, 0, 1, 1]] * 3, [[0, 0, 1, 1]] * 3), budget=1024)
    assert early["reached"] == 0 and early["moves"] == 1024
    from reproductions.ch4.why_no_learning import first_lift_moves

    assert first_lift_moves(_arm_curve([[0] * 4] * 3, [[0, 0, 1, 1], [0, 0, 0, 0], [0, 1, 0, 0]])) == [1024, 1536]
    assert first_lift_moves(pd.DataFrame()) == []


def test_late_slope_rule_against_scipy_linregress():
    from scipy import stats

    from reproductions.ch4.why_no_learning import FLAT_SLOPE, SLOPE_PER, late_slopes, rising_outcome

    rng = np.random.default_rng(0)
    steps = np.arange(1, 17) * 3072
    rows, want = [], []
    for seed in range(5):
        ret = 2.0 + 3e-4 * steps + rng.normal(0, 0.5, steps.size)
        rows += [{"seed": seed, "step": int(s), "eval_return_mean": float(r)} for s, r in zip(steps, ret)]
        want.append(stats.linregress(steps[8:], ret[8:]).slope * SLOPE_PER)  # the second half, 8 of 16
    got = late_slopes(pd.DataFrame(rows))
    assert got == pytest.approx(want)
    assert rising_outcome(got).startswith("**still rising**")  # 3 per 10k moves, clearly above 0
    assert rising_outcome([0.1, -0.2, 0.05, 0.0, -0.1]).startswith("**flat or falling**")
    assert rising_outcome([FLAT_SLOPE * 3, -FLAT_SLOPE, FLAT_SLOPE, 0.0, 2.0]).startswith("**not resolved** (mean")
    assert rising_outcome([1.0, 2.0]).startswith("**not resolved** (2 of")
    assert "none: identical runs" in rising_outcome([0.5] * 5)


def test_landscape_rule_pairs_episodes_across_blends():
    from reproductions.ch4.why_no_learning import LANDSCAPE_NOISE, landscape_outcome

    rng = np.random.default_rng(1)
    base = rng.normal(-1.0, 2.0, 30)  # episodes differ a lot; the pairing takes that out

    def cur(step_effect):
        rows = []
        for b, shift in ((0.0, 0.0), (0.25, step_effect), (1.0, 5.0)):
            rows += [{"algorithm": LANDSCAPE_NOISE, "env": "staged", "blend": b, "episode": k,
                      "return": base[k] + shift + rng.normal(0, 0.1)} for k in range(30)]
        rows += [{"algorithm": "other", "env": "staged", "blend": 0.25, "episode": k, "return": 99.0} for k in range(30)]
        return pd.DataFrame(rows)

    assert landscape_outcome(cur(-0.5), "staged").startswith("**confirmed** (return at blend 0.25 − blend 0 -0.5")
    assert landscape_outcome(cur(+0.5), "staged").startswith("**ruled out**")
    assert landscape_outcome(cur(0.0), "staged").startswith("**not resolved**")
    assert landscape_outcome(pd.DataFrame(), None).startswith("**not run yet**")


def test_normalize_rule_is_welch_on_the_last_returns():
    from scipy import stats

    from reproductions.ch4.why_no_learning import last_returns, normalize_outcome

    cur = _arm_curve([[0] * 4] * 3, [[0] * 4] * 3)  # returns 10 * success + lift per evaluation, steps 512..2048
    cur["eval_return_mean"] = [float(v) for v in range(len(cur))]
    per_seed = last_returns(cur, budget=1536)  # the last 3 evaluations at or before 1536 moves: 512, 1024, 1536
    want = [float(pd.to_numeric(r[pd.to_numeric(r["step"]) <= 1536]["eval_return_mean"]).tail(3).mean())
            for _, r in cur.groupby("seed")]
    assert per_seed == pytest.approx(want)
    raw, normed = [-0.55, -0.60, -0.58], [-0.74, -0.72, -0.80]
    out = normalize_outcome(raw, normed, 16384)
    ci = stats.ttest_ind(raw, normed, equal_var=False).confidence_interval(0.95)
    assert out.startswith("**confirmed**") and f"[{ci.low:+.2f}, {ci.high:+.2f}]" in out
    assert normalize_outcome(normed, raw, 16384).startswith("**ruled out**")
    assert normalize_outcome([-0.6, -0.8, -0.7], [-0.7, -0.6, -0.8], 16384).startswith("**not resolved** (return")
    assert normalize_outcome(raw[:2], normed, 16384).startswith("**not resolved** (2 and 3 of")


def test_noise_dims_rule():
    from reproductions.ch4.why_no_learning import NOISE_LEVEL, noise_dims_outcome

    def rows(env, pos, ori, grip):
        return [{"env": env, "noise": NOISE_LEVEL, "group": g, "success_rate": r}
                for g, r in (("position", pos), ("orientation", ori), ("gripper", grip))]

    narrow = pd.DataFrame(rows("a", 0.1, 0.9, 1.0) + rows("b", 0.0, 0.5, 0.8))
    assert noise_dims_outcome(narrow, {})[0] == "**confirmed**"
    wide = pd.DataFrame(rows("a", 0.1, 0.9, 1.0) + rows("b", 0.3, 0.5, 0.8))
    assert noise_dims_outcome(wide, {})[0] == "**ruled out**"
    assert noise_dims_outcome(pd.DataFrame(rows("a", 0.1, 0.9, 1.0)), {})[0].startswith("**not resolved**")


def test_figures_follow_the_staged_reading_where_its_claim_arms_have_records(tmp_path, monkeypatch):
    import copy
    import json
    import shutil

    from harness.config import load_chapter
    from harness.report import ReportContext
    from reproductions.ch4 import common
    from tests.conftest import ROOT

    cfg = copy.deepcopy(load_chapter("ch4"))
    ctx = ReportContext("ch4", "medium", tmp_path, cfg, {}, tmp_path / "out")
    assert common.reading(ctx) == "shaped" and common.figure_pairs(ctx) == common.FIGURE_PAIRS
    def stage(first: str, staged: str) -> None:  # a copy of a first-reading record as a staged arm's record
        src = next(d for d in sorted((ROOT / "results" / "medium" / "ch4" / first).iterdir()) if (d / "summary.json").exists())
        dst = tmp_path / "medium" / "ch4" / staged / src.name
        shutil.copytree(src, dst, ignore=shutil.ignore_patterns("*.zip", "*.pkl", "checkpoint"))
        for name in ("job.json", "summary.json"):
            (dst / name).write_text(json.dumps({**json.loads((dst / name).read_text()), "experiment": staged}))

    stage("ppo_ik", "ppo_ik_staged")
    assert common.reading(ctx) == "shaped"  # a record whose config the profile does not define is not a reading
    # the harness reads only the current jobs' folders of the chapter's real config: let it read every folder
    monkeypatch.setattr("harness.aggregate.current_job_folders", lambda profile, chapter: None)
    assert common.reading(ctx) == "shaped"  # one staged arm of four: the first reading's figures stay
    for (first_j, first_i), (staged_j, staged_i) in zip(common.FIGURE_PAIRS.values(), common.STAGED_PAIRS.values()):
        for first, staged in ((first_j, staged_j), (first_i, staged_i)):
            if staged != "ppo_ik_staged":
                stage(first, staged)
    assert common.reading(ctx) == "staged"
    assert common.figure_pairs(ctx) == common.STAGED_PAIRS and common.reward_pair(ctx) == ("reward_naive", "ppo_ik_staged")


def test_claim_arm_target_counts_seeds_that_reach_the_success_rate():
    from reproductions.ch4.why_no_learning import target_outcome

    assert target_outcome(3, 4, 5).startswith("**met**")
    assert target_outcome(0, 4, 5).startswith("**not met**")  # one run to go cannot make 3
    assert target_outcome(1, 3, 5).startswith("**open**") and "2 of 5 still to run" in target_outcome(1, 3, 5)
    assert target_outcome(2, 5, 5).startswith("**not met**")


def test_trust_region_rule_counts_seeds_and_waits_for_every_seed():
    import pandas as pd

    from reproductions.ch4.why_no_learning import trust_region_outcome

    def curves(best: list[float]) -> pd.DataFrame:  # one run per seed, two evaluations, the second at `best`
        rows = [{"seed": s, "step": st, "eval_is_success": b if st == 2 else 0.0, "eval_cube_lifted": 1.0,
                 "eval_return_mean": 3.0} for s, b in enumerate(best) for st in (1, 2)]
        return pd.DataFrame(rows)

    assert trust_region_outcome(curves([0.6, 0.5]), 3).startswith("**supported**")  # 2 of 3 already
    assert trust_region_outcome(curves([0.0, 0.0, 0.0]), 3).startswith("**not supported**")
    assert trust_region_outcome(curves([0.1, 0.0, 0.9]), 3).startswith("**not resolved**")  # one seed, or a success < 0.5
    assert trust_region_outcome(curves([0.0, 0.0]), 3).startswith("**open**, 2 of 3")  # the third could still succeed
    assert trust_region_outcome(pd.DataFrame(), 3).startswith("**not run yet**")
    assert trust_region_outcome(curves([1.0]), 1).startswith("not judged")


def test_claim_arm_table_lists_every_staged_arm_with_its_runs_so_far(tmp_path, monkeypatch):
    import copy
    import json
    import shutil

    from harness.config import load_chapter
    from harness.report import ReportContext
    from reproductions.ch4 import common
    from reproductions.ch4.why_no_learning import claim_arm_lines
    from tests.conftest import ROOT

    cfg = copy.deepcopy(load_chapter("ch4"))
    ctx = ReportContext("ch4", "medium", tmp_path, cfg, {}, tmp_path / "out")
    text = "\n".join(claim_arm_lines(ctx))
    for exp in (e for pair in common.STAGED_PAIRS.values() for e in pair):
        assert f"`{exp}` | 0 of {common.defined_runs(ctx, exp)} |" in text, exp
    assert ("reaches 0.5 in some evaluation in at least 3 of its 5 seeds: **open**: 0 of 0 complete seeds so far, "
            "5 of 5 still to run") in text
    # a complete record of the PPO-IK arm (a copy of a first claim arm's run, which never succeeds)
    src = next(d for d in sorted((ROOT / "results" / "medium" / "ch4" / "ppo_ik").iterdir()) if (d / "summary.json").exists())
    dst = tmp_path / "medium" / "ch4" / "ppo_ik_staged" / src.name
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("*.zip", "*.pkl", "checkpoint"))
    for name in ("job.json", "summary.json"):
        (dst / name).write_text(json.dumps({**json.loads((dst / name).read_text()), "experiment": "ppo_ik_staged"}))
    monkeypatch.setattr("harness.aggregate.current_job_folders", lambda profile, chapter: None)
    text = "\n".join(claim_arm_lines(ctx))
    assert "`ppo_ik_staged` | 1 of 5 | 49,152 | 0 of 1 |" in text
    assert "**open**: 0 of 1 complete seeds so far, 4 of 5 still to run" in text
    ctx_smoke = ReportContext("ch4", "smoke", tmp_path, cfg, {}, tmp_path / "out")
    smoke = "\n".join(claim_arm_lines(ctx_smoke))  # smoke defines them too, with one seed each
    assert "### The claim arms on this reading" in smoke and "not judged on this profile's 1 seed(s)" in smoke


def _grasp_rows(key: str, cases: dict) -> pd.DataFrame:
    """Episodes of a grasp task: per case (key value, angle or height) a list of (gripped, held) pairs."""
    col = "tilt_deg" if key == "axis" else "dz_cm"
    return pd.DataFrame([{key: k, col: v, "episode": i, "gripped": str(g), "held": str(h)}
                         for (k, v), eps in cases.items() for i, (g, h) in enumerate(eps)])


def test_tilt_and_false_grip_rules():
    from reproductions.ch4.why_no_learning import descent_outcome, tilt_outcome

    ok, fails = [(True, True)] * 5, [(True, False)] * 5
    assert tilt_outcome(_grasp_rows("axis", {("roll", 0.0): ok, ("roll", 10.0): ok}))[0] == "**ruled out**"
    assert tilt_outcome(_grasp_rows("axis", {("roll", 0.0): ok, ("roll", 10.0): fails}))[0] == "**confirmed**"
    assert tilt_outcome(_grasp_rows("axis", {("roll", 0.0): fails, ("roll", 10.0): fails}))[0] == "**not resolved**"
    assert tilt_outcome(pd.DataFrame())[0] == "**not run yet**"
    confirmed, lines = descent_outcome(_grasp_rows("closed_descent", {(True, 0.0): fails, (True, 1.5): fails,
                                                                      (False, 0.0): ok, (False, 1.5): ok}))
    assert confirmed == "**confirmed**" and "| closed descent, held after the lift | 0 % | 0 % |" in "\n".join(lines)
    never = [(False, False)] * 5
    assert descent_outcome(_grasp_rows("closed_descent", {(True, 0.0): never, (False, 0.0): ok}))[0] == "**ruled out**"
    assert descent_outcome(_grasp_rows("closed_descent", {(True, 0.0): fails, (False, 0.0): fails}))[0] == "**not resolved**"


@pytest.mark.parametrize("grip_check, false_grip", [("touch", True), ("between", False)])
def test_closed_fingers_on_the_cubes_top_are_a_grip_only_under_the_touch_check(grip_check, false_grip):
    """H9: the gripper closed above the cube and lowered onto it presses both fingers onto its top; the "touch"
    check (the first records') calls that a grip, "between" does not; a grasp across two faces is a grip under
    both, and the relative observation's grasp flag follows the check."""
    from envs.panda.scene import ik_action
    from envs.panda.scripted import scripted_waypoints

    env = PandaPickPlaceWallIKEnv(reward="staged", observation="relative", start_region=0.0, grip_check=grip_check)
    try:
        for closed in (True, False):
            env.reset(seed=0)
            (above, yaw0, _), (grasp, yaw, _) = scripted_waypoints(env.euler_observation())[:2]
            env.step(ik_action(above, yaw=yaw0, gripper_open=not closed))
            obs, reward, *_ = env.step(ik_action(grasp + np.array([0.0, 0.0, 0.015]), yaw=yaw, gripper_open=False))
            assert all(env._fingers_touch_cube())  # both fingers touch the cube in either case
            gripped = env._stage(False, False, env._cube_held()) == "grip"
            expected = false_grip if closed else True
            assert gripped == expected and env.grasp_flag() == expected and obs[39] == float(expected), (closed, gripped)
    finally:
        env.close()


def test_grip_check_is_validated_and_defaults_to_touch():
    assert PandaPickPlaceWallIKEnv().grip_check == "touch" and PandaPickPlaceWallEnv().grip_check == "touch"
    with pytest.raises(ValueError, match="'tight'; accepted: touch, between"):
        PandaPickPlaceWallIKEnv(grip_check="tight")


def test_false_grip_text_reads_the_plateau_and_the_first_lift():
    from reproductions.ch4.why_no_learning import false_grip_text

    cur = pd.DataFrame({"seed": 0, "step": [1000, 2000, 3000, 4000, 5000],
                        "eval_return_mean": [-0.5, 1.0, 1.0, 2.2, 3.1], "eval_cube_lifted": [0, 0, 0, 1, 1],
                        "eval_is_success": 0.0})
    text = false_grip_text(cur)
    assert "from 2,000 moves" in text and "first lift at 4,000 moves" in text and "lift rate 67 %" in text
    assert false_grip_text(pd.DataFrame()) == "not run yet"


# ---------------------------------------------------------------- H10: the release
def _release_to_touching(env, seed=0):
    """The scripted carry to above the tray, then a release with the gripper pitched 15 degrees from 8 cm above the
    scripted release position; returns the release move's reward and termination."""
    from envs.panda.scene import ik_action
    from envs.panda.scripted import scripted_waypoints

    env.reset(seed=seed)
    for k in range(5):
        xyz, yaw, open_ = scripted_waypoints(env.euler_observation())[k]
        env.step(ik_action(xyz, yaw=yaw, gripper_open=open_))
    assert env._cube_held()
    release, yaw, _ = scripted_waypoints(env.euler_observation())[5]
    _, reward, _, _, info = env.step(ik_action(release + np.array([0.0, 0.0, 0.08]), yaw=yaw, gripper_open=True,
                                               pitch=math.radians(15.0)))
    return reward, info["termination"]


@pytest.mark.parametrize("place", [None, 8.5])
def test_a_release_in_the_tray_short_of_success_is_the_placed_stage_only_where_it_is_set(place):
    """H10: the cube released inside the tray but not yet at rest and untouched is the reach stage without a placed
    stage (the release takes the carry stage's value back) and the placed stage with one (the release pays)."""
    kwargs = {"reward": "staged", "observation": "relative", "start_region": 0.0, "grip_check": "between"}
    env = PandaPickPlaceWallIKEnv(**kwargs, **({"staged": {"place": place}} if place else {}))
    try:
        reward, termination = _release_to_touching(env)
        assert termination is None and env._cube_inside_tray() and not env._cube_in_tray()
        stage = env._stage(False, False, env._cube_held())
        assert stage == ("placed" if place else "reach")
        assert reward < -3.0 if place is None else reward > 0.0
        # the potential after the release: the placed stage's value, else the reach stage's (at most its weight)
        assert env._potential == place if place else env._potential <= env.staged.reach
    finally:
        env.close()


def test_placed_stage_is_off_by_default_and_checked():
    assert StagedReward().place is None and PandaPickPlaceWallIKEnv(reward="staged").staged.place is None
    with pytest.raises(ValueError, match="between carry and success"):
        StagedReward(place=6.0)
    with pytest.raises(ValueError, match="between carry and success"):
        StagedReward(place=10.0)
    with pytest.raises(ValueError, match="needs StagedReward.place"):
        StagedReward().potential("placed")
    assert StagedReward(place=8.5).potential("placed") == 8.5


def test_release_rule():
    from reproductions.ch4.why_no_learning import release_outcome

    def rows(env, cases):
        return pd.DataFrame([{"env": env, "pitch_deg": t, "dz_cm": h, "inside": str(i), "release_success": str(s),
                              "release_reward": r, "up_success": str(not s)} for (t, h), (i, s, r) in cases.items()])

    cliff = rows("base", {(15.0, 8.0): (True, False, -4.5), (0.0, 0.0): (True, True, 1.5)})
    pays = rows("placed", {(15.0, 8.0): (True, False, 3.2), (0.0, 0.0): (True, True, 4.2)})
    outcome, lines = release_outcome(pd.concat([cliff, pays]), {"placed"})
    assert outcome == "**confirmed**" and "| pitch +15°, +8 cm | 100 % | 0 % | -4.50 | 3.20 | 100 % |" in "\n".join(lines)
    at_once = rows("base", {(15.0, 8.0): (True, True, 1.0), (0.0, 0.0): (True, True, 1.5)})
    assert release_outcome(pd.concat([at_once, pays]), {"placed"})[0] == "**ruled out**"
    still_loses = rows("placed", {(15.0, 8.0): (True, False, -1.0), (0.0, 0.0): (True, True, 4.2)})
    assert release_outcome(pd.concat([cliff, still_loses]), {"placed"})[0] == "**not resolved**"
    assert release_outcome(cliff, {"placed"})[0].startswith("**not resolved**")
    assert release_outcome(pd.DataFrame(), {"placed"})[0] == "**not run yet**"


def test_trust_premise_flags_an_arm_that_never_reaches_the_lift():
    import pandas as pd

    from reproductions.ch4.why_no_learning import trust_premise

    def curves(lifted: list[float]) -> pd.DataFrame:  # one seed, one evaluation per entry
        return pd.DataFrame([{"seed": 0, "step": i, "eval_cube_lifted": v} for i, v in enumerate(lifted)])

    ppo = curves([0.0, 1.0, 1.0, 1.0])  # 75 %
    assert "says little about the crossing" in trust_premise(curves([0.0, 0.0, 0.0, 1.0]), ppo)  # 25 % < 75 % / 2
    same = trust_premise(curves([1.0, 1.0, 0.0, 1.0]), ppo)
    assert "75 %" in same and "says little" not in same
    assert trust_premise(pd.DataFrame(), ppo) == "" and trust_premise(ppo, pd.DataFrame()) == ""
