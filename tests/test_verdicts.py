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
    up = V.directional(V.difference(_seeds([5, 6.5, 7]), _seeds([0, 1, 2]), "240 Hz"), -1, profile="full")
    down = V.directional(V.difference(_seeds([0, 1, 2]), _seeds([5, 6.5, 7]), "20 Hz"), -1, profile="full")
    assert (up.label, down.label) == (V.CONTRADICTED, V.SUPPORTED)
    assert V.combine([up, down], profile="full").label == V.MIXED
    assert V.combine([down, down], profile="full").label == V.SUPPORTED
    unresolved = V.directional(V.difference(_seeds([0, 5, 1]), _seeds([1, 0, 4]), "x"), -1, profile="full")
    assert V.combine([down, unresolved], profile="full").label == V.NOT_RESOLVED
    assert V.combine([up, unresolved], profile="full").label == V.NOT_RESOLVED
    assert V.combine([up, unresolved], profile="full", conjunction=True).label == V.CONTRADICTED


def test_every_cell_shows_n_effect_interval_and_the_budget():
    e = V.difference(_seeds([10, 11.5, 12]), _seeds([0, 1, 2]), "a − b", digits=1)
    cell = V.directional(e, +1, profile="quick").cell()
    assert cell.startswith("supported at this budget (a − b +10.2, 95 % CI [")
    assert "(n = 3/3 paired)" in cell
    assert "at this budget" not in V.directional(e, +1, profile="full").cell()
    assert V.not_testable(why="1M steps", profile="quick").cell() == "not testable at this budget (1M steps)"


def test_intervals_match_scipys_t_tests():
    """Student-t (paired, one arm) and Welch (unpaired) intervals against scipy's own t-tests."""
    from scipy import stats

    a, b = [1.0, 2.0, 4.0, 3.5], [0.0, 0.5, 1.5]
    ref = stats.ttest_ind(a, b, equal_var=False).confidence_interval(0.95)
    assert V.welch_interval(a, b) == pytest.approx((ref.low, ref.high), rel=1e-9)
    e = V.difference(a, b, "a − b")
    assert not e.paired and (e.low, e.high) == pytest.approx((ref.low, ref.high), rel=1e-9)
    pa, pb = _seeds([3.0, 5.0, 4.0, 6.0]), _seeds([1.0, 4.5, 1.0, 5.0])
    ref = stats.ttest_rel(list(pa.values()), list(pb.values())).confidence_interval(0.95)
    e = V.difference(pa, pb, "d")
    assert e.paired and (e.low, e.high) == pytest.approx((ref.low, ref.high), rel=1e-9)
    ref = stats.ttest_1samp([0.2, 0.5, 0.1, 0.4, 0.3], 0.25).confidence_interval(0.95)
    e = V.one_sample([0.2, 0.5, 0.1, 0.4, 0.3], "share − 0.25", reference=0.25)
    assert (e.low, e.high) == pytest.approx((ref.low - 0.25, ref.high - 0.25), rel=1e-9)


@pytest.mark.parametrize("paired", [True, False])
def test_fieller_ratio_interval_is_where_the_ratio_test_accepts(paired):
    """The ratio interval's ends are the ratios r at which |mean(a) − r·mean(b)| / se(r) equals the
    t quantile, found here by root finding on the test statistic itself."""
    from scipy import optimize, stats

    a, b = np.array([2.0, 2.3, 1.8, 2.2, 2.1]), np.array([1.0, 1.15, 0.9, 1.1, 0.95])
    low, high = V.ratio_interval(a, b, paired)

    def excess(r):
        if paired:
            d = a - r * b
            return abs(d.mean()) / (d.std(ddof=1) / np.sqrt(d.size)) - stats.t.ppf(0.975, d.size - 1)
        va, vb = a.var(ddof=1) / a.size, r ** 2 * b.var(ddof=1) / b.size
        df = (va + vb) ** 2 / (va ** 2 / (a.size - 1) + vb ** 2 / (b.size - 1))
        return abs(a.mean() - r * b.mean()) / np.sqrt(va + vb) - stats.t.ppf(0.975, df)

    ratio = a.mean() / b.mean()
    if not paired:  # the interval uses Welch's df of r = 1's standard errors; the exact-df test is close at its ends
        assert low < ratio < high
        assert abs(excess(low)) < 0.2 and abs(excess(high)) < 0.2
        return
    assert low == pytest.approx(optimize.brentq(excess, 1.0, ratio), rel=1e-6)
    assert high == pytest.approx(optimize.brentq(excess, ratio, 4.0), rel=1e-6)
    # a denominator not clear of 0 gives no bounded interval
    assert np.isnan(V.ratio_interval([1.0, 2.0, 3.0], [0.1, -0.2, 0.15], paired)[0])


