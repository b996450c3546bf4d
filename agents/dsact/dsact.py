"""DSAC-T: Distributional Soft Actor-Critic with Three Refinements (Duan et al., 2023)."""

from __future__ import annotations

import math
from typing import Any, ClassVar, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule
from stable_baselines3.common.utils import get_parameters_by_name, polyak_update

from agents.critic_estimates import smaller_critic_mean
from agents.dsact.losses import dsact_critic_loss, gaussian_nll
from agents.dsact.policies import Actor, CnnPolicy, Critic, DSACTPolicy, MlpPolicy, MultiInputPolicy

SelfDSACT = TypeVar("SelfDSACT", bound="DSACT")


class DSACT(OffPolicyAlgorithm):
    """
    Distributional Soft Actor-Critic with Three Refinements (DSAC-T, also DSAC-v2).

    Duan, Wang, Xiao, Gao, Li, Liu, Zhang, Cheng, Li (2023), "Distributional Soft Actor-Critic with Three
    Refinements", arXiv 2310.05858 (IEEE TPAMI 2025). SAC with twin Gaussian return-distribution critics
    N(Q_i, σ_i²) trained by likelihood with expected value substituting, twin value distribution learning
    and variance-based critic gradient adjustment (:mod:`agents.dsact.losses`). As in the paper, a' is
    drawn from a Polyak-averaged target actor, and the actor, α and the targets are updated every
    ``policy_delay`` critic updates. The random target's noise is N(0, 1) clipped to ±3 (the DSAC-T
    repository's ``__q_evaluate``). ``train`` follows Stable-Baselines3's SAC (the changes are the
    target, the critic loss and the delayed updates), with one saving taken from C-DSAC: the actor's
    backward pass stops at the actor's parameters.

    Defaults are the DSAC-T repository's MuJoCo settings (Jingliang-Duan/DSAC-v2,
    example_train/dsacv2_mlp_hopper_offserial.py): learning rate 1e-4 (actor and critics), α learned from
    1 with learning rate 3e-4, τ = τ_b = 0.005, policy delay 2, batch 256, three hidden layers of 256
    GELU units. That example collects 20 env steps per gradient step (``sample_batch_size``); here
    ``train_freq`` and ``gradient_steps`` are SB3's (1 and 1 by default).

    Logged besides SAC's keys: ``train/critic_std`` (mean σ), ``train/running_std`` (mean b) and
    ``train/critic_nll`` (mean negative log-likelihood of y_q, the value the gradient descends).

    :param policy: The policy model to use (MlpPolicy, MultiInputPolicy, ...)
    :param env: The environment to learn from (if registered in Gym, can be str)
    :param learning_rate: learning rate for adam optimizer of actor and critics,
        it can be a function of the current progress remaining (from 1 to 0)
    :param buffer_size: size of the replay buffer
    :param learning_starts: how many steps of the model to collect transitions for before learning starts
    :param batch_size: Minibatch size for each gradient update
    :param tau: the soft update coefficient ("Polyak update", between 0 and 1) of the target critics and actor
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
    :param ent_coef: Entropy regularization coefficient α. 'auto' (the default, DSAC-T's) learns it,
        'auto_0.1' learns it from 0.1; a number fixes it.
    :param target_entropy: target entropy when learning ``ent_coef`` (``ent_coef = 'auto'``)
    :param ent_coef_learning_rate: learning rate of log α (DSAC-T: 3e-4); ``None`` uses ``learning_rate``
        and its schedule, as SB3's SAC does
    :param policy_delay: the actor, α and the target networks are updated once every ``policy_delay``
        critic updates (DSAC-T: 2)
    :param tau_b: the coefficient of the moving average b of the batch mean of σ (DSAC-T: τ); 0 keeps b at
        the first batch's value, as ``tau=0`` keeps the targets at their initial weights
    :param clip_multiplier: the random target is clipped to Q ± clip_multiplier · b (DSAC-T: 3)
    :param epsilon_omega: ε_ω of the gradient scale ω + ε_ω (DSAC-T: 0.1)
    :param epsilon_sigma: ε_σ of the likelihood gradient's denominators (DSAC-T: 0.1)
    :param use_sde: Whether to use generalized State Dependent Exploration (gSDE)
        instead of action noise exploration (default: False)
    :param sde_sample_freq: Sample a new noise matrix every n steps when using gSDE
        Default: -1 (only sample at the beginning of the rollout)
    :param use_sde_at_warmup: Whether to use gSDE instead of uniform sampling
        during the warm up phase (before learning starts)
    :param stats_window_size: Window size for the rollout logging, specifying the number of episodes to average
        the reported success rate, mean episode length, and mean reward over
    :param tensorboard_log: the log location for tensorboard (if None, no logging)
    :param policy_kwargs: additional arguments to be passed to the policy on creation, see
        :class:`agents.dsact.policies.DSACTPolicy`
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
    policy: DSACTPolicy
    actor: Actor
    actor_target: Actor
    critic: Critic
    critic_target: Critic

    def __init__(
        self,
        policy: str | type[DSACTPolicy],
        env: GymEnv | str,
        learning_rate: float | Schedule = 1e-4,
        buffer_size: int = 1_000_000,  # 1e6
        learning_starts: int = 100,
        batch_size: int = 256,
        tau: float = 0.005,
        gamma: float = 0.99,
        train_freq: int | tuple[int, str] = 1,
        gradient_steps: int = 1,
        action_noise: ActionNoise | None = None,
        replay_buffer_class: type[ReplayBuffer] | None = None,
        replay_buffer_kwargs: dict[str, Any] | None = None,
        optimize_memory_usage: bool = False,
        n_steps: int = 1,
        ent_coef: str | float = "auto",
        target_entropy: str | float = "auto",
        ent_coef_learning_rate: float | None = 3e-4,
        policy_delay: int = 2,
        tau_b: float | None = None,
        clip_multiplier: float = 3.0,
        epsilon_omega: float = 0.1,
        epsilon_sigma: float = 0.1,
        use_sde: bool = False,
        sde_sample_freq: int = -1,
        use_sde_at_warmup: bool = False,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ):
        if int(policy_delay) != policy_delay or policy_delay < 1:
            raise ValueError(f"policy_delay must be an integer >= 1, got {policy_delay!r}")
        tau_b = tau if tau_b is None else tau_b
        # 0, as SB3's SAC accepts tau = 0 (frozen targets): b then stays at the first batch's mean σ
        if not 0.0 <= tau_b <= 1.0:
            raise ValueError(f"tau_b must be in [0, 1], got {tau_b!r}")
        if not clip_multiplier > 0:
            raise ValueError(f"clip_multiplier must be positive, got {clip_multiplier!r}")
        for name, value in (("epsilon_omega", epsilon_omega), ("epsilon_sigma", epsilon_sigma)):
            if not value >= 0:
                raise ValueError(f"{name} must be non-negative, got {value!r}")
        if ent_coef_learning_rate is not None and not ent_coef_learning_rate > 0:
            raise ValueError(f"ent_coef_learning_rate must be positive or None, got {ent_coef_learning_rate!r}")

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
            use_sde=use_sde,
            sde_sample_freq=sde_sample_freq,
            use_sde_at_warmup=use_sde_at_warmup,
            supported_action_spaces=(spaces.Box,),
            support_multi_env=True,
        )

        self.target_entropy = target_entropy
        self.log_ent_coef: th.Tensor | None = None
        self.ent_coef = ent_coef
        self.ent_coef_optimizer: th.optim.Adam | None = None
        self.ent_coef_learning_rate = ent_coef_learning_rate
        self.policy_delay = int(policy_delay)
        self.tau_b = float(tau_b)
        self.clip_multiplier = float(clip_multiplier)
        self.epsilon_omega = float(epsilon_omega)
        self.epsilon_sigma = float(epsilon_sigma)

        if _init_setup_model:
            self._setup_model()

    def _setup_model(self) -> None:
        super()._setup_model()
        self._create_aliases()
        # batch-norm running statistics (none with the default MLP), copied to the targets as they are
        self.batch_norm_stats = get_parameters_by_name(self.critic, ["running_"])
        self.batch_norm_stats_target = get_parameters_by_name(self.critic_target, ["running_"])
        self.actor_batch_norm_stats = get_parameters_by_name(self.actor, ["running_"])
        self.actor_batch_norm_stats_target = get_parameters_by_name(self.actor_target, ["running_"])
        if self.target_entropy == "auto":
            self.target_entropy = -float(np.prod(self.env.action_space.shape))  # type: ignore[union-attr]
        else:
            self.target_entropy = float(self.target_entropy)

        # α learned as log α, which keeps it positive ("auto" or "auto_<initial α>"), or fixed
        bad = f"ent_coef must be a number, 'auto' or 'auto_<initial value>', got {self.ent_coef!r}"
        if isinstance(self.ent_coef, str) and (self.ent_coef == "auto" or self.ent_coef.startswith("auto_")):
            try:
                initial = float(self.ent_coef[5:]) if "_" in self.ent_coef else 1.0
            except ValueError:
                raise ValueError(bad) from None
            if not initial > 0.0:
                raise ValueError(f"The initial value of ent_coef must be greater than 0, got {self.ent_coef!r}")
            self.log_ent_coef = th.full((1,), math.log(initial), device=self.device).requires_grad_(True)
            lr = self.lr_schedule(1) if self.ent_coef_learning_rate is None else self.ent_coef_learning_rate
            self.ent_coef_optimizer = th.optim.Adam([self.log_ent_coef], lr=lr)
        else:
            try:
                value = float(self.ent_coef)
            except ValueError:
                raise ValueError(bad) from None
            self.ent_coef_tensor = th.tensor(value, device=self.device)

        # b_i, the moving average of the batch mean of σ_i; NaN until the first batch sets it
        self.running_std = th.full((self.critic.n_critics,), math.nan, device=self.device)

    def _create_aliases(self) -> None:
        self.actor = self.policy.actor
        self.actor_target = self.policy.actor_target
        self.critic = self.policy.critic
        self.critic_target = self.policy.critic_target

    def train(self, gradient_steps: int, batch_size: int = 64) -> None:
        self.policy.set_training_mode(True)
        optimizers = [self.actor.optimizer, self.critic.optimizer]
        if self.ent_coef_optimizer is not None and self.ent_coef_learning_rate is None:
            optimizers.append(self.ent_coef_optimizer)
        self._update_learning_rate(optimizers)

        ent_coef_losses, ent_coefs = [], []
        actor_losses, critic_losses = [], []
        critic_stds, critic_nlls = [], []

        for _ in range(gradient_steps):
            self._n_updates += 1
            batch = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)  # type: ignore[union-attr]
            discounts = batch.discounts if batch.discounts is not None else self.gamma
            if self.use_sde:
                self.actor.reset_noise()
            ent_coef = th.exp(self.log_ent_coef.detach()) if self.log_ent_coef is not None else self.ent_coef_tensor
            ent_coefs.append(ent_coef.item())

            with th.no_grad():
                # a' ~ π_φ̄(·|s'), from the target actor
                next_actions, next_log_prob = self.actor_target.action_log_prob(batch.next_observations)
                next_z = self.critic_target(batch.next_observations, next_actions)
                # Twin value distribution learning: the distribution of the target critic with the smaller mean
                min_critic = next_z[:, :, :1].argmin(dim=1, keepdim=True)
                next_z = next_z.gather(1, min_critic.expand(-1, -1, next_z.shape[2])).squeeze(1)
                next_q_values, next_sigmas = next_z[:, :1], next_z[:, 1:]
                # Z̄(s', a') ~ N(Q̄, σ̄²), the standard-normal noise clipped to ±3
                next_samples = next_q_values + th.randn_like(next_sigmas).clamp(-3.0, 3.0) * next_sigmas
                next_entropy = ent_coef * next_log_prob.reshape(-1, 1)
                # y_q (expected value substituting) and y_z, the random target
                target_q_values = batch.rewards + (1 - batch.dones) * discounts * (next_q_values - next_entropy)
                target_samples = batch.rewards + (1 - batch.dones) * discounts * (next_samples - next_entropy)

            # Z_i(s, a) of every critic at the replayed actions: batch x critics x (mean, std)
            current_z = self.critic(batch.observations, batch.actions)
            current_q_values, current_sigmas = current_z[:, :, 0], current_z[:, :, 1]
            with th.no_grad():
                batch_std = current_sigmas.mean(dim=0)
                first = th.isnan(self.running_std)
                self.running_std = th.where(first, batch_std, (1 - self.tau_b) * self.running_std + self.tau_b * batch_std)

            critic_loss = dsact_critic_loss(current_q_values, current_sigmas, target_q_values, target_samples, self.running_std,
                                            self.clip_multiplier, self.epsilon_omega, self.epsilon_sigma)
            critic_losses.append(critic_loss.item())
            critic_stds.append(current_sigmas.detach().mean())
            critic_nlls.append(gaussian_nll(current_q_values.detach(), current_sigmas.detach(), target_q_values).mean())

            self.critic.optimizer.zero_grad()
            critic_loss.backward()
            self.critic.optimizer.step()

            # The actor, α and the targets move once every policy_delay critic updates
            if self._n_updates % self.policy_delay == 0:
                actions_pi, log_prob = self.actor.action_log_prob(batch.observations)
                log_prob = log_prob.reshape(-1, 1)
                if self.ent_coef_optimizer is not None and self.log_ent_coef is not None:
                    ent_coef_loss = -(self.log_ent_coef * (log_prob.detach() + self.target_entropy)).mean()
                    ent_coef_losses.append(ent_coef_loss.item())
                    self.ent_coef_optimizer.zero_grad()
                    ent_coef_loss.backward()
                    self.ent_coef_optimizer.step()

                # α log π(a|s) - min_i Q_i(s, a) at the policy's own actions
                q_values_pi = self.critic(batch.observations, actions_pi)[:, :, 0]
                min_qf_pi, _ = th.min(q_values_pi, dim=1, keepdim=True)
                actor_loss = (ent_coef * log_prob - min_qf_pi).mean()
                actor_losses.append(actor_loss.item())
                self.actor.optimizer.zero_grad()
                actor_loss.backward(inputs=list(self.actor.parameters()))
                self.actor.optimizer.step()

                polyak_update(self.critic.parameters(), self.critic_target.parameters(), self.tau)
                polyak_update(self.actor.parameters(), self.actor_target.parameters(), self.tau)
                polyak_update(self.batch_norm_stats, self.batch_norm_stats_target, 1.0)
                polyak_update(self.actor_batch_norm_stats, self.actor_batch_norm_stats_target, 1.0)

        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        self.logger.record("train/ent_coef", np.mean(ent_coefs))
        if len(actor_losses) > 0:
            self.logger.record("train/actor_loss", np.mean(actor_losses))
        self.logger.record("train/critic_loss", np.mean(critic_losses))
        if len(ent_coef_losses) > 0:
            self.logger.record("train/ent_coef_loss", np.mean(ent_coef_losses))
        self.logger.record("train/critic_std", th.stack(critic_stds).mean().item())
        self.logger.record("train/critic_nll", th.stack(critic_nlls).mean().item())
        self.logger.record("train/running_std", self.running_std.mean().item())

    def critic_estimate(self, observations: th.Tensor, actions: th.Tensor) -> th.Tensor:
        """Q(s, a) as DSAC-T's target reads its twin critics: the smaller of their means, shape (batch,).
        ``actions`` in the policy's [-1, 1] space, as the critic takes them."""
        return smaller_critic_mean(self, observations, actions)

    def learn(
        self: SelfDSACT,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 4,
        tb_log_name: str = "DSACT",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfDSACT:
        return super().learn(
            total_timesteps=total_timesteps,
            callback=callback,
            log_interval=log_interval,
            tb_log_name=tb_log_name,
            reset_num_timesteps=reset_num_timesteps,
            progress_bar=progress_bar,
        )

    def _excluded_save_params(self) -> list[str]:
        return super()._excluded_save_params() + ["actor", "actor_target", "critic", "critic_target"]  # noqa: RUF005

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        state_dicts = ["policy", "actor.optimizer", "critic.optimizer"]
        saved_pytorch_variables = ["running_std"]
        if self.ent_coef_optimizer is not None:
            saved_pytorch_variables.append("log_ent_coef")
            state_dicts.append("ent_coef_optimizer")
        else:
            saved_pytorch_variables.append("ent_coef_tensor")
        return state_dicts, saved_pytorch_variables
