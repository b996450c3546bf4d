"""The algorithms a chapter config can name, and the translation of YAML values into SB3 arguments."""

from __future__ import annotations

import copy
import importlib
import inspect
from collections.abc import Callable
from typing import Any

from harness.errors import ConfigError, unknown

# name -> "module:Class". Imported lazily: listing algorithms must not import torch.
ALGORITHMS: dict[str, str] = {
    "sac": "stable_baselines3:SAC",
    "td3": "stable_baselines3:TD3",
    "ddpg": "stable_baselines3:DDPG",
    "ppo": "stable_baselines3:PPO",
    "tqc": "sb3_contrib:TQC",
    "cdsac": "agents.cdsac:CDSAC",
    "crossq": "sb3_contrib:CrossQ",
    "dsact": "agents.dsact:DSACT",
    "sql": "agents.sql:SQL",
}
# Arguments the harness sets itself for every job.
RESERVED = {"policy", "env", "seed", "verbose", "device", "_init_setup_model", "tensorboard_log"}
# YAML-level keys translated before the constructor sees them.
ACTIVATIONS = {"relu": "ReLU", "tanh": "Tanh", "elu": "ELU", "leaky_relu": "LeakyReLU", "gelu": "GELU"}
NOISE_TYPES = ("normal", "ornstein-uhlenbeck")




def _positive_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and v > 0


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _train_freq(v: Any) -> bool:
    # SB3: n env steps, or [n, "step" | "episode"]
    return _positive_int(v) or (isinstance(v, list) and len(v) == 2 and _positive_int(v[0]) and v[1] in ("step", "episode"))


# Values every algorithm that takes them shares, checked when a config is loaded so that a bad one
# is an error of --dry-run rather than of every job; an algorithm's own arguments (ent_coef, C-DSAC's
# sigma bounds, ...) are left to its constructor.
SHARED_VALUES: dict[str, tuple[Callable[[Any], bool], str]] = {
    "learning_rate": (lambda v: _number(v) and v > 0, "a number > 0"),
    "gamma": (lambda v: _number(v) and 0 < v <= 1, "a number in (0, 1]"),
    "tau": (lambda v: _number(v) and 0 < v <= 1, "a number in (0, 1]"),
    "gae_lambda": (lambda v: _number(v) and 0 < v <= 1, "a number in (0, 1]"),
    "batch_size": (_positive_int, "a positive integer"),
    "buffer_size": (_positive_int, "a positive integer"),
    "n_steps": (_positive_int, "a positive integer"),
    "n_epochs": (_positive_int, "a positive integer"),
    "policy_delay": (_positive_int, "a positive integer"),
    "target_update_interval": (_positive_int, "a positive integer"),
    "learning_starts": (lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= 0, "an integer >= 0"),
    "gradient_steps": (lambda v: _positive_int(v) or v == -1, "a positive integer, or -1 (as many as env steps)"),
    "train_freq": (_train_freq, "a positive integer or [n, step|episode]"),
}


def known_algorithms() -> list[str]:
    return list(ALGORITHMS)


def import_object(path: str) -> Any:
    """``package.module:attr`` or ``package.module.attr`` → the object."""
    if ":" in path:
        module, attr = path.split(":", 1)
    else:
        module, attr = path.rsplit(".", 1)
    return getattr(importlib.import_module(module), attr)


def constructor_params(cls: type) -> set[str]:
    """Keyword arguments of ``cls``'s constructor, following ``**kwargs`` up the class hierarchy."""
    params: set[str] = set()
    for klass in inspect.getmro(cls):
        if "__init__" in vars(klass):
            sig = inspect.signature(klass.__init__)
            params |= {n for n, p in sig.parameters.items() if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)}
            if not any(p.kind == p.VAR_KEYWORD for p in sig.parameters.values()):
                break
    return params - {"self"}


def algorithm_class(name: str) -> type:
    if name not in ALGORITHMS:
        raise unknown("algorithm", name, known_algorithms())
    return import_object(ALGORITHMS[name])


def is_off_policy(name: str) -> bool:
    # SB3 imports torch: deferred so that loading a config or listing algorithms stays fast.
    from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

    return issubclass(algorithm_class(name), OffPolicyAlgorithm)