DISTRIBUTIONS = {"normal": lambda rng, size: rng.normal(0.0, 1.0, size),
                 "log-normal": lambda rng, size: rng.lognormal(0.0, 1.0, size),
                 "Pareto 2.5": lambda rng, size: rng.pareto(2.5, size)}
CASES = 2000
# one-sided 2.5 % plus three Monte-Carlo standard errors of a rate estimated from CASES cases
ALLOWED = 0.025 + 3 * np.sqrt(0.025 * 0.975 / CASES)


@pytest.mark.parametrize("n", [3, 4, 5, 6, 10])
def test_no_effect_is_supported_at_most_at_the_promised_rate(n):
    """Two arms with no difference at all, drawn from a normal and from skewed, heavy-tailed
    distributions, paired and unpaired: the engine calls the non-effect "supported" (either
    direction) in at most 2.5 % of cases, up to Monte-Carlo error."""
    for name, draw in DISTRIBUTIONS.items():
        rng = np.random.default_rng(1000 + n)
        for paired in (True, False):
            a, b = draw(rng, (CASES, n)), draw(rng, (CASES, n))
            up = down = 0
            for x, y in zip(a, b, strict=True):
                e = V.difference(_seeds(x), _seeds(y), "a − b", paired=paired)
                up += V.directional(e, +1, profile="full").label == V.SUPPORTED
                down += V.directional(e, -1, profile="full").label == V.SUPPORTED
            assert up / CASES <= ALLOWED and down / CASES <= ALLOWED, (name, n, paired, up / CASES, down / CASES)


def test_a_clear_effect_at_five_runs_is_still_found():
    """Three standard deviations of the runs apart, 5 runs an arm: found in most cases, paired and not."""
    rng = np.random.default_rng(5)
    for paired in (True, False):
        found = 0
        for _ in range(1000):
            e = V.difference(_seeds(rng.normal(3.0, 1.0, 5)), _seeds(rng.normal(0.0, 1.0, 5)), "a − b", paired=paired)
            found += V.directional(e, +1, profile="full").label == V.SUPPORTED
        assert found / 1000 > 0.8, (paired, found)


def test_the_bootstraps_false_rate_is_gone():
    """Three runs with differences +0.001, +0.002, +0.003 were "supported" by the percentile bootstrap."""
    e = V.one_sample([0.001, 0.002, 0.003], "d")
    assert e.low < 0 < e.high and V.directional(e, +1, profile="quick").label == V.NOT_RESOLVED


def test_identical_runs_give_no_interval_and_no_verdict():
    e = V.difference(_seeds([0.0, 0.0, 0.0]), _seeds([0.5, 0.5, 0.5]), "success a − b")
    assert np.isnan(e.low) and e.no_interval == V.ZERO_SPREAD and "identical runs" in e.text()
    assert V.directional(e, -1, profile="medium").label == V.NOT_RESOLVED
    e = V.one_sample([0.0, 0.0, 0.0], "success − 0.5", reference=0.5)
    assert V.directional(e, -1, profile="medium").label == V.NOT_RESOLVED
    # one arm without spread still gives Welch's interval from the other's
    e = V.difference([0.0, 0.0, 0.0], [0.4, 0.6, 0.5], "a − b")
    assert np.isfinite(e.low) and e.high < 0


def test_the_reach_rule_makes_a_never_reached_claim_testable_only_beside_a_run_that_reaches_it():
    zeros = {"TD3-IK": _seeds([0.0, 0.0, 0.0]), "TD3": _seeds([0.0, 0.1, 0.0])}
    v = V.never_reached(zeros, 0.5, "success rate", "neither solves", profile="medium")
    assert v.label == V.NOT_TESTABLE and "does not reach yet" in v.note
    # a positive control that reaches it makes the claim testable: identical zeros still give no interval
    v = V.never_reached(zeros, 0.5, "success rate", "neither solves", controls={"PPO-IK": [0.9, 0.2, 0.0]},
                        profile="medium")
    assert v.label == V.NOT_RESOLVED and [p.label for p in v.parts] == [V.NOT_RESOLVED, V.SUPPORTED]
    spread = {"A": _seeds([0.0, 0.1, 0.05, 0.0, 0.1]), "B": _seeds([0.9, 0.1, 0.0, 0.05, 0.6])}
    v = V.never_reached(spread, 0.5, "success rate", "neither solves", profile="medium")
    assert [p.label for p in v.parts] == [V.SUPPORTED, V.NOT_RESOLVED]  # B's runs at 0.9 and 0.6 reach it
    assert V.unreached(spread, 0.5, "success rate") == ""
    assert V.unreached({"A": [0.2], "B": []}, 0.5, "success rate").startswith("no run of A, B reaches")


