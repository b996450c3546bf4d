"""C-DSAC: Cramér-based Distributional Soft Actor-Critic (thesis Chapter 3, Algorithm 3.1)."""

from __future__ import annotations

import functools
import math
import warnings
from collections import deque
from collections.abc import Callable
from typing import Any, ClassVar, TypeVar

import numpy as np
import torch as th
from stable_baselines3 import SAC
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule
from stable_baselines3.common.utils import polyak_update
from torch.nn import functional as F

from agents import onednn
from agents.cdsac.losses import cramer_gaussian_fast, cramer_gaussian_grid_unchecked
from agents.cdsac.policies import (
    SIGMA_MAX,
    SIGMA_MIN,
    Actor,
    CDSACPolicy,
    CnnPolicy,
    Critic,
    MlpPolicy,
    MultiInputPolicy,
    check_sigma_bounds,
)
from agents.critic_estimates import smaller_critic_mean

SelfCDSAC = TypeVar("SelfCDSAC", bound="CDSAC")

#: Ways of evaluating the energy distance of the critic loss, see :mod:`agents.cdsac.losses`.
CRAMER_MODES = ("closed", "grid")

#: Rows kept per gradient step for :attr:`CDSAC.psi_samples`: this many batch rows, all critics.
PSI_ROWS_PER_STEP = 8


class DivergenceError(RuntimeError):
    """Raised when a C-DSAC loss becomes non-finite; the message names the environment step."""


def check_ent_coef(ent_coef: str | float) -> None:
    """Raise ``ValueError`` unless ``ent_coef`` is a number, ``"auto"`` or ``"auto_<initial value > 0>"``.

    SAC's own checks are an assertion and float()'s message; these name the accepted forms.
    """
    if isinstance(ent_coef, str) and ent_coef.startswith("auto"):
        if "_" not in ent_coef:
            return
        try:
            initial = float(ent_coef.split("_")[1])
        except ValueError:
            initial = math.nan
        if not initial > 0.0:
            raise ValueError(f"The initial value of ent_coef must be a number greater than 0, got {ent_coef!r}")
        return
    try:
        float(ent_coef)
    except (TypeError, ValueError):
        raise ValueError(f"ent_coef must be a number, 'auto' or 'auto_<initial value>', got {ent_coef!r}") from None


def check_cramer_arguments(cramer: str, sigma_min: float, sigma_max: float, grid_points: int, grid_bound: float,
                           psi_sample_size: int) -> None:
    """Raise ``ValueError`` naming the first of C-DSAC's own arguments that is out of range."""
    if cramer not in CRAMER_MODES:
        raise ValueError(f"Unknown cramer mode {cramer!r}; accepted: {', '.join(map(repr, CRAMER_MODES))}")
    check_sigma_bounds(sigma_min, sigma_max)
    if int(grid_points) != grid_points or grid_points < 2:
        raise ValueError(f"grid_points must be an integer >= 2, got {grid_points!r}")
    if not grid_bound > 0:
        raise ValueError(f"grid_bound must be positive, got {grid_bound!r}")
    if int(psi_sample_size) != psi_sample_size or psi_sample_size < 0:
        raise ValueError(f"psi_sample_size must be a non-negative integer, got {psi_sample_size!r}")


def critic_policy_kwargs(policy_kwargs: dict[str, Any] | None, distributional: bool, sigma_min: float,
                         sigma_max: float) -> dict[str, Any]:
    """``policy_kwargs`` with the critic's settings that C-DSAC takes as its own arguments; a different
    value already in ``policy_kwargs`` is an error naming both."""
    policy_kwargs = dict(policy_kwargs or {})
    for key, value in (("distributional", bool(distributional)), ("sigma_min", sigma_min), ("sigma_max", sigma_max)):
        if key in policy_kwargs and policy_kwargs[key] != value:
            raise ValueError(
                f"Pass {key} to CDSAC, not in policy_kwargs: got {key}={value!r} and policy_kwargs[{key!r}]={policy_kwargs[key]!r}"
            )
        policy_kwargs[key] = value
    return policy_kwargs


