"""Chapter configs: validation with clear errors, job expansion, identity and hashing."""

import copy

import pytest
import yaml

from harness import config
from harness.errors import ConfigError


def test_chapters_include_ch3_and_the_test_chapter():
    chs = config.chapters()
    assert "ch3" in chs and "tch" in chs
    assert chs.index("ch3") < chs.index("tch")


def test_ch3_smoke_expands_to_the_baseline_matrix():
    cfg, jobs = config.jobs_for("ch3", "smoke")
    base = [j for j in jobs if j.experiment == "matrix"]
    assert {j.algorithm for j in base} == {"cdsac", "sac", "td3", "ddpg", "ppo", "tqc", "crossq", "dsact", "sql"}
    assert {j.env for j in base} == {"Hopper-v4", "Ant-v4", "HalfCheetah-v4", "Walker2d-v4", "Humanoid-v4"}
    humanoid_sac = next(j for j in base if j.algorithm == "sac" and j.env == "Humanoid-v4")
    hopper_sac = next(j for j in base if j.algorithm == "sac" and j.env == "Hopper-v4")
    assert humanoid_sac.config["hyperparams"]["ent_coef"] == 0.05  # Table 3.2
    assert hopper_sac.config["hyperparams"]["ent_coef"] == 0.2
    assert hopper_sac.config["hyperparams"]["learning_starts"] == 200  # smoke override
    cdsac = next(j for j in base if j.algorithm == "cdsac" and j.env == "Humanoid-v4")
    assert cdsac.config["hyperparams"]["ent_coef"] == 0.05


def test_full_profile_has_thesis_budget():
    _, jobs = config.jobs_for("ch3/matrix", "full")
    assert len(jobs) == 9 * 5 * 5
    assert all(j.config["total_timesteps"] == 1_000_000 and j.config["eval_freq"] == 1000 for j in jobs)
    assert all(j.config["final_eval_episodes"] == 100 for j in jobs)


def test_job_identity_is_stable_and_hash_tracks_config():
    _, jobs = config.jobs_for("tch/basic", "smoke")
    _, again = config.jobs_for("tch/basic", "smoke")
    assert [j.name for j in jobs] == [j.name for j in again]
    assert len({j.name for j in jobs}) == len(jobs)
    j = jobs[0]
    changed = config.Job(j.chapter, j.experiment, j.kind, j.algorithm, j.env, j.seed, j.profile,
                         {**j.config, "total_timesteps": 999})
    assert changed.config_hash != j.config_hash
    assert config.Job.from_dict(j.to_dict()).name == j.name


@pytest.mark.parametrize("target, profile, match", [
    ("ch99", "smoke", "unknown experiment 'ch99'"),
    ("ch3/nope", "smoke", "unknown experiment 'ch3/nope'"),
    ("ch3", "fast", "unknown profile 'fast' (accepted: smoke, quick, medium, full)"),
])
def test_unknown_names_are_errors_naming_the_value(target, profile, match):
    with pytest.raises(ConfigError, match=match.replace("(", r"\(").replace(")", r"\)")):
        config.jobs_for(target, profile)


def _tch():
    return yaml.safe_load((config.chapter_dir("tch") / "config.yaml").read_text())


