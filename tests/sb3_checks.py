"""What every Stable-Baselines3 algorithm of ours (C-DSAC, DSAC-T, SQL) is held to, as SB3's own tests hold
theirs: it learns Pendulum, a seed fixes its parameters, a save/load round trip keeps everything and training
goes on, and it runs on a vectorised env with callbacks and TensorBoard. Each algorithm's test module calls
these with its own class, options and the names it logs."""

from __future__ import annotations

from collections.abc import Callable, Iterable

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor

PENDULUM_SOLVED = -400.0


def small(algorithm: type[BaseAlgorithm], env="Pendulum-v1", **kwargs) -> BaseAlgorithm:
    """A model that trains within a second: 50 random steps, batches of 32, seed 0 (each overridable)."""
    kwargs.setdefault("learning_starts", 50)
    kwargs.setdefault("batch_size", 32)
    kwargs.setdefault("seed", 0)
    return algorithm("MlpPolicy", env, **kwargs)


def assert_learns_pendulum(model: BaseAlgorithm, *, first: int, budget: int) -> None:
    """The deterministic policy's mean return over 5 episodes passes -400 within ``budget`` steps: ``first``
    steps, then an evaluation after every further 1000 (evaluation episodes seeded apart from training)."""
    eval_env = Monitor(gym.make("Pendulum-v1"))
    eval_env.reset(seed=1)
    returns = []
    model.learn(first)
    while model.num_timesteps < budget:
        model.learn(1000, reset_num_timesteps=False)
        mean_return, _ = evaluate_policy(model, eval_env, n_eval_episodes=5, deterministic=True)
        returns.append((model.num_timesteps, round(mean_return)))
        if mean_return > PENDULUM_SOLVED:
            break
    assert returns[-1][1] > PENDULUM_SOLVED, f"(steps, mean return) after each evaluation: {returns}"


def assert_seed_fixes_parameters(parameters: Callable[[int], dict[str, th.Tensor]], differing: str) -> None:
    """``parameters(seed)`` trains a fresh model and returns its tensors: seed 3 twice gives the same tensors,
    bit for bit; seed 4 gives another ``differing`` tensor (so the comparison can fail)."""
    first, second = parameters(3), parameters(3)
    assert first.keys() == second.keys()
    for key in first:
        assert th.equal(first[key], second[key]), key
    assert not th.equal(first[differing], parameters(4)[differing])


def assert_round_trip(model: BaseAlgorithm, path, attributes: Iterable[str], tensors: Iterable[str] = (),
                      env: Callable[[], gym.Env] = lambda: gym.make("Pendulum-v1")) -> BaseAlgorithm:
    """Save a trained ``model``, load it with its own class and check what a user relies on: the same
    deterministic actions, the same ``attributes``, every policy tensor and the algorithm's own ``tensors``
    (attributes outside the policy) equal, and training that goes on from the loaded state (on a new
    ``env()``). Returns the loaded model for the algorithm's own checks."""
    model.save(path)
    loaded = type(model).load(path)
    space = model.observation_space
    if np.issubdtype(space.dtype, np.floating):
        obs = np.random.default_rng(0).normal(size=(16, *space.shape)).astype(np.float32)
    else:  # images: draws from the space itself
        space.seed(0)
        obs = np.stack([space.sample() for _ in range(16)])
    np.testing.assert_array_equal(model.predict(obs, deterministic=True)[0], loaded.predict(obs, deterministic=True)[0])
    for key in attributes:
        assert getattr(loaded, key) == getattr(model, key), key
    saved, restored = model.policy.state_dict(), loaded.policy.state_dict()
    assert saved.keys() == restored.keys()
    for key, value in saved.items():
        assert th.equal(restored[key], value), key
    for key in tensors:
        assert th.equal(getattr(loaded, key), getattr(model, key)), key
    n_updates = model._n_updates
    loaded.set_env(env())
    loaded.learn(60, reset_num_timesteps=False)
    assert loaded._n_updates > n_updates
    return loaded


def assert_vec_env_callbacks_and_tensorboard(make_model: Callable[..., BaseAlgorithm], tmp_path, prefix: str,
                                             tags: Iterable[str]) -> None:
    """On two 40-step Pendulum envs, 240 steps call a callback once per vectorised step, save two
    checkpoints and write the scalar ``tags`` to TensorBoard."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    class CountSteps(BaseCallback):
        calls = 0

        def _on_step(self) -> bool:
            CountSteps.calls += 1
            return True

    env = make_vec_env("Pendulum-v1", n_envs=2, seed=0, env_kwargs={"max_episode_steps": 40})
    model = make_model(env, tensorboard_log=str(tmp_path / "tb"))
    checkpoints = CheckpointCallback(save_freq=50, save_path=str(tmp_path / "checkpoints"), name_prefix=prefix)
    model.learn(240, callback=[checkpoints, CountSteps()], log_interval=1)
    assert model.num_timesteps == 240
    assert CountSteps.calls == 120  # one call per vectorised step of both envs
    assert len(list((tmp_path / "checkpoints").glob(f"{prefix}_*_steps.zip"))) == 2
    events = list((tmp_path / "tb").rglob("events.out.tfevents.*"))
    assert events, "no TensorBoard events file"
    logged = EventAccumulator(str(events[0].parent)).Reload().Tags()["scalars"]
    for tag in tags:
        assert tag in logged, logged