class CDSAC(SAC):
    """
    Cramér-based Distributional Soft Actor-Critic (C-DSAC).

    Aziz (2025), *Novel Distributional Reinforcement and Ensemble Learning Algorithms*, Chapter 3,
    Algorithm 3.1. SAC with twin Gaussian return-distribution critics N(Q_i, σ_i²) trained on the
    squared Cramér (energy) distance to the soft distributional Bellman target (eqs. 3.5, 3.9):
    with a' ~ π(·|s') and the target critic of smaller mean at (s', a') (clipped double-Q), the
    target is N(r + γ(1-d)(Q̄ - α log π(a'|s')), (γ(1-d)σ̄)²), a Dirac at terminal states. The
    actor minimises α log π(a|s) - min_i Q_i(s, a) (eq. 3.11). ``distributional=False`` turns the
    same code into SAC (scalar critics, squared-error loss; thesis Section 3.5.3), numerically SB3's
    SAC from the same weights and batches. A subclass of Stable-Baselines3's SAC, whose entropy
    handling, saving and aliases it inherits; ``train`` is SAC's with the distributional lines, the
    divergence checks and one saving (the actor's backward pass stops at the actor's parameters).

    Logged besides SAC's keys: ``train/critic_std`` (mean predicted σ) and ``train/psi_abs``, the mean
    |Ψ| of the gradient weights Ψ = ∂d_e/∂Q of Proposition 3.10 (from autograd on the mean output);
    :attr:`psi_samples` keeps recent (σ, Ψ) pairs. A non-finite loss raises :class:`DivergenceError`
    before any optimiser step on it.

    :param policy: The policy model to use (MlpPolicy, CnnPolicy, MultiInputPolicy, ...)
    :param env: The environment to learn from (if registered in Gym, can be str)
    :param learning_rate: learning rate for adam optimizer,
        the same learning rate will be used for all networks (Q-Values, Actor and Value function)
        it can be a function of the current progress remaining (from 1 to 0)
    :param buffer_size: size of the replay buffer
    :param learning_starts: how many steps of the model to collect transitions for before learning starts
    :param batch_size: Minibatch size for each gradient update
    :param tau: the soft update coefficient ("Polyak update", between 0 and 1)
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
        The target's standard deviation is then discounted by γ^n as well.
    :param ent_coef: Entropy regularization coefficient α. Fixed by default, as in the thesis
        (Table 3.2: 0.2, 0.05 for Humanoid). Set it to 'auto' to learn it automatically
        (and 'auto_0.1' for using 0.1 as initial value)
    :param target_update_interval: update the target network every ``target_network_update_freq``
        gradient steps.
    :param target_entropy: target entropy when learning ``ent_coef`` (``ent_coef = 'auto'``)
    :param distributional: Gaussian return-distribution critics and the energy-distance loss
        (C-DSAC). ``False`` gives SAC built from this code: scalar critics with last hidden
        layer 256 (unless ``policy_kwargs["net_arch"]`` says otherwise) and the squared-error loss.
    :param cramer: How the energy distance is evaluated: ``"closed"`` (exact closed form,
        :func:`agents.cdsac.losses.cramer_gaussian`) or ``"grid"`` (numerical integration as in the
        thesis's implementation, :func:`agents.cdsac.losses.cramer_gaussian_grid`). Ignored when
        ``distributional=False``.
    :param sigma_min: Lower bound σ_min of the critics' standard deviation (Table 3.1: 0.01). The critic
        outputs σ = min(σ_min + softplus(x), σ_max) of its raw output x (see
        :class:`agents.cdsac.policies.Critic`; the thesis does not say how the bounds are enforced).
    :param sigma_max: Upper bound σ_max of the critics' standard deviation (Table 3.1: 1000)
    :param grid_points: Number of grid points of ``cramer="grid"`` (Table 3.1: 31)
    :param grid_bound: Half-width of the grid in standard deviations of ``cramer="grid"``
        (Table 3.1: 15)
    :param psi_sample_size: How many recent (σ, Ψ) pairs of training batches to keep in
        :attr:`psi_samples` (0 keeps none)
    :param implementation: Kernels of the dense layers (actor and critics, training and prediction):
        ``"eager"``, PyTorch's own (its BLAS library: the step of the committed chapter 3 records), or
        ``"onednn"``, the same arithmetic through oneDNN's matrix products (:mod:`agents.onednn`; faster
        on a CPU, results equal to float32 rounding). ``None``: ``"onednn"`` on a CPU that has it,
        ``"eager"`` elsewhere. A model saved before this option existed loads as ``"eager"``, so that a
        run resumed from its checkpoint goes on with the kernels it started with. Not a hyperparameter:
        the harness records it beside a job's config, outside its hash.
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
        :class:`agents.cdsac.policies.CDSACPolicy` (``distributional``, ``sigma_min`` and
        ``sigma_max`` are passed on from the arguments above)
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
    policy: CDSACPolicy
    actor: Actor
    critic: Critic
    critic_target: Critic

    def __init__(
        self,
        policy: str | type[CDSACPolicy],
        env: GymEnv | str,
        learning_rate: float | Schedule = 3e-4,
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
        ent_coef: str | float = 0.2,
        target_update_interval: int = 1,
        target_entropy: str | float = "auto",
        distributional: bool = True,
        cramer: str = "closed",
        sigma_min: float = SIGMA_MIN,
        sigma_max: float = SIGMA_MAX,
        grid_points: int = 31,
        grid_bound: float = 15.0,
        psi_sample_size: int = 4096,
        implementation: str | None = None,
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
        check_cramer_arguments(cramer, sigma_min, sigma_max, grid_points, grid_bound, psi_sample_size)
        check_ent_coef(ent_coef)
        policy_kwargs = critic_policy_kwargs(policy_kwargs, distributional, sigma_min, sigma_max)

        super().__init__(
            policy,  # type: ignore[arg-type]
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
            ent_coef=ent_coef,
            target_update_interval=target_update_interval,
            target_entropy=target_entropy,
            use_sde=use_sde,
            sde_sample_freq=sde_sample_freq,
            use_sde_at_warmup=use_sde_at_warmup,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            policy_kwargs=policy_kwargs,
            verbose=verbose,
            seed=seed,
            device=device,
            _init_setup_model=False,
        )

        self.distributional = bool(distributional)
        self.cramer = cramer
        self.sigma_min = float(sigma_min)
        self.sigma_max = float(sigma_max)
        self.grid_points = int(grid_points)
        self.grid_bound = float(grid_bound)
        self.psi_sample_size = int(psi_sample_size)
        self._psi_samples: deque[th.Tensor] = deque()
        if implementation is None:
            # SB3's load() builds the model with _init_setup_model=False and then sets the saved
            # attributes: a model saved without ``implementation`` keeps "eager", its kernels.
            implementation = onednn.default_implementation(self.device) if _init_setup_model else "eager"
        onednn.check_implementation(implementation, self.device)
        self.implementation = implementation

        if _init_setup_model:
            self._setup_model()

    @staticmethod
    def default_implementation(device: th.device | str = "cpu") -> str:
        """The ``implementation`` a new model on ``device`` gets when none is given."""
        return onednn.default_implementation(th.device(device))

    def _setup_model(self) -> None:
        super()._setup_model()
        if self.cramer == "closed":
            self.cramer_loss: Callable[..., th.Tensor] = cramer_gaussian_fast
        else:
            self.cramer_loss = functools.partial(
                cramer_gaussian_grid_unchecked, n_points=self.grid_points, bound=self.grid_bound
            )
        self._psi_samples = deque(maxlen=math.ceil(self.psi_sample_size / (PSI_ROWS_PER_STEP * self.critic.n_critics)))
        if self.implementation == "onednn" and onednn.default_implementation(self.device) != "onednn":
            # a model saved on a CPU, loaded onto another device: the same arithmetic in PyTorch's kernels
            warnings.warn(f"implementation 'onednn' cannot run on {self.device}: using 'eager'", stacklevel=2)
            self.implementation = "eager"
        onednn.use_onednn(self.policy, self.implementation == "onednn")

    def train(self, gradient_steps: int, batch_size: int = 64) -> None:
        """SB3's ``SAC.train()`` (stable_baselines3/sac/sac.py) with C-DSAC's critic, Algorithm 3.1.

        Every line not marked ``# C-DSAC:`` follows ``SAC.train()`` line by line. The marked lines are the
        departures: the critics return a mean and a std, the target is a distribution
        (:meth:`_target_distribution`, (3.5)), the critic loss the energy distance to it (:meth:`_critic_loss`,
        (3.9)), σ and Ψ are recorded, a non-finite loss stops the run, and the actor's backward pass stops at
        the actor. SAC's entropy-coefficient step is :meth:`_ent_coef_step`, its lines unchanged.
        """
        # Switch to train mode (this affects batch norm / dropout)
        self.policy.set_training_mode(True)
        # Update optimizers learning rate
        optimizers = [self.actor.optimizer, self.critic.optimizer]
        if self.ent_coef_optimizer is not None:
            optimizers += [self.ent_coef_optimizer]

        # Update learning rate according to lr schedule
        self._update_learning_rate(optimizers)

        ent_coef_losses, ent_coefs = [], []
        actor_losses, critic_losses = [], []
        critic_stds, psi_abs = [], []  # C-DSAC: Ψ diagnostics

        for gradient_step in range(gradient_steps):
            # Sample replay buffer
            replay_data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)  # type: ignore[union-attr]
            # For n-step replay, discount factor is gamma**n_steps (when no early termination)
            discounts = replay_data.discounts if replay_data.discounts is not None else self.gamma

            # We need to sample because `log_std` may have changed between two gradient steps
            if self.use_sde:
                self.actor.reset_noise()

            # Action by the current actor for the sampled state
            actions_pi, log_prob = self.actor.action_log_prob(replay_data.observations)
            log_prob = log_prob.reshape(-1, 1)

            # C-DSAC: SAC's lines, unchanged, in a method of their own (keeps train() under 100 lines)
            ent_coef = self._ent_coef_step(log_prob, ent_coef_losses, ent_coefs)

            # C-DSAC: the target law r + γZ̄ (3.5), a mean and a std, where SAC has the target Q-values
            target_q_values, target_sigmas = self._target_distribution(replay_data, ent_coef, discounts)

            # Get current Q-values estimates for each critic network
            # using action from the replay buffer
            current_z = self.critic(replay_data.observations, replay_data.actions)  # C-DSAC: batch x critics x (mean, std)
            current_q_values = current_z[:, :, 0]  # C-DSAC: the means

            # Compute critic loss
            # C-DSAC: the energy distance (3.9) to the target law, where SAC has the MSE to the target Q-values
            critic_loss = self._critic_loss(current_z, current_q_values, target_q_values, target_sigmas)
            assert isinstance(critic_loss, th.Tensor)  # for type checker
            critic_losses.append(critic_loss.item())  # type: ignore[union-attr]
            self._raise_if_diverged("critic", critic_losses[-1], gradient_step)  # C-DSAC: stop on a non-finite loss

            # Optimize the critic
            self.critic.optimizer.zero_grad()
            critic_loss.backward()
            self.critic.optimizer.step()

            if self.distributional:  # C-DSAC: σ and Ψ of the batch (Proposition 3.10)
                critic_std, mean_abs_psi = self._record_psi(current_z, current_q_values, target_q_values, target_sigmas)
                critic_stds.append(critic_std)
                psi_abs.append(mean_abs_psi)

            # Compute actor loss
            # Alternative: actor_loss = th.mean(log_prob - qf1_pi)
            # Min over all critic networks
            q_values_pi = self.critic(replay_data.observations, actions_pi)[:, :, 0]  # C-DSAC: of their means
            min_qf_pi, _ = th.min(q_values_pi, dim=1, keepdim=True)
            actor_loss = (ent_coef * log_prob - min_qf_pi).mean()
            actor_losses.append(actor_loss.item())
            self._raise_if_diverged("actor", actor_losses[-1], gradient_step)  # C-DSAC: stop on a non-finite loss

            # Optimize the actor
            self.actor.optimizer.zero_grad()
            # C-DSAC: into the actor only: the critics' weight gradients would be computed and then discarded
            actor_loss.backward(inputs=list(self.actor.parameters()))
            self.actor.optimizer.step()

            # Update target networks
            if gradient_step % self.target_update_interval == 0:
                polyak_update(self.critic.parameters(), self.critic_target.parameters(), self.tau)
                # Copy running stats, see GH issue #996
                polyak_update(self.batch_norm_stats, self.batch_norm_stats_target, 1.0)

        self._n_updates += gradient_steps

        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        self.logger.record("train/ent_coef", np.mean(ent_coefs))
        self.logger.record("train/actor_loss", np.mean(actor_losses))
        self.logger.record("train/critic_loss", np.mean(critic_losses))
        if len(ent_coef_losses) > 0:
            self.logger.record("train/ent_coef_loss", np.mean(ent_coef_losses))
        if len(critic_stds) > 0:  # C-DSAC: Ψ diagnostics
            self.logger.record("train/critic_std", th.stack(critic_stds).mean().item())
            self.logger.record("train/psi_abs", th.stack(psi_abs).mean().item())

    def _ent_coef_step(self, log_prob: th.Tensor, ent_coef_losses: list[float], ent_coefs: list[float]) -> th.Tensor:
        """The entropy coefficient of this gradient step, after a step of its optimiser when it is learnt:
        ``SAC.train()``'s lines, unchanged."""
        ent_coef_loss = None
        if self.ent_coef_optimizer is not None and self.log_ent_coef is not None:
            # Important: detach the variable from the graph
            # so we don't change it with other losses
            # see https://github.com/rail-berkeley/softlearning/issues/60
            ent_coef = th.exp(self.log_ent_coef.detach())
            assert isinstance(self.target_entropy, float)
            ent_coef_loss = -(self.log_ent_coef * (log_prob + self.target_entropy).detach()).mean()
            ent_coef_losses.append(ent_coef_loss.item())
        else:
            ent_coef = self.ent_coef_tensor

        ent_coefs.append(ent_coef.item())

        # Optimize entropy coefficient, also called
        # entropy temperature or alpha in the paper
        if ent_coef_loss is not None and self.ent_coef_optimizer is not None:
            self.ent_coef_optimizer.zero_grad()
            ent_coef_loss.backward()
            self.ent_coef_optimizer.step()
        return ent_coef

    @th.no_grad()
    def _target_distribution(self, replay_data, ent_coef: th.Tensor, discounts) -> tuple[th.Tensor, th.Tensor]:
        """Mean and std of the target law r + γZ̄ (3.5), each (batch, 1): ``SAC.train()``'s target block with
        the departures marked."""
        # Select action according to policy
        next_actions, next_log_prob = self.actor.action_log_prob(replay_data.next_observations)
        # C-DSAC: the next return distributions, batch x critics x (mean, std)
        next_z = self.critic_target(replay_data.next_observations, next_actions)
        # C-DSAC: clipped double-Q: the whole distribution of the critic target with the smaller mean
        min_critic = next_z[:, :, :1].argmin(dim=1, keepdim=True)
        next_z = next_z.gather(1, min_critic.expand(-1, -1, next_z.shape[2])).squeeze(1)
        next_q_values, next_sigmas = next_z[:, :1], next_z[:, 1:]
        # add entropy term
        next_q_values = next_q_values - ent_coef * next_log_prob.reshape(-1, 1)
        # td error + entropy term
        target_q_values = replay_data.rewards + (1 - replay_data.dones) * discounts * next_q_values
        # C-DSAC: the target law's std scales by γ (γ^n for n-step replay), 0 at terminal states
        target_sigmas = (1 - replay_data.dones) * discounts * next_sigmas
        return target_q_values, target_sigmas

    def _critic_loss(self, current_z: th.Tensor, current_q_values: th.Tensor, target_q_values: th.Tensor,
                     target_sigmas: th.Tensor) -> th.Tensor:
        """The energy distance (3.9) to the target law, mean over batch and critics; with
        ``distributional=False``, SAC's loss (0.5 x the sum of the critics' MSEs to the target mean)."""
        if self.distributional:
            # Keeps ∂loss/∂Q, from which the gradient weights Ψ of Proposition 3.10 follow
            current_q_values.retain_grad()
            return self.cramer_loss(current_q_values, current_z[:, :, 1], target_q_values, target_sigmas).mean()
        return 0.5 * sum(F.mse_loss(current_q, target_q_values) for current_q in current_q_values.split(1, dim=1))

    def _raise_if_diverged(self, name: str, loss: float, gradient_step: int) -> None:
        # Checked before the optimiser step, so the parameters stay those of the last finite loss.
        if not math.isfinite(loss):
            raise DivergenceError(
                f"C-DSAC diverged at step {self.num_timesteps}: {name} loss is {loss} "
                f"(gradient update {self._n_updates + gradient_step + 1})"
            )

    def _record_psi(
        self, current_z: th.Tensor, current_q_values: th.Tensor, target_q_values: th.Tensor, target_sigmas: th.Tensor
    ) -> tuple[th.Tensor, th.Tensor]:
        """Mean σ and mean |Ψ| of a batch after the critic's backward pass, keeping a few (σ, Ψ) rows."""
        # Ψ = ∂d_e/∂Q per sample and critic; the loss averages numel() of them
        psi = current_q_values.grad * current_q_values.numel()
        sigmas = current_z[:, :, 1].detach()
        if self.psi_sample_size > 0:
            # Batch rows are drawn uniformly from the buffer, so the first rows are a uniform sample.
            rows = slice(0, PSI_ROWS_PER_STEP)
            columns = (sigmas, psi, current_q_values.detach() - target_q_values, target_sigmas.expand_as(psi))
            self._psi_samples.append(th.stack([c[rows].flatten() for c in columns], dim=1))
        return sigmas.mean(), psi.abs().mean()

    @property
    def psi_samples(self) -> np.ndarray:
        """Recent samples from training batches, shape (n, 4), oldest first, columns
        (σ, Ψ, Q - Q′, σ′): a critic's predicted standard deviation σ and mean Q at a replayed (s, a),
        the gradient weight Ψ = ∂d_e/∂Q of its energy-distance loss (Proposition 3.10), the mean's
        error against the target's mean Q′ and the target's standard deviation σ′. For plotting |Ψ|
        against σ beside the analytic Ψ = 2Φ((Q - Q′)/√(σ² + σ′²)) - 1.
        At most ``psi_sample_size`` rows (none with ``distributional=False``).
        """
        if len(self._psi_samples) == 0:
            return np.empty((0, 4), dtype=np.float32)
        return th.cat(tuple(self._psi_samples)).cpu().numpy()[-self.psi_sample_size :]

    def critic_estimate(self, observations: th.Tensor, actions: th.Tensor) -> th.Tensor:
        """Q(s, a) as C-DSAC's target reads its critics: the smaller of their means, shape (batch,).
        ``actions`` in the policy's [-1, 1] space, as the critic takes them."""
        return smaller_critic_mean(self, observations, actions)

    def learn(
        self: SelfCDSAC,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 4,
        tb_log_name: str = "CDSAC",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfCDSAC:
        return super().learn(
            total_timesteps=total_timesteps,
            callback=callback,
            log_interval=log_interval,
            tb_log_name=tb_log_name,
            reset_num_timesteps=reset_num_timesteps,
            progress_bar=progress_bar,
        )

    def _excluded_save_params(self) -> list[str]:
        # SAC's aliases, and the loss function (rebuilt from `cramer`) and the Ψ diagnostics
        return super()._excluded_save_params() + ["cramer_loss", "_psi_samples"]  # noqa: RUF005