def check_hyperparams(algo: str, hyperparams: dict[str, Any], where: str) -> None:
    """Raise if a hyperparameter is not an argument of the algorithm's constructor, or if a value
    of :data:`SHARED_VALUES` is out of its range."""
    if not isinstance(hyperparams, dict):
        raise ConfigError(f"{where}: hyperparams must be a mapping, got {type(hyperparams).__name__}")
    try:
        accepted = constructor_params(algorithm_class(algo))
    except ImportError as exc:  # the class's package is missing: report, don't guess
        raise ConfigError(f"{where}: cannot import algorithm {algo!r} ({exc})") from None
    accepted = accepted - RESERVED
    for key in hyperparams:
        if key not in accepted:
            raise unknown(f"hyperparameter of {algo} in {where}:", key, sorted(accepted))
        if key in SHARED_VALUES and not SHARED_VALUES[key][0](hyperparams[key]):
            raise ConfigError(f"{where}: {key} must be {SHARED_VALUES[key][1]}, got {hyperparams[key]!r}")
    noise = hyperparams.get("action_noise")
    if noise is not None:
        if not isinstance(noise, dict) or set(noise) - {"type", "sigma"} or noise.get("type") not in NOISE_TYPES:
            raise ConfigError(f"{where}: action_noise must be {{type: normal|ornstein-uhlenbeck, sigma: float}}, got {noise!r}")
        if not _number_or_list(noise.get("sigma"), lambda v: v > 0):
            raise ConfigError(f"{where}: action_noise.sigma must be a number > 0 or a list of them (one per action "
                              f"dimension), got {noise.get('sigma')!r}")
    log_std = (hyperparams.get("policy_kwargs") or {}).get("log_std_init")
    if log_std is not None and not _number_or_list(log_std, lambda v: True):
        raise ConfigError(f"{where}: policy_kwargs.log_std_init must be a number or a list of numbers (one per action "
                          f"dimension), got {log_std!r}")
    act = (hyperparams.get("policy_kwargs") or {}).get("activation_fn")
    if act is not None and act not in ACTIVATIONS:
        raise unknown(f"activation_fn in {where}:", act, list(ACTIVATIONS))


def _number_or_list(v: Any, ok: Callable[[float], bool]) -> bool:
    """A number, or a non-empty list of numbers, each passing ``ok``."""
    values = v if isinstance(v, list) else [v]
    return bool(values) and all(_number(x) and ok(x) for x in values)


def per_dimension(value: Any, action_dim: int, name: str) -> list[float]:
    """A number or a list with one value per action dimension → ``action_dim`` floats (a list of another
    length is an error naming both lengths)."""
    if isinstance(value, list):
        if len(value) != action_dim:
            raise ConfigError(f"{name} has {len(value)} values {value!r}, but the env's action space has {action_dim} "
                              f"dimensions: give one number, or one per dimension")
        return [float(x) for x in value]
    return [float(value)] * action_dim


def build_kwargs(hyperparams: dict[str, Any], action_dim: int) -> dict[str, Any]:
    """YAML hyperparameters → constructor keyword arguments (noise objects, activation classes, tuples).

    Per action dimension (issue 37's H2): TD3's ``action_noise.sigma`` and PPO's
    ``policy_kwargs.log_std_init`` may be lists with one value per action dimension; the list form of
    ``log_std_init`` becomes a tensor, which SB3's Gaussian policy multiplies into its initial ``log_std``."""
    # torch and SB3 only when a job builds its model, not when a config is loaded.
    import numpy as np
    import torch
    import torch.nn as nn
    from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise

    kwargs = copy.deepcopy(hyperparams)
    noise = kwargs.pop("action_noise", None)
    if noise is not None:
        cls = NormalActionNoise if noise["type"] == "normal" else OrnsteinUhlenbeckActionNoise
        sigma = np.array(per_dimension(noise["sigma"], action_dim, "action_noise.sigma"))
        kwargs["action_noise"] = cls(mean=np.zeros(action_dim), sigma=sigma)
    policy_kwargs = kwargs.get("policy_kwargs")
    if policy_kwargs and "activation_fn" in policy_kwargs:
        policy_kwargs["activation_fn"] = getattr(nn, ACTIVATIONS[policy_kwargs["activation_fn"]])
    if policy_kwargs and isinstance(policy_kwargs.get("log_std_init"), list):
        values = per_dimension(policy_kwargs["log_std_init"], action_dim, "policy_kwargs.log_std_init")
        policy_kwargs["log_std_init"] = torch.tensor(values, dtype=torch.float32)
    if isinstance(kwargs.get("train_freq"), list):
        kwargs["train_freq"] = tuple(kwargs["train_freq"])
    return kwargs
