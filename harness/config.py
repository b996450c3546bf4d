"""Chapter configs: one YAML file per chapter, with the three profiles, expanded into jobs.

A chapter config (``reproductions/chN/config.yaml``) has these top-level keys:

``chapter``, ``title``
    Names.
``algorithms``
    Name → ``{algo, policy, hyperparams, env_hyperparams, env_kwargs, label, source}``: ``algo`` names a
    class in :data:`harness.algorithms.ALGORITHMS`; ``hyperparams`` are its constructor arguments
    (checked against its signature); ``env_hyperparams`` override them per env; ``env_kwargs`` are
    merged into the kwargs of every env it runs on; ``source`` says where the values come from;
    ``normalize`` (a mapping of SB3 ``VecNormalize`` options, see :data:`NORMALIZE_OPTIONS`) wraps
    its training env in running observation/reward normalisation, as rl-baselines3-zoo's ``normalize``.
``searches``
    Name → a random search over hyperparameters and env kwargs that expands into algorithm entries
    (``<name>_t00``, ...), see :mod:`harness.search`; an experiment may list the search's name.
``envs``
    Env id → ``{kwargs, label, entry_point}``: ``kwargs`` go to ``gymnasium.make``; ``entry_point``
    (``module:Class``) registers an env that gymnasium does not know yet.
``experiments``
    Name → ``{kind, description, algorithms, envs, thesis_ids, profiles}``; ``profiles`` maps
    ``smoke``/``quick``/``medium``/``full`` to the budget (see :data:`RL_PROFILE_KEYS`).
``normalisation``, ``reference``
    Free-form data the chapter's report reads (reference scores, the thesis's numbers).

Every unknown key, algorithm, env or profile is an error that names the value and the accepted
ones; nothing falls back to a silent default.
"""

from __future__ import annotations

import ast
import copy
import dataclasses
import importlib.util
import inspect
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from harness.algorithms import (
    check_arguments,
    check_hyperparams,
    constructor_signature,
    import_object,
    known_algorithms,
    non_finite,
)
from harness.errors import ConfigError, unknown
from harness.identity import config_hash
from harness.search import expand_searches

# medium: one claim decided on a small machine (e.g. chapter 3's Hopper learning speed), run in the
# background over several sessions; only the experiments that define it have it.
PROFILES = ("smoke", "quick", "medium", "full")
KINDS = ("rl", "task")

CHAPTER_KEYS = {"chapter", "title", "algorithms", "envs", "experiments", "normalisation", "reference", "notes", "searches"}
ALGORITHM_KEYS = {"algo", "policy", "hyperparams", "env_hyperparams", "env_kwargs", "label", "source", "entry", "params",
                  "search", "normalize"}
# The options of stable_baselines3's VecNormalize that an algorithm's ``normalize`` may set, with what
# each accepts (norm_obs_keys, for dict observations, is left out: no env of this project has them).
NORMALIZE_OPTIONS: dict[str, str] = {
    "norm_obs": "true or false: normalise observations by their running mean and variance",
    "norm_reward": "true or false: scale rewards by the running variance of the discounted return",
    "clip_obs": "a number > 0: normalised observations are clipped to [-clip_obs, clip_obs]",
    "clip_reward": "a number > 0: normalised rewards are clipped to [-clip_reward, clip_reward]",
    "gamma": "a number in (0, 1]: the discount of the return whose variance scales the rewards",
    "epsilon": "a number > 0: added to the variance before dividing",
}
ENV_KEYS = {"kwargs", "label", "entry_point"}
EXPERIMENT_KEYS = {"kind", "description", "algorithms", "envs", "thesis_ids", "profiles"}

