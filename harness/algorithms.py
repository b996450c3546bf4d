"""The algorithms a chapter config can name, and the translation of YAML values into SB3 arguments."""

from __future__ import annotations

import copy
import importlib
import inspect
import math
import re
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
    """A finite int or float (not a boolean, not NaN or an infinity)."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _integer(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _ent_coef(v: Any) -> bool:
    # SB3: a fixed coefficient >= 0, "auto" (learned, starting at 1) or "auto_<initial value > 0>"
    if isinstance(v, str):
        if v == "auto":
            return True
        if v.startswith("auto_"):
            try:
                return math.isfinite(float(v[5:])) and float(v[5:]) > 0
            except ValueError:
                return False
        return False
    return _number(v) and v >= 0


def _net_arch(v: Any) -> bool:
    # SB3: a list of layer sizes, or {pi: [...], vf: [...]} / {pi: [...], qf: [...]}
    def sizes(x):
        return isinstance(x, list) and all(_positive_int(n) for n in x)

    return sizes(v) or (isinstance(v, dict) and bool(v) and set(v) <= {"pi", "vf", "qf"} and all(sizes(x) for x in v.values()))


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
    "ent_coef": (_ent_coef, "a number >= 0, 'auto' or 'auto_<initial value>'"),
    "target_entropy": (lambda v: v == "auto" or _number(v), "a number or 'auto'"),
}
# The same for a policy's arguments (``policy_kwargs``).
POLICY_VALUES: dict[str, tuple[Callable[[Any], bool], str]] = {
    "net_arch": (_net_arch, "a list of positive layer sizes, or {pi: [...], vf: [...]} / {pi: [...], qf: [...]}"),
    "n_critics": (_positive_int, "a positive integer"),
    "n_quantiles": (_positive_int, "a positive integer"),
}
# Arguments the algorithm gives its policy itself: a policy_kwargs entry may not set them.
POLICY_RESERVED = {"observation_space", "action_space", "lr_schedule", "use_sde"}


def known_algorithms() -> list[str]:
    return list(ALGORITHMS)


def import_object(path: str) -> Any:
    """``package.module:attr`` or ``package.module.attr`` → the object."""
    if ":" in path:
        module, attr = path.split(":", 1)
    else:
        module, attr = path.rsplit(".", 1)
    return getattr(importlib.import_module(module), attr)


def constructor_signature(cls: type) -> tuple[dict[str, inspect.Parameter], bool]:
    """The keyword arguments of ``cls``'s constructor (a class, or a function that makes the object),
    following ``**kwargs`` up the class hierarchy, the nearest definition of each first; and whether
    the chain ends in a ``**kwargs`` that takes anything."""
    params: dict[str, inspect.Parameter] = {}
    chain = [k for k in inspect.getmro(cls) if "__init__" in vars(k) and k is not object] if isinstance(cls, type) else [cls]
    for klass in chain:
        sig = inspect.signature(klass.__init__ if isinstance(cls, type) else klass)
        for n, p in sig.parameters.items():
            if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD) and n != "self":
                params.setdefault(n, p)
        if not any(p.kind == p.VAR_KEYWORD for p in sig.parameters.values()):
            return params, False
    return params, True


def constructor_params(cls: type) -> set[str]:
    """Keyword arguments of ``cls``'s constructor, following ``**kwargs`` up the class hierarchy."""
    return set(constructor_signature(cls)[0])


def value_rule(param: inspect.Parameter) -> tuple[Callable[[Any], bool], str] | None:
    """What a YAML value of an argument must be, from its default: a boolean for a boolean default, a
    (finite) number for a number, an integer where the annotation says ``int``; ``None`` when the
    default says nothing (none, ``None``, a string or an object)."""
    d = param.default
    if d is None and _numeric_annotation(param.annotation):
        return (lambda v: v is None or _number(v)), "a finite number or null"
    if d is inspect.Parameter.empty or d is None:
        return None
    if isinstance(d, bool):
        return (lambda v: isinstance(v, bool)), "true or false"
    if isinstance(d, int) and param.annotation in (int, "int"):
        return (lambda v: _integer(v) and math.isfinite(v)), "an integer"
    if isinstance(d, (int, float)):
        return _number, "a finite number"
    return None


