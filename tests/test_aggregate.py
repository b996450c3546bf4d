"""Normalisation and rliable aggregation on synthetic records, against known values."""

import numpy as np
import pandas as pd
import pytest
from scipy.stats import trim_mean

from harness import aggregate


def test_normalise():
    assert aggregate.normalise(110.0, 10.0, 210.0) == pytest.approx(0.5)
    assert aggregate.normalise(np.array([10.0, 210.0]), 10.0, 210.0).tolist() == [0.0, 1.0]
    with pytest.raises(ValueError, match="references are equal"):
        aggregate.normalise(1.0, 5.0, 5.0)


def test_iqm_matches_scipy_trim_mean():
    rng = np.random.default_rng(0)
    for shape in [(5, 3), (7, 2), (4, 1), (10, 5)]:
        x = rng.normal(size=shape)
        assert aggregate.iqm(x) == pytest.approx(trim_mean(x, 0.25, axis=None))
    x = rng.normal(size=(12, 4))
    assert aggregate.iqm(x, axis=0) == pytest.approx(trim_mean(x, 0.25, axis=0))


def test_probability_of_improvement_matches_rliable():
    from rliable import metrics

    rng = np.random.default_rng(1)
    x, y = rng.normal(1, 1, size=(5, 3)), rng.normal(0, 1, size=(4, 3))
    y[0, 0] = x[0, 0]  # a tie
    assert aggregate.probability_of_improvement_score(x, y) == pytest.approx(metrics.probability_of_improvement(x, y))


def _synthetic_records():
    # Two tasks with references low=0, high=100; algorithm A scores exactly 50 on every run,
    # B exactly 100, so normalised scores are 0.5 and 1.0.
    rows = []
    for algo, score in (("A", 50.0), ("B", 100.0)):
        for env in ("t1", "t2"):
            for seed in range(4):
                rows.append({"algorithm": algo, "env": env, "seed": seed, "final_eval_return": score})
    return pd.DataFrame(rows)


def test_score_matrices_and_aggregates_give_known_values():
    df = _synthetic_records()
    low, high = {"t1": 0.0, "t2": 0.0}, {"t1": 100.0, "t2": 100.0}
    scores = aggregate.score_matrices(df, "final_eval_return", ["A", "B", "C"], ["t1", "t2"], low, high)
    assert set(scores) == {"A", "B"} and scores["A"].shape == (4, 2)
    point, ci, names = aggregate.aggregate_intervals(scores, reps=200, seed=0)
    i = {n: k for k, n in enumerate(names)}
    assert point["A"][i["IQM"]] == pytest.approx(0.5) and point["B"][i["IQM"]] == pytest.approx(1.0)
    assert point["A"][i["Optimality Gap"]] == pytest.approx(0.5) and point["B"][i["Optimality Gap"]] == pytest.approx(0.0)
    assert ci["A"][:, i["Mean"]] == pytest.approx([0.5, 0.5])  # constant scores: a zero-width interval
    poi, poi_ci = aggregate.probability_of_improvement(scores, [("B", "A"), ("A", "B")], reps=200, seed=0)
    assert poi["B,A"] == pytest.approx(1.0) and poi["A,B"] == pytest.approx(0.0)
    prof, _ = aggregate.performance_profiles(scores, np.array([0.0, 0.75, 1.5]), reps=100, seed=0)
    assert prof["A"].tolist() == [1.0, 0.0, 0.0] and prof["B"].tolist() == [1.0, 1.0, 0.0]


def test_bootstrap_is_reproducible_and_matches_rliable_metrics():
    from rliable import metrics

    rng = np.random.default_rng(3)
    scores = {"A": rng.normal(0.5, 0.2, size=(5, 3)), "B": rng.normal(0.7, 0.2, size=(5, 3))}
    p1, c1, names = aggregate.aggregate_intervals(scores, reps=300, seed=7)
    p2, c2, _ = aggregate.aggregate_intervals(scores, reps=300, seed=7)
    assert all(np.array_equal(c1[k], c2[k]) for k in scores)
    ref = [metrics.aggregate_median, metrics.aggregate_iqm, metrics.aggregate_mean, metrics.aggregate_optimality_gap]
    for k in scores:
        assert p1[k] == pytest.approx([f(scores[k]) for f in ref])
        assert np.all(c1[k][0] <= p1[k] + 1e-12) and np.all(p1[k] <= c1[k][1] + 1e-12)