def test_a_caveat_travels_with_the_verdict():
    v = V.Verdict(V.SUPPORTED, "x", caveat="at 2,000 images only", profile="quick")
    assert "*Caveat:* at 2,000 images only" in v.line() and "Caveat" not in v.cell()
    assert V.combine([v, v], "both", profile="quick").caveat == "at 2,000 images only"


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


def test_a_mean_correlation_stays_a_correlation_and_matches_scipy_in_fishers_z():
    """Three runs of ρ −0.9, +0.8, +0.5 gave the plain t-interval [−1.76, +1.33]; in Fisher's z the interval
    is scipy's t-interval of atanh(ρ) mapped back, inside (−1, +1)."""
    from scipy import stats

    rhos = [-0.9, 0.8, 0.5]
    e = V.mean_correlation(rhos, "ρ")
    ref = stats.ttest_1samp(np.arctanh(np.clip(rhos, -V.RHO_CLIP, V.RHO_CLIP)), 0.0).confidence_interval(0.95)
    assert (e.low, e.high) == pytest.approx((np.tanh(ref.low), np.tanh(ref.high)), rel=1e-9)
    assert -1 < e.low < e.estimate < e.high < 1
    plain = V.one_sample(rhos, "ρ")
    assert plain.low < -1 and plain.high > 1  # what the plain interval did
    e = V.mean_correlation([-1.0, -0.9, -0.8, -0.85], "ρ")  # an exact ±1 is clipped, not infinite
    assert -1 < e.low < e.high < 0 and V.directional(e, -1, profile="quick").label == V.SUPPORTED
    with pytest.raises(ValueError, match="1.2"):
        V.mean_correlation([0.5, 1.2, 0.1], "ρ")


def _spearman_runs(rng, shape, m, rho):
    """Spearman ρ of m iterations each, an array of ``shape``, from a bivariate normal with correlation ``rho``
    (continuous data: no ties, so ρ is the Pearson correlation of the ranks)."""
    x = rng.normal(size=(*shape, m))
    y = rho * x + np.sqrt(1.0 - rho ** 2) * rng.normal(size=(*shape, m))
    rx, ry = (a.argsort(-1).argsort(-1) - (m - 1) / 2.0 for a in (x, y))
    return (rx * ry).sum(-1) / (rx * rx).sum(-1)


@pytest.mark.parametrize("n, m", [(3, 4), (3, 10), (5, 6), (5, 30)])
def test_no_correlation_is_supported_at_most_at_the_promised_rate(n, m):
    """Runs of m iterations (4 gives an exact ±1 in one run in 12) with no correlation at all: the directional
    rule on the mean correlation says "supported" in either direction in at most 2.5 % of cases, up to
    Monte-Carlo error."""
    rng = np.random.default_rng(100 * n + m)
    up = down = 0
    for rhos in _spearman_runs(rng, (CASES, n), m, 0.0):
        e = V.mean_correlation(rhos, "ρ")
        up += V.directional(e, +1, profile="full").label == V.SUPPORTED
        down += V.directional(e, -1, profile="full").label == V.SUPPORTED
    assert up / CASES <= ALLOWED and down / CASES <= ALLOWED, (n, m, up / CASES, down / CASES)


@pytest.mark.parametrize("n, m", [(3, 6), (3, 10), (5, 6), (5, 30)])
def test_the_fisher_interval_covers_the_typical_correlation(n, m):
    """With every run's data correlated at −0.8, the interval covers tanh(E[atanh ρ]) (E over many runs, a
    separate draw) in at least 95 % of cases, up to Monte-Carlo error; the plain t-interval of the mean ρ
    does not (at 5 runs of 6 iterations it covers the mean ρ in about 90 %)."""
    rng = np.random.default_rng(7 + n + m)
    big = _spearman_runs(rng, (200000,), m, -0.8)
    target = np.tanh(np.mean(np.arctanh(np.clip(big, -V.RHO_CLIP, V.RHO_CLIP))))
    covered = plain = 0
    for rhos in _spearman_runs(rng, (CASES, n), m, -0.8):
        e, p = V.mean_correlation(rhos, "ρ"), V.one_sample(rhos, "ρ")
        covered += bool(e.low <= target <= e.high) or not np.isfinite(e.low)
        plain += bool(p.low <= big.mean() <= p.high) or not np.isfinite(p.low)
    floor = 0.95 - 3 * np.sqrt(0.05 * 0.95 / CASES)
    assert covered / CASES >= floor, (n, m, covered / CASES)
    if (n, m) == (5, 6):
        assert plain / CASES < floor, plain / CASES  # why the plain interval went
