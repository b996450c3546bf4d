"""Hyperparameter searches written in a chapter config: ``searches`` expands into algorithm entries.

A search is random search over a declared space, in the style of rl-baselines3-zoo's ``--optimize``
without its pruner: ``trials`` settings drawn from ``space`` by a seeded generator, each an ordinary
algorithm entry of the chapter (so each trial is a job with its own record, resumable like any
other, and its hash is that of its values)::

    searches:
      ppo_ik:                                  # expands into algorithms ppo_ik_t00 .. ppo_ik_t29
        base: ppo                              # an RL algorithm of this chapter: the trials start from it
        trials: 30
        sampler_seed: 0
        space:                                 # dotted keys into the trial's hyperparams, env kwargs or normalize
          hyperparams.learning_rate: {log_uniform: [1.0e-5, 1.0e-3]}
          hyperparams.n_steps: {choice: [32, 64, 128, 256]}
          hyperparams.policy_kwargs.net_arch: {choice: [[64, 64], [256, 256]]}
          env_kwargs.shaped.approach_gain: {uniform: [0.5, 4.0]}
          normalize.norm_obs: {choice: [true, false]}  # VecNormalize (see harness.config.NORMALIZE_OPTIONS)

``env_kwargs_of: <algorithm>`` (optional) starts every trial from that algorithm's ``env_kwargs``, e.g.
a trial of an earlier search (``ppo_ik_t25``): the trials then search their hyperparameters under
the reward weights that trial drew, so that their returns compare with each other and with it.
Searches expand in the order they are written, so the named trial's search comes first.

An experiment's ``algorithms`` may name the search (``[ppo_ik]``): it stands for all its trials.
``env_kwargs`` of an algorithm entry are merged into the kwargs of every env it runs on (see
:func:`harness.config.resolve_jobs`), which is how a trial changes, e.g., reward weights.

Distributions: ``choice`` (a list), ``uniform`` / ``log_uniform`` ([low, high], floats, rounded to 6
significant digits so that configs and hashes stay readable), ``int_uniform`` ([low, high], both
included). Keys are drawn in sorted order, trial after trial, so a space read twice gives the same
trials; adding trials keeps the earlier ones.
"""

from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np

from harness.errors import ConfigError

SEARCH_KEYS = {"base", "trials", "sampler_seed", "space", "description", "env_kwargs_of"}
DISTRIBUTIONS = ("choice", "uniform", "log_uniform", "int_uniform")
PREFIXES = ("hyperparams.", "env_kwargs.", "normalize.")


def trial_name(search: str, i: int) -> str:
    return f"{search}_t{i:02d}"


def _check_distribution(where: str, spec: Any) -> tuple[str, Any]:
    if not isinstance(spec, dict) or len(spec) != 1 or next(iter(spec)) not in DISTRIBUTIONS:
        raise ConfigError(f"{where}: expected one of {{{', '.join(f'{d}: ...' for d in DISTRIBUTIONS)}}}, got {spec!r}")
    kind, arg = next(iter(spec.items()))
    if kind == "choice":
        if not isinstance(arg, list) or not arg:
            raise ConfigError(f"{where}: choice needs a non-empty list, got {arg!r}")
        return kind, arg
    ok = isinstance(arg, list) and len(arg) == 2 and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                         and math.isfinite(v) for v in arg)
    if not ok or not arg[0] < arg[1]:
        raise ConfigError(f"{where}: {kind} needs [low, high] with low < high, got {arg!r}")
    if kind == "log_uniform" and arg[0] <= 0:
        raise ConfigError(f"{where}: log_uniform needs low > 0, got {arg!r}")
    if kind == "int_uniform" and not all(isinstance(v, int) for v in arg):
        raise ConfigError(f"{where}: int_uniform needs integers, got {arg!r}")
    return kind, arg


def _draw(rng: np.random.Generator, kind: str, arg: Any) -> Any:
    if kind == "choice":
        return copy.deepcopy(arg[int(rng.integers(len(arg)))])
    if kind == "int_uniform":
        return int(rng.integers(arg[0], arg[1] + 1))
    if kind == "uniform":
        x = rng.uniform(arg[0], arg[1])
    else:
        x = math.exp(rng.uniform(math.log(arg[0]), math.log(arg[1])))
    return float(f"{x:.6g}")


def _set(tree: dict[str, Any], path: list[str], value: Any, where: str) -> None:
    for key in path[:-1]:
        node = tree.setdefault(key, {})
        if not isinstance(node, dict):
            raise ConfigError(f"{where}: {key!r} is {node!r}, not a mapping that {'.'.join(path)} can go into")
        tree = node
    tree[path[-1]] = value


