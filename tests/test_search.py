"""Random searches written in a chapter config (harness/search.py): expansion, determinism, env
kwargs merged per trial, and clear errors."""

import textwrap

import pytest

from harness import config
from harness.errors import ConfigError
from harness.search import draw_trials

BASE = """
chapter: sx
envs:
  ShapedPendulum-v0: {label: Pendulum, entry_point: "tests.failing_env:ShapedPendulum", kwargs: {g: 9.81, shaped: {a: 1.0, b: 2.0}}}
algorithms:
  ppo:
    algo: ppo
    label: PPO
    hyperparams: {n_steps: 128, batch_size: 32, policy_kwargs: {net_arch: [32, 32]}}
searches:
  s:
    base: ppo
    trials: TRIALS
    sampler_seed: 7
    space:
      hyperparams.learning_rate: {log_uniform: [1.0e-5, 1.0e-3]}
      hyperparams.n_steps: {choice: [64, 128, 256]}
      hyperparams.n_epochs: {int_uniform: [2, 4]}
      env_kwargs.shaped.a: {uniform: [0.5, 4.0]}
experiments:
  e:
    kind: rl
    algorithms: [s]
    envs: [ShapedPendulum-v0]
    profiles:
      smoke: {seeds: [100], total_timesteps: 256, eval_freq: 128, n_eval_episodes: 1, checkpoint_freq: 128,
              hyperparams: {s: {batch_size: 16}}}
"""


def _load(tmp_path, trials=4, text=BASE):
    p = tmp_path / f"c{trials}.yaml"
    p.write_text(textwrap.dedent(text.replace("TRIALS", str(trials))))
    return config.load_chapter("sx", path=p)


def test_a_search_expands_into_seeded_trials_within_their_space(tmp_path):
    cfg = _load(tmp_path)
    names = [f"s_t{i:02d}" for i in range(4)]
    assert cfg["experiments"]["e"]["algorithms"] == names
    jobs = config.resolve_jobs(cfg, "e", "smoke")
    assert [j.algorithm for j in jobs] == names and all(j.seed == 100 for j in jobs)
    values = []
    for j in jobs:
        hp, kw = j.config["hyperparams"], j.config["env_kwargs"]
        assert 1e-5 <= hp["learning_rate"] <= 1e-3 and hp["n_steps"] in (64, 128, 256) and hp["n_epochs"] in (2, 3, 4)
        assert hp["batch_size"] == 16 and hp["policy_kwargs"] == {"net_arch": [32, 32]}  # profile and base kept
        assert 0.5 <= kw["shaped"]["a"] <= 4.0 and kw["shaped"]["b"] == 2.0 and kw["g"] == 9.81  # merged, not replaced
        assert cfg["algorithms"][j.algorithm]["search"]["values"]["hyperparams.learning_rate"] == hp["learning_rate"]
        values.append((hp["learning_rate"], hp["n_steps"], hp["n_epochs"], kw["shaped"]["a"]))
    assert len(set(values)) == 4 and len({j.config_hash for j in jobs}) == 4
    assert cfg["envs"]["ShapedPendulum-v0"]["kwargs"]["shaped"]["a"] == 1.0  # the env's own kwargs untouched
    # the same space gives the same trials; more trials keep the first ones
    again = config.resolve_jobs(_load(tmp_path, 6), "e", "smoke")
    assert [j.config_hash for j in again[:4]] == [j.config_hash for j in jobs] and len(again) == 6
    assert "trial 2 of 4" in cfg["algorithms"]["s_t02"]["source"] and cfg["algorithms"]["s_t02"]["label"] == "PPO, trial 2"


@pytest.mark.parametrize("space, message", [
    ({"hyperparams.learning_rate": {"log_uniform": [0, 1e-3]}}, "log_uniform needs low > 0"),
    ({"hyperparams.learning_rate": {"uniform": [1e-3, 1e-5]}}, "needs [low, high] with low < high"),
    ({"hyperparams.n_steps": {"choice": []}}, "choice needs a non-empty list"),
    ({"hyperparams.n_epochs": {"int_uniform": [1.5, 3]}}, "int_uniform needs integers"),
    ({"hyperparams.gamma": {"normal": [0.9, 0.1]}}, "expected one of"),
    ({"gamma": {"uniform": [0.9, 0.99]}}, "must start with one of hyperparams., env_kwargs."),
    ({}, "space must be a non-empty mapping"),
])
def test_bad_search_spaces_are_named(space, message):
    with pytest.raises(ConfigError, match=message.replace("[", r"\[").replace(".", r"\.")):
        draw_trials("s", {"base": "ppo", "trials": 2, "space": space}, {"algo": "ppo"})


