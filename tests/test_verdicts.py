"""The verdict engine: each label follows the runs, intervals are reproducible and checked independently."""

import numpy as np
import pytest

from harness import verdicts as V


def _seeds(values):
    return {seed: float(v) for seed, v in enumerate(values)}


def test_a_clear_effect_is_supported_and_its_reverse_contradicted():
    a, b = _seeds([10.2, 11.0, 10.5, 10.8, 11.3]), _seeds([5.1, 6.0, 5.4, 5.9, 5.2])
    e = V.difference(a, b, "a − b")
    assert e.paired and e.n_a == e.n_b == 5 and e.estimate == pytest.approx(5.24)
    assert 0 < e.low <= e.estimate <= e.high
    assert V.directional(e, +1, profile="full").label == V.SUPPORTED
    assert V.directional(e, -1, profile="full").label == V.CONTRADICTED
    assert V.directional(V.difference(b, a, "b − a"), +1, profile="full").label == V.CONTRADICTED


def test_noise_is_not_resolved():
    rng = np.random.default_rng(1)
    a, b = _seeds(rng.normal(0, 1, 6)), _seeds(rng.normal(0, 1, 6))
    e = V.difference(a, b, "a − b")
    assert e.low < 0 < e.high
    assert V.directional(e, +1, profile="full").label == V.NOT_RESOLVED
    # the example (Table 6.6): paired differences +1.0, +0.4, +0.3, −0.3, −0.1
    d = V.one_sample([1.0, 0.4, 0.3, -0.3, -0.1], "ensemble − best learner")
    assert V.directional(d, +1, profile="quick").label == V.NOT_RESOLVED


def test_two_runs_a_side_are_never_resolved():
    e = V.difference(_seeds([100, 101]), _seeds([0, 1]), "a − b")
    v = V.directional(e, +1, profile="full")
    assert v.label == V.NOT_RESOLVED and "fewer than 3 runs" in v.cell()
    e = V.difference([100, 101, 102], [0, 1], "a − b")  # unpaired, one arm short
    assert V.directional(e, +1, profile="full").label == V.NOT_RESOLVED


def test_a_size_claim_with_only_the_direction_right_is_partly_supported():
    fix, rel = _seeds([100, 110, 90, 105]), _seeds([200, 230, 170, 210])
    direction = V.directional(V.difference(fix, rel, "errors, fix − rel"), -1, profile="full")
    assert direction.label == V.SUPPORTED
    assert V.sized(direction, 2.0, (1.5, 2.5), "factor").label == V.SUPPORTED
    v = V.sized(direction, 1.04, (1.5, 2.5), "factor", (1.0, 1.1))
    assert v.label == V.PARTLY and "factor 1.04, 95 % CI [1.00, 1.10] (claimed 1.5–2.5)" in v.cell()
    wrong = V.directional(V.difference(rel, fix, "errors"), -1, profile="full")
    assert V.sized(wrong, 2.0, (1.5, 2.5), "factor").label == V.CONTRADICTED


def test_readings_that_disagree_are_mixed():
    up = V.directional(V.difference(_seeds([5, 6, 7]), _seeds([0, 1, 2]), "240 Hz"), -1, profile="full")
    down = V.directional(V.difference(_seeds([0, 1, 2]), _seeds([5, 6, 7]), "20 Hz"), -1, profile="full")
    assert (up.label, down.label) == (V.CONTRADICTED, V.SUPPORTED)
    assert V.combine([up, down], profile="full").label == V.MIXED
    assert V.combine([down, down], profile="full").label == V.SUPPORTED
    unresolved = V.directional(V.difference(_seeds([0, 5, 1]), _seeds([1, 0, 4]), "x"), -1, profile="full")
    assert V.combine([down, unresolved], profile="full").label == V.NOT_RESOLVED
    assert V.combine([up, unresolved], profile="full").label == V.NOT_RESOLVED
    assert V.combine([up, unresolved], profile="full", conjunction=True).label == V.CONTRADICTED


def test_every_cell_shows_n_effect_interval_and_the_budget():
    e = V.difference(_seeds([10, 11, 12]), _seeds([0, 1, 2]), "a − b", digits=1)
    cell = V.directional(e, +1, profile="quick").cell()
    assert cell.startswith("supported at this budget (a − b +10.0, 95 % CI [")
    assert "(n = 3/3 paired)" in cell
    assert "at this budget" not in V.directional(e, +1, profile="full").cell()
    assert V.not_testable(why="1M steps", profile="quick").cell() == "not testable at this budget (1M steps)"


def test_intervals_are_fixed_by_the_random_state_and_match_an_independent_resampling():
    a, b = [1.0, 2.0, 4.0, 3.5], [0.0, 0.5, 1.5]
    first, second = V.bootstrap_difference(a, b), V.bootstrap_difference(a, b)
    assert first == second
    rng = np.random.default_rng(12345)  # independent draws: the same interval up to Monte-Carlo error
    d = rng.choice(a, (40_000, 4)).mean(1) - rng.choice(b, (40_000, 3)).mean(1)
    ref = np.quantile(d, [0.025, 0.975])
    assert first == pytest.approx(tuple(ref), abs=0.08)
    # paired: the interval of the mean of the per-seed differences
    pa, pb = _seeds([3.0, 5.0, 4.0, 6.0]), _seeds([1.0, 4.5, 1.0, 5.0])
    e = V.difference(pa, pb, "d")
    assert (e.low, e.high) == V.bootstrap_mean([2.0, 0.5, 3.0, 1.0])


def test_absence_claims_need_an_interval_inside_the_margin():
    flat = V.one_sample([0.1, -0.2, 0.0, 0.1, -0.1], "improvement")
    assert V.absent(flat, 1.0, profile="full").label == V.SUPPORTED
    assert V.absent(flat, 0.05, profile="full").label == V.NOT_RESOLVED
    assert V.absent(V.one_sample([3, 4, 5], "improvement"), 1.0, profile="full").label == V.CONTRADICTED


def test_labels_outside_the_vocabulary_are_refused():
    with pytest.raises(ValueError, match="not in"):
        V.Verdict("inconclusive: supported")
    with pytest.raises(ValueError, match="direction"):
        V.directional(V.one_sample([1, 2, 3], "x"), 0, profile="full")


def test_combine_states_each_note_once():
    parts = [V.Verdict(V.NOT_RESOLVED, "a", note="fewer than 3 runs an arm", profile="medium"),
             V.Verdict(V.NOT_RESOLVED, "b", note="fewer than 3 runs an arm", profile="medium"),
             V.Verdict(V.NOT_RESOLVED, "c", note="other", profile="medium")]
    v = V.combine(parts, "both", profile="medium", note="at T = 1 h")
    assert v.note == "at T = 1 h; fewer than 3 runs an arm; other"