def draw_trials(name: str, spec: dict[str, Any], base: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """The algorithm entries of search ``name`` (see the module docstring), keyed by trial name."""
    where = f"search {name!r}"
    space = spec.get("space")
    if not isinstance(space, dict) or not space:
        raise ConfigError(f"{where}: space must be a non-empty mapping of dotted keys to distributions, got {space!r}")
    dists = {}
    for key in sorted(space):
        if not isinstance(key, str) or not key.startswith(PREFIXES) or key in PREFIXES:
            raise ConfigError(f"{where}: space key {key!r} must start with one of {', '.join(PREFIXES)} and name a value")
        dists[key] = _check_distribution(f"{where}, {key}", space[key])
    trials, seed = spec.get("trials"), spec.get("sampler_seed", 0)
    if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
        raise ConfigError(f"{where}: trials must be a positive integer, got {trials!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError(f"{where}: sampler_seed must be an integer >= 0, got {seed!r}")
    rng = np.random.default_rng(seed)
    out = {}
    for i in range(trials):
        entry = copy.deepcopy(base)  # the base's per-env overrides (env_hyperparams) stay, but never over a drawn value
        drawn = {}
        for key, (kind, arg) in dists.items():
            value = _draw(rng, kind, arg)
            section, *path = key.split(".")
            _set(entry.setdefault(section, {}), path, value, where)
            if section == "hyperparams":
                # the drawn value holds on every env: a per-env override of the base that sets the same
                # key (e.g. a shorter n_steps on one env) takes it too, keeping its other values
                for override in (entry.get("env_hyperparams") or {}).values():
                    if isinstance(override, dict) and path[0] in override:
                        _set(override, path, copy.deepcopy(value), where)
            drawn[key] = value
        label = base.get("label", spec["base"])
        entry["label"] = f"{label}, trial {i}"
        entry["source"] = (f"search {name!r} trial {i} of {trials} (sampler seed {seed}) from {spec['base']!r}: "
                           + ", ".join(f"{k.split('.', 1)[1]} = {v!r}" for k, v in drawn.items()))
        entry["search"] = {"name": name, "trial": i, "values": drawn}
        out[trial_name(name, i)] = entry
    return out


def expand_searches(cfg: dict[str, Any], source: str = "config") -> dict[str, Any]:
    """``cfg`` with every search's trials added to ``algorithms`` and every experiment's mention of
    a search replaced by its trials (in place; returned for convenience)."""
    searches = cfg.get("searches") or {}
    if not isinstance(searches, dict):
        raise ConfigError(f"{source}: searches must be a mapping, got {type(searches).__name__}")
    algos = cfg["algorithms"] = cfg.get("algorithms") or {}
    names: dict[str, list[str]] = {}
    for name, spec in searches.items():
        where = f"search {name!r}"
        if not isinstance(spec, dict):
            raise ConfigError(f"{where} must be a mapping, got {type(spec).__name__}")
        bad = sorted(set(spec) - SEARCH_KEYS)
        if bad:
            raise ConfigError(f"{where}: unknown key(s) {bad}; accepted: {', '.join(sorted(SEARCH_KEYS))}")
        if name in algos:
            raise ConfigError(f"{where}: the name is an algorithm of this chapter already; pick another")
        base = spec.get("base")
        if base not in algos or "algo" not in (algos.get(base) or {}):
            raise ConfigError(f"{where}: base must be an RL algorithm of this chapter (one of: "
                              f"{', '.join(a for a, s in algos.items() if 'algo' in (s or {}))}), got {base!r}")
        start = algos[base]
        of = spec.get("env_kwargs_of")
        if of is not None:
            if of not in algos or not isinstance((algos.get(of) or {}).get("env_kwargs"), dict):
                have = [a for a, s in algos.items() if isinstance((s or {}).get("env_kwargs"), dict)]
                raise ConfigError(f"{where}: env_kwargs_of must name an algorithm with env_kwargs that is defined before "
                                  f"this search (an earlier search's trial, say), got {of!r}; defined: "
                                  f"{', '.join(have) or 'none'}")
            start = copy.deepcopy(start)
            start["env_kwargs"] = copy.deepcopy(algos[of]["env_kwargs"])
        trials = draw_trials(name, spec, start)
        if of is not None:
            for entry in trials.values():
                entry["source"] += f"; env_kwargs from {of!r}"
                entry["search"]["env_kwargs_of"] = of
        clash = sorted(set(trials) & set(algos))
        if clash:
            raise ConfigError(f"{where}: trial names {clash} are algorithms of this chapter already")
        algos.update(trials)
        names[name] = list(trials)
    def expand(names_list):
        return [t for a in names_list for t in names.get(a, [a])]

    experiments = cfg.get("experiments") or {}
    for exp in experiments.values() if isinstance(experiments, dict) else []:  # not a mapping: validate_chapter says so
        if not isinstance(exp, dict):
            continue
        if isinstance(exp.get("algorithms"), list):
            exp["algorithms"] = expand(exp["algorithms"])
        for budget in (exp.get("profiles") or {}).values():
            if not isinstance(budget, dict):
                continue
            if isinstance(budget.get("algorithms"), list):
                budget["algorithms"] = expand(budget["algorithms"])
            for key in ("hyperparams", "params", "estimated_steps_per_s"):  # per-algorithm profile values: every trial
                over = budget.get(key)
                if isinstance(over, dict):
                    budget[key] = {t: copy.deepcopy(v) for a, v in over.items() for t in names.get(a, [a])}
    return cfg
