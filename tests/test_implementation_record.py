"""Which kernels trained a job (``implementation``): written beside its config in job.json and the summary,
outside the config hash, and read as ``"eager"`` from records made before the choice existed."""

from __future__ import annotations

import dataclasses

from harness import aggregate
from harness.algorithms import implementation_of
from harness.config import jobs_for
from harness.records import Record, read_json, write_json_atomic
from harness.rl import STOP_HOOK_ENV
from harness.runner import run_job


def cdsac_job():
    _, jobs = jobs_for("tch/diverging", "smoke")
    return jobs[0]


def with_hyperparams(job, **hyperparams):
    config = {**job.config, "hyperparams": {**job.config["hyperparams"], **hyperparams}}
    return dataclasses.replace(job, config=config)


def test_implementation_is_outside_the_config_hash():
    job = cdsac_job()
    eager = with_hyperparams(job, implementation="eager")
    assert eager.config_hash == job.config_hash and eager.name == job.name
    assert "implementation" in eager.config["hyperparams"]  # the config itself keeps it
    # any other hyperparameter still changes the hash
    assert with_hyperparams(job, batch_size=64).config_hash != job.config_hash


def test_implementation_of_resolves_the_class_default():
    assert implementation_of("cdsac", {}) == "onednn"
    assert implementation_of("cdsac", {"implementation": "eager"}) == "eager"
    assert implementation_of("sac", {}) == "eager"  # SB3's classes have PyTorch's kernels only


def test_job_json_and_summary_say_which_kernels_trained(tmp_path):
    """C-DSAC's default and an explicit ``eager`` land in the same record folder (one hash) and say so."""
    job = cdsac_job()
    run_job(job, tmp_path / "default")
    run_job(with_hyperparams(job, implementation="eager"), tmp_path / "eager")
    for root, expected in (("default", "onednn"), ("eager", "eager")):
        rec = Record(job.record_dir(tmp_path / root))  # the same folder name for both
        assert read_json(rec.job_path)["implementation"] == expected
        summary = rec.summary()
        assert summary["implementation"] == expected and summary["config_hash"] == job.config_hash


def test_a_resumed_job_records_the_kernels_of_its_checkpoint(tmp_path, monkeypatch):
    """A job stopped after a checkpoint made with eager kernels and rerun with the default (the same record:
    the choice is outside the hash) resumes eager, and job.json and the summary say so."""
    job = cdsac_job()
    config = {**job.config, "env_id": "Pendulum-v1", "env_entry_point": None, "checkpoint_freq": 200, "eval_freq": 200}
    job = dataclasses.replace(job, env="Pendulum-v1", config=config)
    monkeypatch.setenv(STOP_HOOK_ENV, "cdsac:200:raise")
    first = run_job(with_hyperparams(job, implementation="eager"), tmp_path)
    assert first["status"] == "failed"
    monkeypatch.delenv(STOP_HOOK_ENV)
    assert run_job(job, tmp_path)["status"] == "done"
    rec = Record(job.record_dir(tmp_path))
    summary = rec.summary()
    assert summary["metrics"]["resumed_from_step"] == 200
    assert read_json(rec.job_path)["implementation"] == summary["implementation"] == summary["metrics"]["implementation"] == "eager"


def test_records_without_the_field_read_as_eager(tmp_path):
    job = cdsac_job()
    rec = Record(job.record_dir(tmp_path))
    rec.path.mkdir(parents=True)
    old = {**job.to_dict(), "config_hash": job.config_hash, "status": "done", "metrics": {"total_timesteps": 1}}
    write_json_atomic(rec.summary_path, old)
    rows = aggregate.load_records(tmp_path, job.profile, job.chapter)
    assert list(rows["implementation"]) == ["eager"]
    write_json_atomic(rec.summary_path, {**old, "implementation": "onednn", "metrics": {"implementation": "onednn"}})
    assert list(aggregate.load_records(tmp_path, job.profile, job.chapter)["implementation"]) == ["onednn"]