# What a profile of an RL experiment may say, with a check for each value.
RL_PROFILE_KEYS: dict[str, str] = {
    "seeds": "number of seeds (0..n-1) or a list of seeds",
    "total_timesteps": "env steps per run (> 0)",
    "eval_freq": "env steps between evaluations (> 0)",
    "n_eval_episodes": "deterministic episodes per evaluation (> 0)",
    "final_eval_episodes": "episodes to re-evaluate the best model with at the end (>= 0; Table 3.3 uses 100)",
    "checkpoint_freq": "env steps between checkpoints of model and replay buffer (> 0)",
    "max_episode_steps": "optional cap on episode length (> 0), to keep smoke runs short",
    "n_envs": "parallel training envs (DummyVecEnv, > 0)",
    "algorithms": "subset of the experiment's algorithms",
    "envs": "subset of the experiment's envs",
    "hyperparams": "per-algorithm overrides: {algorithm: {param: value}}",
    "policy": "per-algorithm policy overrides: {algorithm: an alias such as MlpPolicy, or 'module:Class'}",
    "torch_threads": "torch threads per job (default 1)",
    "estimated_steps_per_s": "throughput per algorithm for the time estimate: {algorithm: steps/s}",
    "episode_info": "info keys to summarise at each evaluation's episode ends (numbers averaged, strings counted)",
    "eval_hooks": "analyses run at evaluations: ['module:function'], each fn(model, hook_ctx) -> {name: number}",
    "eval_hook_every": "run the eval_hooks at every n-th evaluation (default 1)",
    "eval_env_kwargs": "env kwargs merged over the env's for the evaluation envs only (e.g. a training-only start)",
    "normalize": "per-algorithm VecNormalize options merged over the algorithm's own: {algorithm: {option: value}}",
}
# What a profile of a task experiment (supervised learning, analyses: anything that is one Python
# function per job) may say.
TASK_PROFILE_KEYS: dict[str, str] = {
    "seeds": "number of seeds (0..n-1) or a list of seeds",
    "algorithms": "subset of the experiment's methods",
    "envs": "subset of the experiment's data sets",
    "params": "per-method overrides: {method: {param: value}}",
    "torch_threads": "torch threads per job (default 1)",
    "estimated_seconds": "expected wall time of one job, for the time estimate",
}
_POSITIVE_INT = ("total_timesteps", "eval_freq", "n_eval_episodes", "checkpoint_freq", "max_episode_steps", "n_envs", "torch_threads")

REPRODUCTIONS = Path(__file__).resolve().parents[1] / "reproductions"
# Extra folders holding chapter-like packages (``<dir>/<name>/config.yaml``), separated by ':'.
# Lets users benchmark their own experiments through the same machinery (and the tests use it).
CHAPTERS_ENV = "AZIZ_CHAPTERS"


def chapter_roots() -> list[Path]:
    roots = [REPRODUCTIONS]
    for extra in filter(None, os.environ.get(CHAPTERS_ENV, "").split(os.pathsep)):
        roots.append(Path(extra))
    return roots


def chapter_dir(chapter: str) -> Path:
    for root in chapter_roots():
        if (root / chapter / "config.yaml").exists():
            return root / chapter
    raise unknown("chapter", chapter, chapters())