@pytest.mark.parametrize("mutate, match", [
    (lambda c: c.update(colour="red"), "unknown key in .*: 'colour'"),
    (lambda c: c["algorithms"]["sac"].update(algo="sacc"), "unknown algo of 'sac': 'sacc'"),
    (lambda c: c["algorithms"]["sac"]["hyperparams"].update(learning_rte=1e-3), "unknown hyperparameter .* 'learning_rte'"),
    (lambda c: c["experiments"]["basic"]["algorithms"].append("a2c"), "unknown algorithm in experiment 'basic': 'a2c'"),
    (lambda c: c["experiments"]["basic"]["envs"].append("Pendulum-v9"), "unknown env in experiment 'basic': 'Pendulum-v9'"),
    (lambda c: c["experiments"]["basic"]["profiles"].update(huge={}), "unknown profile in experiment 'basic': 'huge'"),
    (lambda c: c["experiments"]["basic"]["profiles"]["smoke"].update(total_timesteps=0), "total_timesteps must be a positive integer, got 0"),
    (lambda c: c["experiments"]["basic"]["profiles"]["smoke"].update(eval_freq=-5), "eval_freq must be a positive integer, got -5"),
    (lambda c: c["experiments"]["basic"]["profiles"]["smoke"].update(seeds=0), "seeds must be"),
    (lambda c: c["experiments"]["basic"]["profiles"]["smoke"].update(steps=10), "unknown key in profile basic.smoke: 'steps'"),
    (lambda c: c["experiments"]["basic"]["profiles"]["smoke"].pop("checkpoint_freq"), "missing required key 'checkpoint_freq'"),
    (lambda c: c["algorithms"]["td3"]["hyperparams"].update(action_noise={"type": "pink"}), "action_noise must be"),
    (lambda c: c["experiments"]["basic"].update(kind="bandit"), "unknown kind of experiment 'basic': 'bandit'"),
    (lambda c: c["algorithms"]["sac"]["hyperparams"].update(batch_size=-32), "algorithm 'sac': batch_size must be a positive integer, got -32"),
    (lambda c: c["algorithms"]["sac"]["hyperparams"].update(gamma=1.5), r"gamma must be a number in \(0, 1\], got 1.5"),
    (lambda c: c["algorithms"]["sac"]["hyperparams"].update(tau=0), r"tau must be a number in \(0, 1\], got 0"),
    (lambda c: c["algorithms"]["sac"]["hyperparams"].update(learning_rate=-3e-4), "learning_rate must be a number > 0, got -0.0003"),
    (lambda c: c["algorithms"]["td3"]["hyperparams"].update(buffer_size=0), "buffer_size must be a positive integer, got 0"),
    (lambda c: c["algorithms"]["sac"]["hyperparams"].update(train_freq=[1, "week"]), r"train_freq must be .*, got \[1, 'week'\]"),
    (lambda c: c["algorithms"]["sac"]["hyperparams"].update(learning_starts=-1), "learning_starts must be an integer >= 0, got -1"),
    (lambda c: c["experiments"]["basic"]["profiles"]["smoke"].update(hyperparams={"sac": {"gamma": 0}}),
     r"profile basic.smoke, algorithm 'sac': gamma must be a number in \(0, 1\], got 0"),
    (lambda c: c["experiments"]["basic"]["profiles"]["smoke"].update(policy={"sac": "agents.nowhere:Policy"}),
     r"policy 'agents.nowhere:Policy' of sac: cannot import it"),
    (lambda c: c["experiments"]["basic"]["profiles"]["smoke"].update(policy={"sac": "CnnPolicyz"}),
     r"unknown policy of sac: 'CnnPolicyz'"),
    (lambda c: c["experiments"]["basic"]["profiles"]["smoke"].update(policy={"td3x": "MlpPolicy"}),
     r"unknown algorithm in policy of profile basic.smoke: 'td3x'"),
])
def test_bad_configs_are_rejected(mutate, match):
    cfg = _tch()
    mutate(cfg)
    with pytest.raises(ConfigError, match=match):
        config.validate_chapter(cfg)


def test_malformed_yaml_names_file_and_line(tmp_path):
    bad = tmp_path / "config.yaml"
    bad.write_text("chapter: x\nexperiments: {a: [1, 2\n")
    with pytest.raises(ConfigError, match=r"malformed config .*config.yaml.* at line"):
        config.load_chapter("x", path=bad)


def test_resolved_config_merges_env_and_profile_overrides():
    cfg = copy.deepcopy(config.load_chapter("ch3"))
    jobs = config.resolve_jobs(cfg, "matrix", "quick")
    sac = next(j for j in jobs if j.algorithm == "sac")
    assert sac.config["hyperparams"]["learning_starts"] == 5000
    assert sac.config["hyperparams"]["batch_size"] == 256