def test_sample_efficiency_interpolates_on_a_common_grid():
    rows = []
    for seed in range(3):
        for step in (100, 200, 300):
            rows.append({"algorithm": "A", "env": "t", "seed": seed, "step": step, "eval_return_mean": float(step)})
    steps, point, ci = aggregate.sample_efficiency(pd.DataFrame(rows), ["A"], ["t"], {"t": 0.0}, {"t": 300.0}, n_points=3, reps=50)
    assert steps.tolist() == [100.0, 200.0, 300.0]
    assert point["A"] == pytest.approx([1 / 3, 2 / 3, 1.0])


def test_mean_std_table_format():
    df = _synthetic_records()
    df.loc[(df.algorithm == "A") & (df.env == "t1") & (df.seed == 0), "final_eval_return"] = 54.0
    t = aggregate.mean_std_table(df, "final_eval_return")
    assert t.loc["t1", "A"] == "51 ± 2 (4)" and t.loc["t2", "B"] == "100 ± 0 (4)"


def test_load_records_gives_each_job_its_whole_wall_time(tmp_path):
    """Old summaries hold the last attempt's time; an RL record's train_wall_time_s then counts the
    earlier attempts too. New summaries hold the whole time, which is never less."""
    from harness.records import write_json_atomic

    cases = {
        "old_resumed": ({"wall_time_s": 10.0, "metrics": {"train_wall_time_s": 100.0, "resumed_from_step": 500}}, 100.0),
        "new_resumed": ({"wall_time_s": 112.0, "attempt_wall_time_s": 12.0,
                         "metrics": {"train_wall_time_s": 110.0, "resumed_wall_time_s": 100.0}}, 112.0),
        "task": ({"wall_time_s": 7.5, "metrics": {"task_wall_time_s": 7.0}}, 7.5),
        "failed": ({"wall_time_s": 3.0, "metrics": None}, 3.0),
    }
    for name, (summary, _) in cases.items():
        write_json_atomic(tmp_path / "medium" / "chx" / "exp" / f"{name}__Env-v0__seed0__abc" / "summary.json",
                          {"experiment": "exp", "algorithm": name, "status": "done", **summary})
    df = aggregate.load_records(tmp_path, "medium", "chx").set_index("algorithm")
    for name, (_, expected) in cases.items():
        assert df.loc[name, "wall_time_s"] == pytest.approx(expected), name


def test_load_records_names_each_records_machine_by_cpu_model_and_clock(tmp_path):
    from harness.records import write_json_atomic

    hosts = {
        "epyc": ({"cpu_model": "AMD EPYC", "cpu_mhz": 2596.144, "cpu_probe_s": 0.015}, "AMD EPYC at 2596 MHz"),
        "noclock": ({"cpu_model": "AMD EPYC", "cpu_mhz": None, "cpu_probe_s": 0.015}, "AMD EPYC"),
        "nomodel": ({"cpu_model": None, "cpu_mhz": 1996.25}, "unknown CPU at 1996 MHz"),
        "nohost": (None, None),
    }
    for name, (host, _) in hosts.items():
        write_json_atomic(tmp_path / "medium" / "chx" / "exp" / f"{name}__Env-v0__seed0__abc" / "summary.json",
                          {"experiment": "exp", "algorithm": name, "status": "done", "host": host})
    df = aggregate.load_records(tmp_path, "medium", "chx").set_index("algorithm")
    for name, (_, expected) in hosts.items():
        got = df.loc[name, "machine"]
        assert (got is None or got != got) if expected is None else got == expected, name