def _numeric_annotation(annotation: Any) -> bool:
    """An annotation that admits numbers (and None) only: ``float | None``, ``Optional[int]``, ..."""
    if annotation is inspect.Parameter.empty:
        return False
    names = set(re.findall(r"[A-Za-z_]+", str(annotation))) - {"typing", "Optional", "Union", "None", "NoneType", "class"}
    return bool(names) and names <= {"float", "int"}


def non_finite(value: Any, path: str) -> str | None:
    """The path of a NaN or infinite number inside ``value`` (mappings and lists searched), or ``None``."""
    if isinstance(value, float) and not math.isfinite(value):
        return path
    if isinstance(value, dict):
        items = value.items()
    elif isinstance(value, (list, tuple)):
        items = enumerate(value)
    else:
        return None
    for k, v in items:
        found = non_finite(v, f"{path}.{k}" if isinstance(value, dict) else f"{path}[{k}]")
        if found is not None:
            return found
    return None


def check_arguments(values: dict[str, Any], params: dict[str, inspect.Parameter],
                    rules: dict[str, tuple[Callable[[Any], bool], str]], where: str, prefix: str = "") -> None:
    """Each value against its own rule in ``rules``, else the rule its default gives (:func:`value_rule`)."""
    for key, v in values.items():
        rule = rules.get(key) or (value_rule(params[key]) if key in params else None)
        if rule is not None and not rule[0](v):
            raise ConfigError(f"{where}: {prefix}{key} must be {rule[1]}, got {v!r}")


def algorithm_class(name: str) -> type:
    if name not in ALGORITHMS:
        raise unknown("algorithm", name, known_algorithms())
    return import_object(ALGORITHMS[name])


def is_off_policy(name: str) -> bool:
    # SB3 imports torch: deferred so that loading a config or listing algorithms stays fast.
    from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

    return issubclass(algorithm_class(name), OffPolicyAlgorithm)


def policy_class(algo: str, policy: str) -> type:
    """The policy class ``policy`` names for ``algo``: one of its aliases (such as ``MlpPolicy``), or an import
    path ``module:Class`` (SB3 takes a policy class as well as an alias), which must subclass the class of the
    algorithm's ``MlpPolicy``."""
    cls = algorithm_class(algo)
    if ":" in policy:
        try:
            found = import_object(policy)
        except (ImportError, AttributeError) as exc:
            raise ConfigError(f"policy {policy!r} of {algo}: cannot import it ({exc})") from None
        base = (getattr(cls, "policy_aliases", {}) or {}).get("MlpPolicy")
        if not isinstance(found, type) or (base is not None and not issubclass(found, base)):
            raise ConfigError(f"policy {policy!r} of {algo} must be a subclass of {getattr(base, '__name__', base)}, "
                              f"got {found!r}")
        return found
    aliases = getattr(cls, "policy_aliases", {}) or {}
    if policy not in aliases:
        raise unknown(f"policy of {algo}:", policy, list(aliases))
    return aliases[policy]