@dataclass(frozen=True)
class Job:
    """One seeded unit of work: (chapter, experiment, algorithm, env, seed) and its resolved config."""

    chapter: str
    experiment: str
    kind: str
    algorithm: str
    env: str
    seed: int
    profile: str
    config: dict[str, Any] = field(hash=False, compare=False)
    # The profile's estimated_steps_per_s ({algorithm: steps/s}, evaluation included): read by the time
    # estimate only, kept out of the config so that revising an estimate leaves the records' hashes alone.
    estimated_steps_per_s: dict[str, float] = field(default_factory=dict, hash=False, compare=False)

    @property
    def config_hash(self) -> str:
        return config_hash(self.config)

    @property
    def name(self) -> str:
        """Folder name: derived from the identity and the config hash, never from a counter."""
        return f"{self.algorithm}__{self.env}__seed{self.seed}__{self.config_hash}"

    def record_dir(self, results_root: Path) -> Path:
        return Path(results_root) / self.profile / self.chapter / self.experiment / self.name

    @property
    def label(self) -> str:
        return f"{self.chapter}/{self.experiment} {self.algorithm} {self.env} seed {self.seed}"

    def to_dict(self) -> dict[str, Any]:
        return {
            "chapter": self.chapter,
            "experiment": self.experiment,
            "kind": self.kind,
            "algorithm": self.algorithm,
            "env": self.env,
            "seed": self.seed,
            "profile": self.profile,
            "config": self.config,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Job:
        return cls(**d)


def chapters() -> list[str]:
    """Chapters that have a config, in order (``ch3``, ``ch4``, ..., then extra ones)."""
    found: list[str] = []
    for root in chapter_roots():
        pattern = "ch*/config.yaml" if root == REPRODUCTIONS else "*/config.yaml"
        for p in sorted(root.glob(pattern)) if root.is_dir() else []:
            if p.parent.name not in found:
                found.append(p.parent.name)
    return sorted(found, key=lambda c: (not c.startswith("ch"), int("".join(ch for ch in c if ch.isdigit()) or 0), c))


def _check_keys(where: str, got: dict[str, Any], accepted: set[str]) -> None:
    if not isinstance(got, dict):
        raise ConfigError(f"{where} must be a mapping, got {type(got).__name__}")
    for key in got:
        if key not in accepted:
            raise unknown(f"key in {where}:", key, sorted(accepted))


def check_normalize(value: Any, where: str) -> None:
    """An algorithm's ``normalize``: absent, or a mapping of :data:`NORMALIZE_OPTIONS` with valid values."""
    if value is None:
        return
    if not isinstance(value, dict):
        raise ConfigError(f"{where}: normalize must be a mapping of VecNormalize options "
                          f"({', '.join(NORMALIZE_OPTIONS)}), got {value!r}")
    for key, v in value.items():
        if key not in NORMALIZE_OPTIONS:
            raise unknown(f"normalize option of {where}:", key, list(NORMALIZE_OPTIONS))
        number = isinstance(v, (int, float)) and not isinstance(v, bool)
        if key in ("norm_obs", "norm_reward"):
            ok = isinstance(v, bool)
        elif key == "gamma":
            ok = number and 0 < v <= 1
        else:
            ok = number and v > 0 and v != float("inf")
        if not ok:
            raise ConfigError(f"{where}: normalize.{key} must be {NORMALIZE_OPTIONS[key]}; got {v!r}")


def load_chapter(chapter: str, path: Path | None = None) -> dict[str, Any]:
    """Read and validate a chapter's config (``reproductions/<chapter>/config.yaml``)."""
    if path is None:
        known = chapters()
        if chapter not in known:
            raise unknown("chapter", chapter, known)
        path = chapter_dir(chapter) / "config.yaml"
    try:
        with open(path) as fh:
            cfg = yaml.safe_load(fh)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise ConfigError(f"malformed config {str(path)!r}{where}: {getattr(exc, 'problem', exc)}") from None
    except OSError as exc:
        raise ConfigError(f"cannot read config {str(path)!r}: {exc.strerror}") from None
    if not isinstance(cfg, dict):
        raise ConfigError(f"malformed config {str(path)!r}: top level must be a mapping")
    expand_searches(cfg, source=str(path))
    validate_chapter(cfg, source=str(path))
    if cfg["chapter"] != chapter and Path(path).parent.name == chapter:
        raise ConfigError(f"{path}: chapter: {cfg['chapter']!r} is not its folder's name {chapter!r} (records and the "
                          f"report are found by the folder's name; make them the same)")
    return cfg


def validate_chapter(cfg: dict[str, Any], source: str = "config") -> None:
    _check_keys(source, cfg, CHAPTER_KEYS)
    for req in ("chapter", "experiments"):
        if req not in cfg:
            raise ConfigError(f"{source}: missing required key {req!r}")
    algos = cfg.get("algorithms") or {}
    envs = cfg.get("envs") or {}
    for key, value in (("algorithms", algos), ("envs", envs), ("experiments", cfg["experiments"])):
        _check_keys(f"{source}: {key}", value, set(value) if isinstance(value, dict) else set())
    if not isinstance(cfg["chapter"], str) or not cfg["chapter"]:
        raise ConfigError(f"{source}: chapter must be the chapter's name (its folder's), got {cfg['chapter']!r}")
    for name, spec in algos.items():
        _check_keys(f"algorithm {name!r}", spec, ALGORITHM_KEYS)
        if "entry" in spec:  # a task method: one Python function per job
            _check_task_params(spec, spec.get("params") or {}, where=f"method {name!r}")
            continue
        if "algo" not in spec:
            raise ConfigError(f"algorithm {name!r}: missing required key 'algo' (one of: {', '.join(known_algorithms())}) or 'entry'")
        if spec["algo"] not in known_algorithms():
            raise unknown(f"algo of {name!r}:", spec["algo"], known_algorithms())
        policy = spec.get("policy", "MlpPolicy")
        if not isinstance(policy, str):
            raise ConfigError(f"algorithm {name!r}: policy must be a policy name such as 'MlpPolicy', got {policy!r}")
        check_hyperparams(spec["algo"], spec.get("hyperparams") or {}, where=f"algorithm {name!r}", policy=policy)
        if not isinstance(spec.get("env_kwargs") or {}, dict):
            raise ConfigError(f"algorithm {name!r}: env_kwargs must be a mapping (merged into its envs' kwargs), "
                              f"got {spec['env_kwargs']!r}")
        check_normalize(spec.get("normalize"), where=f"algorithm {name!r}")
        for env_id, hp in (spec.get("env_hyperparams") or {}).items():
            if env_id not in envs:
                raise unknown(f"env in env_hyperparams of {name!r}:", env_id, list(envs))
            check_hyperparams(spec["algo"], hp or {}, where=f"algorithm {name!r} on {env_id}", policy=policy)
    for env_id, spec in envs.items():
        _check_keys(f"env {env_id!r}", spec or {}, ENV_KEYS)
    for exp_name, exp in cfg["experiments"].items():
        _check_keys(f"experiment {exp_name!r}", exp, EXPERIMENT_KEYS)
        kind = exp.get("kind", "rl")
        if kind not in KINDS:
            raise unknown(f"kind of experiment {exp_name!r}:", kind, KINDS)
        for a in exp.get("algorithms", []):
            if a not in algos:
                raise unknown(f"algorithm in experiment {exp_name!r}:", a, list(algos))
            if ("entry" in algos[a]) != (kind == "task"):
                raise ConfigError(f"experiment {exp_name!r} is of kind {kind!r} but {a!r} is "
                                  + ("a task method (entry)" if "entry" in algos[a] else "an RL algorithm (algo)"))
        for e in exp.get("envs", []):
            if e not in envs:
                raise unknown(f"env in experiment {exp_name!r}:", e, list(envs))
        if kind == "rl":
            for a in exp.get("algorithms", []):
                for e in exp.get("envs", []):
                    check_env_kwargs(e, envs[e] or {}, algos[a], where=f"experiment {exp_name!r}, algorithm {a!r} on {e}")
        profiles = exp.get("profiles") or {}
        for p, budget in profiles.items():
            if p not in PROFILES:
                raise unknown(f"profile in experiment {exp_name!r}:", p, PROFILES)
            if kind == "task":
                _validate_task_profile(f"{exp_name}.{p}", budget or {}, exp, algos)
            else:
                _validate_rl_profile(f"{exp_name}.{p}", budget or {}, exp, algos)


def _validate_rl_profile(where: str, budget: dict[str, Any], exp: dict[str, Any], algos: dict[str, Any]) -> None:
    _check_keys(f"profile {where}", budget, set(RL_PROFILE_KEYS))
    for key in ("total_timesteps", "eval_freq", "n_eval_episodes", "checkpoint_freq"):
        if key not in budget:
            raise ConfigError(f"profile {where}: missing required key {key!r} ({RL_PROFILE_KEYS[key]})")
    for key in _POSITIVE_INT:
        if key in budget:
            v = budget[key]
            if not isinstance(v, int) or isinstance(v, bool) or v <= 0:
                raise ConfigError(f"profile {where}: {key} must be a positive integer, got {v!r}")
    info = budget.get("episode_info", [])
    if not isinstance(info, list) or not all(isinstance(k, str) for k in info):
        raise ConfigError(f"profile {where}: episode_info must be a list of info keys, got {info!r}")
    hooks = budget.get("eval_hooks", [])
    if not isinstance(hooks, list) or not all(isinstance(h, str) and ":" in h for h in hooks):
        raise ConfigError(f"profile {where}: eval_hooks must be a list of 'module:function', got {hooks!r}")
    for h in hooks:
        try:
            import_object(h)
        except (ImportError, AttributeError) as exc:
            raise ConfigError(f"profile {where}: cannot import eval hook {h!r} ({exc})") from None
    if not isinstance(budget.get("eval_env_kwargs", {}), dict):
        raise ConfigError(f"profile {where}: eval_env_kwargs must be a mapping of env kwargs, got "
                          f"{budget['eval_env_kwargs']!r}")
    every = budget.get("eval_hook_every", 1)
    if not isinstance(every, int) or isinstance(every, bool) or every <= 0:
        raise ConfigError(f"profile {where}: eval_hook_every must be a positive integer, got {every!r}")
    final_episodes = budget.get("final_eval_episodes", 0)
    if not isinstance(final_episodes, int) or isinstance(final_episodes, bool) or final_episodes < 0:
        raise ConfigError(f"profile {where}: final_eval_episodes must be an integer >= 0, got {final_episodes!r}")
    _check_seeds(where, budget.get("seeds", 1))
    for sub, universe in (("algorithms", exp.get("algorithms", [])), ("envs", exp.get("envs", []))):
        for name in budget.get(sub, []) or []:
            if name not in universe:
                raise unknown(f"{sub[:-1]} in profile {where}:", name, universe)
    policies = budget.get("policy") or {}
    if not isinstance(policies, dict):
        raise ConfigError(f"profile {where}: policy must be a mapping {{algorithm: policy}}, got {policies!r}")
    for name, policy in policies.items():
        if name not in exp.get("algorithms", []):
            raise unknown(f"algorithm in policy of profile {where}:", name, exp.get("algorithms", []))
        if not isinstance(policy, str):
            raise ConfigError(f"profile {where}: the policy of {name!r} must be a policy name such as 'MlpPolicy' or "
                              f"'module:Class', got {policy!r}")
        check_hyperparams(algos[name]["algo"], {}, where=f"profile {where}, algorithm {name!r}", policy=policy)
    for name, hp in (budget.get("hyperparams") or {}).items():
        if name not in exp.get("algorithms", []):
            raise unknown(f"algorithm in hyperparams of profile {where}:", name, exp.get("algorithms", []))
        check_hyperparams(algos[name]["algo"], hp or {}, where=f"profile {where}, algorithm {name!r}",
                          policy=policies.get(name, algos[name].get("policy", "MlpPolicy")))
    for name, norm in (budget.get("normalize") or {}).items():
        if name not in exp.get("algorithms", []):
            raise unknown(f"algorithm in normalize of profile {where}:", name, exp.get("algorithms", []))
        check_normalize(norm, where=f"profile {where}, algorithm {name!r}")


MAX_SEED = 2**32 - 1  # NumPy's and gymnasium's seeds are 32-bit


def _check_seeds(where: str, seeds: Any) -> None:
    if isinstance(seeds, bool) or not (
        (isinstance(seeds, int) and 0 < seeds <= MAX_SEED + 1)
        or (isinstance(seeds, list) and seeds and all(isinstance(s, int) and not isinstance(s, bool) for s in seeds))
    ):
        raise ConfigError(f"profile {where}: seeds must be a positive count or a non-empty list of integers in 0..{MAX_SEED}, "
                          f"got {seeds!r}")
    if isinstance(seeds, list):
        for s in seeds:
            if not 0 <= s <= MAX_SEED:
                raise ConfigError(f"profile {where}: seed {s} is outside 0..{MAX_SEED} (2**32 - 1)")
        dupes = sorted({s for s in seeds if seeds.count(s) > 1})
        if dupes:
            raise ConfigError(f"profile {where}: seeds must differ from each other; {', '.join(map(str, dupes))} "
                              f"listed more than once in {seeds!r}")


# What gymnasium.make takes itself, beside the env constructor's arguments.
MAKE_KWARGS = {"render_mode", "disable_env_checker", "autoreset"}
_ENV_PARAMS: dict[tuple[str, str | None], tuple[dict[str, Any], bool] | None] = {}


def _env_params(env_id: str, entry_point: str | None) -> tuple[dict[str, Any], bool] | None:
    """The constructor arguments of the env ``env_id`` makes (see
    :func:`harness.algorithms.constructor_signature`), or ``None`` when its class cannot be found
    without making it."""
    key = (env_id, entry_point)
    if key not in _ENV_PARAMS:
        import gymnasium as gym

        import envs  # noqa: F401  registers the project's own environments

        ep = entry_point or (gym.registry[env_id].entry_point if env_id in gym.registry else None)
        try:
            if isinstance(ep, str) and ep.split(":")[0].split(".")[0] in SOURCE_READ_PACKAGES:
                _ENV_PARAMS[key] = _signature_from_source(ep)
            else:
                target = import_object(ep) if isinstance(ep, str) else ep
                _ENV_PARAMS[key] = constructor_signature(target) if callable(target) else None
        except (ImportError, AttributeError, ValueError, TypeError, OSError, SyntaxError):
            _ENV_PARAMS[key] = None
    return _ENV_PARAMS[key]


# Packages whose env classes are read from their source instead of imported: the project's own, whose
# Panda envs import PyBullet (seconds, and a banner on the terminal) on import.
SOURCE_READ_PACKAGES = ("envs", "tests")


def _signature_from_source(entry_point: str) -> tuple[dict[str, inspect.Parameter], bool] | None:
    """:func:`harness.algorithms.constructor_signature` of ``module:Class`` read from the module's
    source, without importing it: the ``__init__`` arguments of the class and, through ``**kwargs``,
    of its bases in the same module. Defaults that are not literals say nothing (no rule); a base
    outside the module leaves the signature open-ended."""
    module, _, name = entry_point.partition(":")
    spec = importlib.util.find_spec(module)
    if spec is None or not spec.origin:
        return None
    tree = ast.parse(Path(spec.origin).read_text())
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    if name not in classes:
        return None
    params: dict[str, inspect.Parameter] = {}
    while name in classes:
        node = classes[name]
        init = next((f for f in node.body if isinstance(f, ast.FunctionDef) and f.name == "__init__"), None)
        bases = [b.id for b in node.bases if isinstance(b, ast.Name)]
        if init is not None:
            a = init.args
            positional = a.posonlyargs + a.args
            defaults = [None] * (len(positional) - len(a.defaults)) + list(a.defaults)
            for arg, default in [*zip(positional, defaults), *zip(a.kwonlyargs, a.kw_defaults)]:
                if arg.arg == "self" or arg.arg in params:
                    continue
                try:
                    value = ast.literal_eval(default) if default is not None else inspect.Parameter.empty
                except ValueError:
                    value = inspect.Parameter.empty
                annotation = ast.unparse(arg.annotation) if arg.annotation is not None else inspect.Parameter.empty
                params[arg.arg] = inspect.Parameter(arg.arg, inspect.Parameter.KEYWORD_ONLY, default=value, annotation=annotation)
            if a.kwarg is None:
                return params, False
        name = bases[0] if bases else ""
    return params, True


def check_env_kwargs(env_id: str, env_spec: dict[str, Any], algo_spec: dict[str, Any], where: str) -> None:
    """The kwargs an RL job gives ``gymnasium.make`` (the env's ``kwargs`` with the algorithm's
    ``env_kwargs`` merged in): every key an argument of the env's constructor, no NaN or infinity."""
    kwargs = merge_kwargs(env_spec.get("kwargs") or {}, algo_spec.get("env_kwargs") or {})
    bad = non_finite(kwargs, "env_kwargs")
    if bad is not None:
        raise ConfigError(f"{where}: {bad} must be a finite number")
    found = _env_params(env_id, env_spec.get("entry_point"))
    if found is None:
        return
    params, open_ended = found
    if open_ended:
        return
    accepted = sorted(set(params) | MAKE_KWARGS)
    for key in kwargs:
        if key not in accepted:
            raise unknown(f"env kwarg of {env_id} in {where}:", key, accepted)
    check_arguments(kwargs, params, {}, where, prefix="env_kwargs.")


def _check_task_params(spec: dict[str, Any], params: dict[str, Any], where: str) -> None:
    """Check a method's params against the dataclass its entry function declares (``params_class``)."""
    entry = spec.get("entry")
    if not isinstance(entry, str) or ":" not in entry:
        raise ConfigError(f"{where}: entry must be 'module:function', got {entry!r}")
    if not isinstance(params, dict):
        raise ConfigError(f"{where}: params must be a mapping, got {type(params).__name__}")
    try:
        fn = import_object(entry)
    except (ImportError, AttributeError) as exc:
        raise ConfigError(f"{where}: cannot import entry {entry!r} ({exc})") from None
    cls = getattr(fn, "params_class", None)
    if cls is not None:
        accepted = [f.name for f in dataclasses.fields(cls)]
        for key in params:
            if key not in accepted:
                raise unknown(f"param of {where}:", key, accepted)
        try:  # the values too (the dataclass's own checks), so that bad input is an error now, not a failed job
            cls(**params)
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"{where}: {exc}") from None


