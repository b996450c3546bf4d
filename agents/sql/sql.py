"""Soft Q-learning (Haarnoja, Tang, Abbeel, Levine, 2017) with its amortised Stein variational sampler."""

from __future__ import annotations

from typing import Any, ClassVar, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule
from stable_baselines3.common.utils import polyak_update
from torch.nn import functional as F

from agents.sql.losses import soft_value, svgd_direction
from agents.sql.policies import CnnPolicy, MlpPolicy, MultiInputPolicy, SamplingNetwork, SoftQNetwork, SQLPolicy

SelfSQL = TypeVar("SelfSQL", bound="SQL")

#: Added inside the log of the tanh Jacobian, 1 - a² + ε, as in the SQL authors' code
SQUASH_EPS = 1e-6


class SQL(OffPolicyAlgorithm):
    """
    Soft Q-learning (SQL).

    Haarnoja, Tang, Abbeel, Levine (2017), "Reinforcement Learning with Deep Energy-Based Policies", ICML
    (arXiv 1702.08165), Algorithm 1. A soft Q-function is fitted to r + γV(s') (eq. 11), where the soft
    value V(s') = α log ∫ exp(Q̄(s', a')/α) da' is estimated with ``value_n_particles`` actions drawn
    uniformly from the action box (eq. 10, :func:`agents.sql.losses.soft_value`). The policy is a sampling
    network a = f_φ(ξ; s) moved along the amortised Stein variational gradient towards
    π(a|s) ∝ exp(Q(s, a)/α) (eqs. 13-14): of ``kernel_n_particles`` samples per state,
    ``kernel_update_ratio`` of them are moved and the others form the empirical expectation.

    The temperature is 1 and the rewards are multiplied by ``reward_scale``, as in the authors' code
    (haarnoja/softqlearning, softqlearning/algorithms/sql.py); α = 1/reward_scale in the unscaled
    reward's units. Defaults are that code's MuJoCo settings (examples/mujoco_all_sql.py): learning
    rate 3e-4 for both networks, batch 128, γ 0.99, (128, 128) networks, 16 particles for the value and
    16 for SVGD (half of them moved), the target network copied every 1000 gradient steps, one gradient
    step per env step. Their per-task reward scales (Hopper and HalfCheetah 30, Walker2d 10, Ant 300,
    Humanoid 100) are for those tasks; the default 1 is not one of theirs.

    Two differences from that code: each state gets its own uniform actions for the value estimate
    (the code shares one set across the batch), and the policy's surrogate loss is a mean over batch
    and particles rather than a sum (Adam's step does not depend on the scale). ``train`` follows
    SB3's SAC in its structure; the updates are SQL's. Logged: ``train/critic_loss`` (eq. 11),
    ``train/actor_loss`` (the surrogate), ``train/soft_value`` (mean V(s')), ``train/svgd_norm``
    (mean ‖Δf‖).

    :param policy: The policy model to use (MlpPolicy, MultiInputPolicy, ...)
    :param env: The environment to learn from (if registered in Gym, can be str)
    :param learning_rate: learning rate for adam optimizer of both networks,
        it can be a function of the current progress remaining (from 1 to 0)
    :param buffer_size: size of the replay buffer
    :param learning_starts: how many steps of the model to collect transitions for before learning starts
    :param batch_size: Minibatch size for each gradient update
    :param tau: the soft update coefficient of the target Q-network (1: a copy, SQL's choice)
    :param gamma: the discount factor
    :param train_freq: Update the model every ``train_freq`` steps. Alternatively pass a tuple of frequency and unit
        like ``(5, "step")`` or ``(2, "episode")``.
    :param gradient_steps: How many gradient steps to do after each rollout (see ``train_freq``)
        Set to ``-1`` means to do as many gradient steps as steps done in the environment
        during the rollout.
    :param action_noise: the action noise type (None by default), this can help
        for hard exploration problem. Cf common.noise for the different action noise type.
    :param replay_buffer_class: Replay buffer class to use (for instance ``HerReplayBuffer``).
        If ``None``, it will be automatically selected.
    :param replay_buffer_kwargs: Keyword arguments to pass to the replay buffer on creation.
    :param optimize_memory_usage: Enable a memory efficient variant of the replay buffer
        at a cost of more complexity.
        See https://github.com/DLR-RM/stable-baselines3/issues/37#issuecomment-637501195
    :param n_steps: When n_step > 1, uses n-step return (with the NStepReplayBuffer) when updating the Q-value network.
    :param reward_scale: factor of the rewards, the inverse temperature of the energy-based policy
    :param target_update_interval: the target Q-network is updated every ``target_update_interval``
        gradient steps (SQL: 1000)
    :param value_n_particles: number of uniform actions of the soft value estimate (SQL: 16)
    :param kernel_n_particles: number of samples of the sampling network per state for SVGD (SQL: 16)
    :param kernel_update_ratio: share of those samples moved by SVGD (SQL: 0.5); the rest form the
        empirical expectation of eq. 13
    :param stats_window_size: Window size for the rollout logging, specifying the number of episodes to average
        the reported success rate, mean episode length, and mean reward over
    :param tensorboard_log: the log location for tensorboard (if None, no logging)
    :param policy_kwargs: additional arguments to be passed to the policy on creation, see
        :class:`agents.sql.policies.SQLPolicy`
    :param verbose: Verbosity level: 0 for no output, 1 for info messages (such as device or wrappers used), 2 for
        debug messages
    :param seed: Seed for the pseudo random generators
    :param device: Device (cpu, cuda, ...) on which the code should be run.
        Setting it to auto, the code will be run on the GPU if possible.
    :param _init_setup_model: Whether or not to build the network at the creation of the instance
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {
        "MlpPolicy": MlpPolicy,
        "CnnPolicy": CnnPolicy,
        "MultiInputPolicy": MultiInputPolicy,
    }
    policy: SQLPolicy
    actor: SamplingNetwork
    q_net: SoftQNetwork
    q_net_target: SoftQNetwork

    def __init__(
        self,
        policy: str | type[SQLPolicy],
        env: GymEnv | str,
        learning_rate: float | Schedule = 3e-4,
        buffer_size: int = 1_000_000,  # 1e6
        learning_starts: int = 1000,
        batch_size: int = 128,
        tau: float = 1.0,
        gamma: float = 0.99,
        train_freq: int | tuple[int, str] = 1,
        gradient_steps: int = 1,
        action_noise: ActionNoise | None = None,
        replay_buffer_class: type[ReplayBuffer] | None = None,
        replay_buffer_kwargs: dict[str, Any] | None = None,
        optimize_memory_usage: bool = False,
        n_steps: int = 1,
        reward_scale: float = 1.0,
        target_update_interval: int = 1000,
        value_n_particles: int = 16,
        kernel_n_particles: int = 16,
        kernel_update_ratio: float = 0.5,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ):
        if not reward_scale > 0:
            raise ValueError(f"reward_scale must be positive, got {reward_scale!r}")
        for name, value, low in (("target_update_interval", target_update_interval, 1), ("value_n_particles", value_n_particles, 1),
                                 ("kernel_n_particles", kernel_n_particles, 3)):
            if int(value) != value or value < low:
                raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
        n_updated = int(kernel_n_particles * kernel_update_ratio)
        if not 0 < n_updated < kernel_n_particles - 1:
            raise ValueError(
                f"kernel_update_ratio={kernel_update_ratio!r} of kernel_n_particles={kernel_n_particles!r} moves {n_updated} particles; "
                f"need at least 1 moved and 2 fixed"
            )

        super().__init__(
            policy,
            env,
            learning_rate,
            buffer_size,
            learning_starts,
            batch_size,
            tau,
            gamma,
            train_freq,
            gradient_steps,
            action_noise,
            replay_buffer_class=replay_buffer_class,
            replay_buffer_kwargs=replay_buffer_kwargs,
            optimize_memory_usage=optimize_memory_usage,
            n_steps=n_steps,
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            verbose=verbose,
            device=device,
            seed=seed,
            sde_support=False,
            supported_action_spaces=(spaces.Box,),
            support_multi_env=True,
        )
        self.reward_scale = float(reward_scale)
        self.target_update_interval = int(target_update_interval)
        self.value_n_particles = int(value_n_particles)
        self.kernel_n_particles = int(kernel_n_particles)
        self.kernel_update_ratio = float(kernel_update_ratio)

        if _init_setup_model:
            self._setup_model()

    def _setup_model(self) -> None:
        super()._setup_model()
        self._create_aliases()
        self.action_dim = int(np.prod(self.action_space.shape))  # type: ignore[union-attr]

    def _create_aliases(self) -> None:
        self.actor = self.policy.actor
        self.q_net = self.policy.q_net
        self.q_net_target = self.policy.q_net_target

    def train(self, gradient_steps: int, batch_size: int = 64) -> None:
        self.policy.set_training_mode(True)
        self._update_learning_rate([self.actor.optimizer, self.q_net.optimizer])

        actor_losses, critic_losses, soft_values, svgd_norms = [], [], [], []
        n_updated = int(self.kernel_n_particles * self.kernel_update_ratio)

        for _ in range(gradient_steps):
            batch = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)  # type: ignore[union-attr]
            discounts = batch.discounts if batch.discounts is not None else self.gamma

            with th.no_grad():
                # V(s') by importance sampling with uniform actions on [-1, 1]^d (eq. 10)
                uniform = th.rand(batch_size, self.value_n_particles, self.action_dim, device=self.device) * 2 - 1
                next_values = soft_value(self.q_net_target(batch.next_observations, uniform), self.action_dim)
                # Q̂ of eq. 11
                target_q_values = self.reward_scale * batch.rewards + (1 - batch.dones) * discounts * next_values

            current_q_values = self.q_net(batch.observations, batch.actions)
            critic_loss = 0.5 * F.mse_loss(current_q_values, target_q_values)  # eq. 11
            critic_losses.append(critic_loss.item())
            soft_values.append(next_values.mean())

            self.q_net.optimizer.zero_grad()
            critic_loss.backward()
            self.q_net.optimizer.step()

            # Amortised SVGD (eqs. 13-14): move the updated samples f(ξ; s) along Δf
            actions = self.actor.actions_for(batch.observations, self.kernel_n_particles)
            fixed_actions, updated_actions = actions.split([self.kernel_n_particles - n_updated, n_updated], dim=1)
            fixed_actions = fixed_actions.detach().requires_grad_(True)
            # log p(a) = Q(s, a) + log|det ∂a/∂u| of the tanh squashing, at the fixed samples
            log_p = self.q_net(batch.observations, fixed_actions) + th.log(1 - fixed_actions**2 + SQUASH_EPS).sum(dim=-1)
            (grad_log_p,) = th.autograd.grad(log_p.sum(), fixed_actions)
            direction = svgd_direction(fixed_actions.detach(), grad_log_p, updated_actions)
            svgd_norms.append(direction.norm(dim=-1).mean())
            # ∂/∂φ of -Σ Δf·f(ξ; s) is -Δf ∂f/∂φ (eq. 14)
            actor_loss = -(updated_actions * direction).sum(dim=-1).mean()
            actor_losses.append(actor_loss.item())

            self.actor.optimizer.zero_grad()
            actor_loss.backward()
            self.actor.optimizer.step()

            self._n_updates += 1
            if self._n_updates % self.target_update_interval == 0:
                polyak_update(self.q_net.parameters(), self.q_net_target.parameters(), self.tau)

        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        self.logger.record("train/actor_loss", np.mean(actor_losses))
        self.logger.record("train/critic_loss", np.mean(critic_losses))
        self.logger.record("train/soft_value", th.stack(soft_values).mean().item())
        self.logger.record("train/svgd_norm", th.stack(svgd_norms).mean().item())

    def learn(
        self: SelfSQL,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 4,
        tb_log_name: str = "SQL",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfSQL:
        return super().learn(
            total_timesteps=total_timesteps,
            callback=callback,
            log_interval=log_interval,
            tb_log_name=tb_log_name,
            reset_num_timesteps=reset_num_timesteps,
            progress_bar=progress_bar,
        )

    def _excluded_save_params(self) -> list[str]:
        return super()._excluded_save_params() + ["actor", "q_net", "q_net_target"]  # noqa: RUF005

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        return ["policy", "actor.optimizer", "q_net.optimizer"], []