def check_hyperparams(algo: str, hyperparams: dict[str, Any], where: str, policy: str = "MlpPolicy") -> None:
    """Raise unless every hyperparameter is an argument of the algorithm's constructor with a value
    it takes: a value of :data:`SHARED_VALUES` in its range, any other by its default's type
    (:func:`value_rule`), no NaN or infinity anywhere; ``policy_kwargs`` likewise against the policy
    class's constructor (:data:`POLICY_VALUES`), ``action_noise`` a known type with a positive sigma."""
    if not isinstance(hyperparams, dict):
        raise ConfigError(f"{where}: hyperparams must be a mapping, got {type(hyperparams).__name__}")
    try:
        params, _ = constructor_signature(algorithm_class(algo))
        policy_cls = policy_class(algo, policy)
    except ImportError as exc:  # the class's package is missing: report, don't guess
        raise ConfigError(f"{where}: cannot import algorithm {algo!r} ({exc})") from None
    accepted = set(params) - RESERVED
    for key in hyperparams:
        if key not in accepted:
            raise unknown(f"hyperparameter of {algo} in {where}:", key, sorted(accepted))
    bad = non_finite(hyperparams, "hyperparams")
    if bad is not None:
        raise ConfigError(f"{where}: {bad[len('hyperparams.'):]} must be a finite number, got {_at(hyperparams, bad)!r}")
    check_arguments({k: v for k, v in hyperparams.items() if k not in ("policy_kwargs", "action_noise")}, params,
                    SHARED_VALUES, where)
    noise = hyperparams.get("action_noise")
    if noise is not None:
        sigma = noise.get("sigma") if isinstance(noise, dict) else None
        if (not isinstance(noise, dict) or set(noise) - {"type", "sigma"} or noise.get("type") not in NOISE_TYPES
                or not (isinstance(sigma, list) or (_number(sigma) and sigma > 0))):
            raise ConfigError(f"{where}: action_noise must be {{type: normal|ornstein-uhlenbeck, sigma: a number > 0}}, got {noise!r}")
        if not _number_or_list(sigma, lambda v: v > 0):  # one per action dimension (issue 37's H2)
            raise ConfigError(f"{where}: action_noise.sigma must be a number > 0 or a list of them (one per action "
                              f"dimension), got {sigma!r}")
    policy_kwargs = hyperparams.get("policy_kwargs")
    if policy_kwargs is None:
        return
    if not isinstance(policy_kwargs, dict):
        raise ConfigError(f"{where}: policy_kwargs must be a mapping, got {policy_kwargs!r}")
    pparams, _ = constructor_signature(policy_cls)
    paccepted = set(pparams) - POLICY_RESERVED
    for key in policy_kwargs:
        if key not in paccepted:
            raise unknown(f"policy_kwargs key of {policy_cls.__name__} ({algo} {policy}) in {where}:", key, sorted(paccepted))
    log_std = policy_kwargs.get("log_std_init")
    if log_std is not None and not _number_or_list(log_std, lambda v: True):
        raise ConfigError(f"{where}: policy_kwargs.log_std_init must be a number or a list of numbers (one per action "
                          f"dimension), got {log_std!r}")
    act = policy_kwargs.get("activation_fn")
    if act is not None and act not in ACTIVATIONS:
        raise unknown(f"activation_fn in {where}:", act, list(ACTIVATIONS))
    check_arguments({k: v for k, v in policy_kwargs.items() if k != "activation_fn" and not (k == "log_std_init" and isinstance(v, list))},
                    pparams, POLICY_VALUES, where, prefix="policy_kwargs.")


def _at(value: Any, path: str) -> Any:
    """The value at a path of :func:`non_finite` (``hyperparams.a.b[0]``)."""
    for part in re.findall(r"\.([^.\[]+)|\[(\d+)\]", path[len("hyperparams"):]):
        value = value[part[0]] if part[0] else value[int(part[1])]
    return value


def implementation_of(algo: str, hyperparams: dict[str, Any]) -> str:
    """The kernels a job of ``algo`` trains with, for its records: the ``implementation`` hyperparameter,
    else the class's default for the CPU (``default_implementation``), else ``"eager"`` (PyTorch's own
    kernels, as SB3's classes and every record made before the choice existed)."""
    value = hyperparams.get("implementation")
    if value is not None:
        return str(value)
    cls = algorithm_class(algo)
    default = getattr(cls, "default_implementation", None)
    if "implementation" in constructor_params(cls) and callable(default):
        return str(default("cpu"))
    return "eager"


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