def _validate_task_profile(where: str, budget: dict[str, Any], exp: dict[str, Any], algos: dict[str, Any]) -> None:
    _check_keys(f"profile {where}", budget, set(TASK_PROFILE_KEYS))
    _check_seeds(where, budget.get("seeds", 1))
    for sub, universe in (("algorithms", exp.get("algorithms", [])), ("envs", exp.get("envs", []))):
        for name in budget.get(sub, []) or []:
            if name not in universe:
                raise unknown(f"{sub[:-1]} in profile {where}:", name, universe)
    for name, params in (budget.get("params") or {}).items():
        if name not in exp.get("algorithms", []):
            raise unknown(f"method in params of profile {where}:", name, exp.get("algorithms", []))
        merged = {**(algos[name].get("params") or {}), **(params or {})}
        _check_task_params(algos[name], merged, where=f"profile {where}, method {name!r}")
    seconds = budget.get("estimated_seconds")
    if seconds is not None and (isinstance(seconds, bool) or not isinstance(seconds, (int, float)) or seconds <= 0):
        raise ConfigError(f"profile {where}: estimated_seconds must be a positive number, got {seconds!r}")


def merge_kwargs(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """A deep copy of ``base`` with ``over`` merged in, mapping into mapping (an algorithm's
    ``env_kwargs`` into its env's ``kwargs``, e.g. one reward weight of a ``shaped`` mapping)."""
    out = copy.deepcopy(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge_kwargs(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def seeds_of(budget: dict[str, Any]) -> list[int]:
    seeds = budget.get("seeds", 1)
    return list(range(seeds)) if isinstance(seeds, int) else list(seeds)


def resolve_jobs(chapter_cfg: dict[str, Any], experiment: str, profile: str) -> list[Job]:
    """Expand one experiment at one profile into its jobs (algorithm × env × seed)."""
    if profile not in PROFILES:
        raise unknown("profile", profile, PROFILES)
    chapter = chapter_cfg["chapter"]
    exps = chapter_cfg["experiments"]
    if experiment not in exps:
        raise unknown(f"experiment of {chapter}:", experiment, list(exps))
    exp = exps[experiment]
    profiles = exp.get("profiles") or {}
    if profile not in profiles:
        raise unknown(f"profile of {chapter}/{experiment}:", profile, list(profiles))
    budget = profiles[profile] or {}
    algos = budget.get("algorithms") or exp.get("algorithms", [])
    envs = budget.get("envs") or exp.get("envs", [])
    jobs: list[Job] = []
    kind = exp.get("kind", "rl")
    for algo_name in algos:
        spec = chapter_cfg["algorithms"][algo_name]
        if kind == "task":
            for env_id in envs:
                params = copy.deepcopy(spec.get("params") or {})
                params.update(copy.deepcopy((budget.get("params") or {}).get(algo_name) or {}))
                env_spec = chapter_cfg["envs"].get(env_id) or {}
                resolved = {
                    "entry": spec["entry"],
                    "params": params,
                    "env_id": env_id,
                    "dataset": copy.deepcopy(env_spec.get("kwargs") or {}),
                    "torch_threads": budget.get("torch_threads", 1),
                    "estimated_seconds": budget.get("estimated_seconds"),
                }
                for seed in seeds_of(budget):
                    jobs.append(Job(chapter, experiment, kind, algo_name, env_id, seed, profile, resolved))
            continue
        for env_id in envs:
            hp = copy.deepcopy(spec.get("hyperparams") or {})
            hp.update(copy.deepcopy((spec.get("env_hyperparams") or {}).get(env_id) or {}))
            hp.update(copy.deepcopy((budget.get("hyperparams") or {}).get(algo_name) or {}))
            env_spec = chapter_cfg["envs"].get(env_id) or {}
            resolved = {
                "algo": spec["algo"],
                "policy": (budget.get("policy") or {}).get(algo_name, spec.get("policy", "MlpPolicy")),
                "hyperparams": hp,
                "env_id": env_id,
                "env_kwargs": merge_kwargs(env_spec.get("kwargs") or {}, spec.get("env_kwargs") or {}),
                "env_entry_point": env_spec.get("entry_point"),
                "total_timesteps": budget["total_timesteps"],
                "eval_freq": budget["eval_freq"],
                "n_eval_episodes": budget["n_eval_episodes"],
                "final_eval_episodes": budget.get("final_eval_episodes", 0),
                "checkpoint_freq": budget["checkpoint_freq"],
                "max_episode_steps": budget.get("max_episode_steps"),
                "n_envs": budget.get("n_envs", 1),
                "torch_threads": budget.get("torch_threads", 1),
            }
            for key in ("episode_info", "eval_hooks", "eval_hook_every", "eval_env_kwargs"):  # only when set, so other jobs keep their hashes
                if budget.get(key):
                    resolved[key] = copy.deepcopy(budget[key])
            normalize = {**copy.deepcopy(spec.get("normalize") or {}), **((budget.get("normalize") or {}).get(algo_name) or {})}
            if normalize:  # likewise
                if resolved.get("eval_hooks"):
                    raise ConfigError(f"experiment {experiment!r}: algorithm {algo_name!r} normalizes its observations, "
                                      f"but eval_hooks run the model on their own, unnormalized envs; drop one of the two")
                resolved["normalize"] = normalize
            rates = dict(budget.get("estimated_steps_per_s") or {})
            for seed in seeds_of(budget):
                jobs.append(Job(chapter, experiment, exp.get("kind", "rl"), algo_name, env_id, seed, profile, resolved, rates))
    # Seed-major order (stable): a sweep cut short leaves every algorithm and task with the same seeds done.
    jobs.sort(key=lambda j: j.seed)
    return jobs


def parse_target(target: str) -> tuple[str, str | None]:
    """``ch3`` → (ch3, None): every experiment; ``ch3/matrix`` or ``ch3.matrix`` → one."""
    for sep in ("/", "."):
        if sep in target:
            chapter, experiment = target.split(sep, 1)
            return chapter, experiment
    return target, None


def jobs_for(target: str, profile: str) -> tuple[dict[str, Any], list[Job]]:
    """The jobs of ``ch3`` (all experiments) or ``ch3/matrix`` at ``profile``."""
    if profile not in PROFILES:
        raise unknown("profile", profile, PROFILES)
    chapter, experiment = parse_target(target)
    if chapter not in chapters():
        all_exps = [f"{c}/{e}" for c in chapters() for e in load_chapter(c)["experiments"]]
        raise unknown("experiment", target, chapters() + all_exps)
    cfg = load_chapter(chapter)
    names = [experiment] if experiment is not None else list(cfg["experiments"])
    if experiment is not None and experiment not in cfg["experiments"]:
        raise unknown("experiment", target, [chapter] + [f"{chapter}/{e}" for e in cfg["experiments"]])
    jobs: list[Job] = []
    for name in names:
        # Naming one experiment asks for that profile; a whole chapter runs those that have it.
        if experiment is not None or profile in (cfg["experiments"][name].get("profiles") or {}):
            jobs.extend(resolve_jobs(cfg, name, profile))
    # Seed-major over the whole chapter too (stable: within a seed, experiments keep the config's order),
    # so a chapter sweep cut short leaves every experiment with its first seeds rather than some with none.
    jobs.sort(key=lambda j: j.seed)
    if not jobs:
        have = sorted({p for e in cfg["experiments"].values() for p in (e.get("profiles") or {})})
        raise unknown(f"profile of {chapter}:", profile, have)
    return cfg, jobs
