"""Observation and reward normalisation (an algorithm's ``normalize``: SB3's VecNormalize).

Checked: the options are VecNormalize's and their values are validated at config load; a search can
draw them; the evaluation env normalises observations with the training statistics and returns the
env's own rewards (against a hand computation on an unwrapped twin); a normalized job checkpoints its
statistics, resumes from them and keeps the best model's for the final evaluation.
"""

import inspect
import os
import pickle
import subprocess

import gymnasium as gym
import numpy as np
import pytest

from harness.config import NORMALIZE_OPTIONS, check_normalize, jobs_for
from harness.errors import ConfigError
from harness.records import Record, read_json
from harness.rl import BEST_NORMALIZE_FILE, NORMALIZE_FILE, STOP_HOOK_ENV, normalized_env
from harness.search import draw_trials
from tests.conftest import ROOT, harness_cmd, slack


def test_the_accepted_options_are_vecnormalize_parameters():
    from stable_baselines3.common.vec_env import VecNormalize

    assert set(NORMALIZE_OPTIONS) <= set(inspect.signature(VecNormalize.__init__).parameters)


@pytest.mark.parametrize("value, match", [
    ([True], "must be a mapping of VecNormalize options"),
    ({"norm_obs": 1}, "normalize.norm_obs must be true or false"),
    ({"clip_obs": -1.0}, "normalize.clip_obs must be a number > 0"),
    ({"gamma": 1.5}, r"normalize.gamma must be a number in \(0, 1\]"),
    ({"norm_observations": True}, "norm_observations.*accepted.*norm_obs"),
])
def test_bad_normalize_values_name_the_value_and_what_is_accepted(value, match):
    with pytest.raises(ConfigError, match=match):
        check_normalize(value, where="algorithm 'x'")


def test_good_normalize_values_pass():
    check_normalize(None, where="x")
    check_normalize({"norm_obs": True, "norm_reward": False, "clip_obs": 10, "gamma": 0.99, "epsilon": 1e-8}, where="x")


def test_a_search_draws_normalize_options_into_its_trials():
    spec = {"base": "ppo", "trials": 6, "sampler_seed": 0,
            "space": {"normalize.norm_obs": {"choice": [True, False]}, "hyperparams.learning_rate": {"log_uniform": [1e-4, 1e-3]}}}
    trials = draw_trials("s", spec, {"algo": "ppo", "hyperparams": {}})
    drawn = [t["normalize"]["norm_obs"] for t in trials.values()]
    assert set(drawn) == {True, False}  # both drawn in six trials with this seed
    assert all(t["search"]["values"]["normalize.norm_obs"] == t["normalize"]["norm_obs"] for t in trials.values())


def test_only_normalized_jobs_carry_the_option_in_their_config():
    _, jobs = jobs_for("tch/normalize", "smoke")
    assert [j.config["normalize"] for j in jobs] == [{"norm_obs": True, "norm_reward": True, "clip_obs": 5.0},
                                                     {"norm_obs": False, "norm_reward": True}]
    _, plain = jobs_for("tch/basic", "smoke")
    assert all("normalize" not in j.config for j in plain)


def test_the_evaluation_env_normalises_observations_with_given_statistics_and_returns_raw_rewards(tmp_path):
    from stable_baselines3.common.vec_env import DummyVecEnv

    options = {"norm_obs": True, "norm_reward": True, "clip_obs": 2.0}
    train = normalized_env(DummyVecEnv([lambda: gym.make("Pendulum-v1")]), options, None)
    train.seed(0)
    train.reset()
    for _ in range(50):  # gather some statistics
        train.step(np.array([[0.5]]))
    train.save(tmp_path / "stats.pkl")

    ev = normalized_env(DummyVecEnv([lambda: gym.make("Pendulum-v1")]), options, tmp_path / "stats.pkl", training=False)
    twin = gym.make("Pendulum-v1")
    ev.seed(3)
    obs = ev.reset()
    raw, _ = twin.reset(seed=3)
    mean, var = train.obs_rms.mean, train.obs_rms.var
    for _ in range(20):
        expected = np.clip((raw - mean) / np.sqrt(var + train.epsilon), -2.0, 2.0)
        np.testing.assert_allclose(obs[0], expected, rtol=1e-6, atol=1e-6)
        obs, reward, _, _ = ev.step(np.array([[-0.3]]))
        raw, raw_reward, _, _, _ = twin.step(np.array([-0.3]))
        assert reward[0] == pytest.approx(raw_reward, rel=1e-6)  # the env's own reward, not a scaled one
    np.testing.assert_array_equal(ev.obs_rms.mean, mean)  # evaluation does not update the statistics


@pytest.mark.slow
def test_a_normalized_job_checkpoints_its_statistics_and_resumes_from_them(tmp_path):
    _, jobs = jobs_for("tch/normalize", "smoke")
    rec, rewards_only = (Record(j.record_dir(tmp_path)) for j in jobs)
    cmd = harness_cmd("run", "tch/normalize", "--profile", "smoke", "--results", str(tmp_path), "--workers", "1",
                      "--no-progress", "--no-report")
    first = subprocess.run(cmd, cwd=ROOT, env={**os.environ, STOP_HOOK_ENV: "ppo_norm:256:raise"},
                           capture_output=True, text=True, timeout=slack(300))
    assert first.returncode != 0, first.stdout + first.stderr  # the job stopped itself after its checkpoint
    latest = read_json(rec.checkpoint_dir / "latest.json")
    assert latest["step"] == 256
    with open(rec.checkpoint_dir / latest["dir"] / NORMALIZE_FILE, "rb") as fh:
        saved = pickle.load(fh)
    # every training observation so far went into the statistics: 256 steps and the resets' observations
    assert 256 <= saved.obs_rms.count <= 256 + 8

    second = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=slack(300))
    assert second.returncode == 0, second.stdout + second.stderr
    s = rec.summary()
    assert s["status"] == "done" and s["metrics"]["resumed_from_step"] == 256
    with open(rec.path / BEST_NORMALIZE_FILE, "rb") as fh:
        best = pickle.load(fh)
    best_step = s["metrics"]["best_eval_step"]
    # the best model's statistics are those of its step (384 here): a resumed run continued the checkpoint's count
    # (a run that started its statistics afresh at step 256 would hold about best_step - 256)
    assert best_step - 8 <= best.obs_rms.count <= best_step + 8
    assert s["metrics"]["best_model_eval_episodes"] == 1
    # returns are Pendulum's own (each step costs between 0 and about 16.3; 100-step episodes)
    for row in rec.curve() + rewards_only.curve():
        assert -1650 <= row["eval_return_mean"] <= 0
    # a job that normalizes its rewards only has no observation statistics to copy, and runs as well
    assert rewards_only.state() == "complete" and rewards_only.summary()["metrics"]["n_eval_points"] == 4
