"""The sweep's time estimate (harness/estimate.py): where its rates come from and what it counts."""

import dataclasses
from pathlib import Path

import pytest

from harness.config import jobs_for
from harness.estimate import DEFAULT_STEPS_PER_S, JOB_OVERHEAD_S, RANDOM_STEPS_PER_S, estimate, job_seconds


def _tqc_smoke_job():
    # the slowest table rate among the smoke jobs that take it (CrossQ's smoke gives its own)
    _, jobs = jobs_for("ch3/matrix", "smoke")
    return next(j for j in jobs if j.config["algo"] == "tqc" and j.env == "Hopper-v4")


def _with_learning_starts(job, value):
    cfg = {**job.config, "hyperparams": {**job.config["hyperparams"], "learning_starts": value}}
    return dataclasses.replace(job, config=cfg)


def test_random_warm_up_steps_are_counted_at_env_speed():
    job = _tqc_smoke_job()
    steps = job.config["total_timesteps"]
    rate = DEFAULT_STEPS_PER_S["tqc"]
    none, half, all_ = (job_seconds(_with_learning_starts(job, ls), {}) for ls in (0, steps // 2, 10 * steps))
    # the half of the steps taken before learning_starts cost env time instead of learning time
    assert none - half == pytest.approx((steps // 2) * (1 / rate - 1 / RANDOM_STEPS_PER_S))
    # learning_starts past the budget: every step is a random one
    assert none - all_ == pytest.approx(steps * (1 / rate - 1 / RANDOM_STEPS_PER_S))
    assert all_ > JOB_OVERHEAD_S


def test_measured_rates_are_taken_as_they_are():
    # a record's measured steps/s already holds its warm-up: nothing is taken off it
    job = _tqc_smoke_job()
    measured = {("tqc", "Hopper-v4"): 50.0}
    for ls in (0, 200):
        j = _with_learning_starts(job, ls)
        assert job_seconds(j, measured) == pytest.approx(job_seconds(job, measured))


def test_longest_job_first_onto_the_least_loaded_worker():
    _, jobs = jobs_for("ch3/matrix", "smoke")
    costs = sorted((job_seconds(j, {}) for j in jobs), reverse=True)
    wall1, cpu1 = estimate(jobs, results_root=Path("/nonexistent"), workers=1)
    wall2, cpu2 = estimate(jobs, results_root=Path("/nonexistent"), workers=2)
    assert cpu1 == pytest.approx(sum(costs)) == pytest.approx(cpu2) and wall1 == pytest.approx(cpu1)
    assert max(costs) <= wall2 < cpu2 and wall2 >= cpu2 / 2


def test_measured_rates_are_rescaled_to_this_machines_speed_probe(tmp_path):
    from harness.estimate import measured_steps_per_s
    from harness.records import Record, write_json_atomic

    _, jobs = jobs_for("tch/basic", "smoke")
    sac = [j for j in jobs if j.algorithm == "sac"]
    key = (sac[0].config["algo"], sac[0].config["env_id"])

    def done(job, seed, steps_per_s, host):
        rec = Record(dataclasses.replace(job, seed=seed).record_dir(tmp_path))
        write_json_atomic(rec.summary_path, {**job.to_dict(), "seed": seed, "status": "done", "host": host,
                                             "metrics": {"steps_per_s": steps_per_s}})

    # a record from before the probe: taken as it is, and no probe is taken here
    done(sac[0], 0, 40.0, {"hostname": "vm"})
    assert measured_steps_per_s(jobs, tmp_path, probe_now=None) == {key: 40.0}
    # one made on a machine twice as fast as this one (its probe took half the time): half its rate here
    done(sac[0], 1, 80.0, {"hostname": "vm", "cpu_probe_s": 0.01})
    assert measured_steps_per_s(jobs, tmp_path, probe_now=0.02) == {key: pytest.approx((40.0 + 40.0) / 2)}
    assert measured_steps_per_s(jobs, tmp_path, probe_now=0.01) == {key: pytest.approx((40.0 + 80.0) / 2)}