def test_a_profile_policy_override_reaches_only_its_jobs():
    cfg = config.load_chapter("ch4")
    arm = config.resolve_jobs(cfg, "ppo_ik_staged", "medium")[0]
    first = config.resolve_jobs(cfg, "why_one_hour", "medium")[0]  # the same algorithm, no override
    assert arm.config["policy"] == "agents.bounded_policy:BoundedMeanPolicy"
    assert first.config["policy"] == "MlpPolicy" and first.config_hash == "a80f8a36"  # its record's hash, unchanged


def test_task_params_are_checked_against_the_entry_dataclass():
    cfg = _tch()
    cfg["algorithms"]["logreg"]["params"]["epochz"] = 3
    with pytest.raises(ConfigError, match=r"unknown param of method 'logreg': 'epochz' \(accepted: epochs, lr, fail\)"):
        config.validate_chapter(cfg)
    cfg = _tch()
    cfg["experiments"]["task"]["algorithms"].append("sac")
    with pytest.raises(ConfigError, match="is of kind 'task' but 'sac' is an RL algorithm"):
        config.validate_chapter(cfg)


def test_chapter_jobs_are_seed_major_across_experiments():
    cfg, jobs = config.jobs_for("ch4", "quick")
    seeds = [j.seed for j in jobs]
    assert seeds == sorted(seeds)
    experiments = [e for e in cfg["experiments"] if "quick" in (cfg["experiments"][e].get("profiles") or {})]
    first = [j.experiment for j in jobs if j.seed == 0]
    assert sorted(set(first)) == sorted(experiments)
    # within a seed, the experiments come in the config's order
    assert [e for i, e in enumerate(first) if e not in first[:i]] == experiments
    # the same jobs as the experiments expanded one by one
    one_by_one = [j for e in experiments for j in config.jobs_for(f"ch4/{e}", "quick")[1]]
    assert sorted((j.experiment, j.name) for j in jobs) == sorted((j.experiment, j.name) for j in one_by_one)


def test_shared_values_within_range_pass_and_change_no_hash():
    cfg = _tch()
    before = [j.name for j in config.resolve_jobs(cfg, "basic", "smoke")]
    cfg["algorithms"]["sac"]["hyperparams"].update(gamma=1, tau=1, train_freq=[1, "episode"], gradient_steps=-1, learning_starts=0)
    config.validate_chapter(cfg)
    assert before == [j.name for j in config.resolve_jobs(_tch(), "basic", "smoke")]


def test_every_committed_quick_record_is_still_found_complete():
    """The value checks and the record checks leave the committed records' config hashes alone: every
    record folder under results/quick is a job of the current config and complete (a profile may define
    jobs whose records are still to come, as a sweep in progress leaves them)."""
    from harness.records import Record

    root = config.REPRODUCTIONS.parent / "results"
    for chapter in ("ch3", "ch4", "ch6", "ch7"):
        _, jobs = config.jobs_for(chapter, "quick")
        by_dir = {j.record_dir(root): j for j in jobs}
        on_disk = sorted(p.parent for p in (root / "quick" / chapter).glob("*/*/summary.json"))
        assert on_disk, chapter
        assert [d for d in on_disk if d not in by_dir] == [], f"{chapter}: records of no current job"
        assert [d for d in on_disk if Record(d).state() != "complete"] == [], chapter
        assert len(on_disk) >= 0.5 * len(jobs), f"{chapter}: {len(on_disk)} of {len(jobs)} jobs have records"


def test_listing_and_validating_chapter_4_does_not_load_pybullet():
    # `harness list` / `status` validate every chapter's config; PyBullet prints a build banner on
    # load, so it may only load when a Panda env is made
    import subprocess
    import sys

    code = ("import sys; from harness import config; [config.load_chapter(c) for c in config.chapters()]; "
            "print(sorted(m for m in sys.modules if m == 'pybullet' or m.startswith('envs.panda.pick_place')))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert p.stdout.strip() == "[]", p.stdout
    assert "pybullet" not in p.stderr
