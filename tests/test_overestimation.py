"""The overestimation measure on a toy MDP whose returns are known in closed form."""

import gymnasium as gym
import numpy as np
import pytest
import torch as th

from harness import overestimation as ov


class ConstantRewardEnv(gym.Env):
    """Reward 1 at every step, termination after N steps: G_t = (1 − γ^(N−t)) / (1 − γ)."""

    N = 20

    def __init__(self):
        self.observation_space = gym.spaces.Box(-1, 1, shape=(2,), dtype=np.float32)
        self.action_space = gym.spaces.Box(-1, 1, shape=(1,), dtype=np.float32)
        self.t = 0

    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return np.array([0.0, 0.0], dtype=np.float32), {}

    def step(self, action):
        self.t += 1
        return np.array([self.t / self.N, 0.0], dtype=np.float32), 1.0, self.t >= self.N, False, {}


def test_discounted_and_soft_returns():
    g = ov.discounted_returns(np.ones(5), 0.5)
    assert g == pytest.approx([1 + 0.5 + 0.25 + 0.125 + 0.0625, 1.875, 1.75, 1.5, 1.0])
    lp = np.array([-1.0, -2.0, -3.0])
    # Q(s0) = r0 + γ(r1 − α lp1) + γ²(r2 − α lp2)
    s = ov.soft_returns(np.array([1.0, 1.0, 1.0]), lp, gamma=0.5, alpha=0.1)
    assert s[0] == pytest.approx(1 + 0.5 * (1 + 0.2) + 0.25 * (1 + 0.3))
    assert s[2] == pytest.approx(1.0)


@pytest.mark.parametrize("bias", [0.0, 2.5])
def test_measure_recovers_a_known_bias_with_a_td3_critic(bias):
    from stable_baselines3 import TD3

    env = ConstantRewardEnv()
    model = TD3("MlpPolicy", env, seed=0, gamma=0.9, policy_kwargs={"net_arch": [8]})
    gamma, N = 0.9, ConstantRewardEnv.N

    class ExactCritic(th.nn.Module):  # Q from the time-step feature: the true return plus a bias
        def forward(self, obs, action):
            t = th.round(obs[:, 0] * N)
            q = (1 - gamma ** (N - t)) / (1 - gamma) + bias
            return (q[:, None], q[:, None] + 10.0)  # the twin is larger: the min must pick the first

    model.critic = ExactCritic()
    out = ov.measure(model, env, n_episodes=2, seed=0)
    assert out["q_pairs"] == 2 * N
    assert out["q_bias"] == pytest.approx(bias, abs=1e-5)
    assert out["q_true_return"] == pytest.approx(np.mean([(1 - gamma ** (N - t)) / (1 - gamma) for t in range(N)]))


def test_measure_runs_on_sac_cdsac_and_tqc():
    from sb3_contrib import TQC
    from stable_baselines3 import SAC

    from agents.cdsac import CDSAC

    env = ConstantRewardEnv()
    for cls in (SAC, CDSAC, TQC):
        model = cls("MlpPolicy", env, seed=0, learning_starts=10, policy_kwargs={"net_arch": [16]})
        model.learn(40)
        out = ov.measure(model, env, n_episodes=1, seed=0)
        assert out["q_pairs"] == ConstantRewardEnv.N and np.isfinite(out["q_bias"]), cls.__name__
