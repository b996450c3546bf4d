"""Chapter 3's claim tests on synthetic curves with known answers."""

import numpy as np
import pandas as pd

from reproductions.ch3 import claims


def _curves(spec):
    """spec: {(algo, env): [per-seed list of evaluation returns]}"""
    rows = []
    for (algo, env), seeds in spec.items():
        for seed, ys in enumerate(seeds):
            rows += [{"algorithm": algo, "env": env, "seed": seed, "step": 1000 * (i + 1), "eval_return_mean": y}
                     for i, y in enumerate(ys)]
    return pd.DataFrame(rows)


def test_per_run_final_is_the_mean_of_the_last_evaluations_and_speed_the_mean_of_all():
    runs = claims.per_run(_curves({("a", "E"): [[0, 10, 20, 30, 40]]}))
    (r,) = runs.to_dict("records")
    assert r["final"] == 30.0 and r["speed"] == 20.0 and r["steps"] == 5000


def test_separated_groups_are_resolved_and_overlapping_ones_are_not():
    sep = claims.per_run(_curves({("a", "E"): [[10], [11], [12]], ("b", "E"): [[0], [1], [2]]}))
    c = claims.compare(sep, "a", "b", "E", "final")
    assert c.a_ahead and not c.b_ahead and c.low > 0 and abs(c.mean_a - c.mean_b - 10) < 1e-9
    flipped = claims.compare(sep, "b", "a", "E", "final")
    assert flipped.b_ahead and not flipped.a_ahead
    over = claims.per_run(_curves({("a", "E"): [[0], [5], [10]], ("b", "E"): [[1], [6], [9]]}))
    c = claims.compare(over, "a", "b", "E", "final")
    assert not c.resolved and c.low < 0 < c.high
    # two seeds a side never resolve, however far apart
    two = claims.per_run(_curves({("a", "E"): [[100], [101]], ("b", "E"): [[0], [1]]}))
    assert not claims.compare(two, "a", "b", "E", "final").resolved
    assert claims.compare(two, "a", "missing", "E", "final") is None


def test_bootstrap_interval_matches_a_direct_resampling():
    va, vb = np.array([1.0, 2.0, 4.0]), np.array([0.0, 0.5])
    low, high = claims.bootstrap_difference(va, vb, reps=20_000, seed=3)
    rng = np.random.default_rng(7)  # an independent resampling: same interval up to Monte-Carlo error
    d = rng.choice(va, (20_000, 3)).mean(1) - rng.choice(vb, (20_000, 2)).mean(1)
    ref = np.quantile(d, [0.025, 0.975])
    assert abs(low - ref[0]) < 0.1 and abs(high - ref[1]) < 0.1
    assert low <= (va.mean() - vb.mean()) <= high


def test_speed_verdicts_name_the_budget_and_the_direction():
    runs = claims.per_run(_curves({("cdsac", "E"): [[5, 9, 9, 9], [6, 9, 9, 9], [7, 9, 9, 9]],
                                 ("sac", "E"): [[0, 9, 9, 9], [1, 9, 9, 9], [2, 9, 9, 9]]}))
    c = claims.compare(runs, "cdsac", "sac", "E", "speed")
    assert claims._speed_verdict(c, "cdsac", "4k steps") == "supported over 4k steps"
    assert claims._speed_verdict(c, "sac", "4k steps") == "contradicted over 4k steps"
    assert claims._speed_verdict(None, "sac", "") == "not testable at this budget (not run)"
    # equal final levels: the end-of-training comparison does not resolve
    assert not claims.compare(runs, "cdsac", "sac", "E", "final").resolved


def test_no_runs_yet_gives_empty_runs_and_no_comparison():
    runs = claims.per_run(pd.DataFrame())
    assert runs.empty and claims.compare(runs, "a", "b", "E", "final") is None