def test_bad_searches_in_a_config_are_named(tmp_path):
    with pytest.raises(ConfigError, match="trials must be a positive integer, got 0"):
        _load(tmp_path, 0)
    with pytest.raises(ConfigError, match="base must be an RL algorithm of this chapter"):
        _load(tmp_path, text=BASE.replace("base: ppo", "base: sac"))
    with pytest.raises(ConfigError, match=r"unknown key\(s\) \['trails'\]"):
        _load(tmp_path, text=BASE.replace("sampler_seed: 7", "sampler_seed: 7\n    trails: 3"))
    # a drawn value the algorithm does not take fails like any other bad hyperparameter
    with pytest.raises(ConfigError, match="n_epoch"):
        _load(tmp_path, text=BASE.replace("hyperparams.n_epochs", "hyperparams.n_epoch"))


def test_a_drawn_value_holds_on_an_env_whose_base_override_sets_the_same_key(tmp_path):
    """The base's env_hyperparams (chapter 4 shortens PPO's n_steps on the IK env) must not undo a trial's draw."""
    text = BASE.replace(
        "    hyperparams: {n_steps: 128, batch_size: 32, policy_kwargs: {net_arch: [32, 32]}}\n",
        "    hyperparams: {n_steps: 128, batch_size: 32, policy_kwargs: {net_arch: [32, 32]}}\n"
        "    env_hyperparams: {ShapedPendulum-v0: {n_steps: 16, gamma: 0.9}}\n",
    ).replace("              hyperparams: {s: {batch_size: 16}}}", "}")
    cfg = _load(tmp_path, trials=6, text=text)
    jobs = [j for a in cfg["experiments"]["e"]["algorithms"] for j in config.resolve_jobs(cfg, "e", "smoke") if j.algorithm == a]
    drawn = [cfg["algorithms"][j.algorithm]["search"]["values"]["hyperparams.n_steps"] for j in jobs]
    assert [j.config["hyperparams"]["n_steps"] for j in jobs] == drawn  # the draw, not the override's 16
    assert all(j.config["hyperparams"]["gamma"] == 0.9 for j in jobs)  # the override's other values stay
    assert len(set(drawn)) > 1


SECOND = BASE.replace("""experiments:""", """  t:
    base: ppo
    trials: 3
    sampler_seed: 1
    env_kwargs_of: s_t02
    space:
      hyperparams.learning_rate: {log_uniform: [1.0e-5, 1.0e-3]}
experiments:
  f:
    kind: rl
    algorithms: [t]
    envs: [ShapedPendulum-v0]
    profiles:
      smoke: {seeds: [100], total_timesteps: 256, eval_freq: 128, n_eval_episodes: 1, checkpoint_freq: 128}""")


def test_a_search_can_start_from_an_earlier_trials_env_kwargs(tmp_path):
    cfg = _load(tmp_path, text=SECOND)
    weights = cfg["algorithms"]["s_t02"]["env_kwargs"]
    jobs = config.resolve_jobs(cfg, "f", "smoke")
    assert [j.algorithm for j in jobs] == ["t_t00", "t_t01", "t_t02"]
    for j in jobs:  # every trial runs under s_t02's reward weights, merged into the env's kwargs as s_t02's are
        assert j.config["env_kwargs"]["shaped"] == {"a": weights["shaped"]["a"], "b": 2.0}
        assert cfg["algorithms"][j.algorithm]["search"]["env_kwargs_of"] == "s_t02"
        assert "env_kwargs from 's_t02'" in cfg["algorithms"][j.algorithm]["source"]
    assert len({j.config["hyperparams"]["learning_rate"] for j in jobs}) == 3
    assert "env_kwargs" not in cfg["algorithms"]["ppo"]  # the base is not changed
    for bad in ("s_t99", "ppo"):
        with pytest.raises(ConfigError, match=f"env_kwargs_of must name an algorithm with env_kwargs .* got '{bad}'"):
            _load(tmp_path, text=SECOND.replace("env_kwargs_of: s_t02", f"env_kwargs_of: {bad}"))
