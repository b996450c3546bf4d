"""The medium profile's learning-speed measures (reproductions/ch3/learning_speed.py) on curves whose answers are known."""

import numpy as np
import pytest

from reproductions.ch3 import learning_speed as ls

STEPS = np.arange(5000, 300_001, 5000, dtype=float)


def test_area_under_an_even_linear_curve_is_the_trapezoid_mean():
    r = 0.01 * STEPS
    # independent: the trapezoid rule over the evaluated span, divided by its length
    expected = np.trapezoid(r, STEPS) / (STEPS[-1] - STEPS[0])
    assert ls.area_under_curve(STEPS, r) == pytest.approx(expected, rel=1e-12)
    # a budget keeps only the evaluations up to it
    assert ls.area_under_curve(STEPS, r, budget=100_000) == pytest.approx(0.01 * np.mean(STEPS[STEPS <= 100_000]))


def test_a_curve_that_rises_earlier_has_the_larger_area():
    late = np.where(STEPS >= 200_000, 3000.0, 500.0)
    early = np.where(STEPS >= 100_000, 3000.0, 500.0)
    assert ls.area_under_curve(STEPS, early) > ls.area_under_curve(STEPS, late)
    assert ls.final_return(STEPS, early) == ls.final_return(STEPS, late) == 3000.0


def test_steps_to_level_needs_the_trailing_mean_not_one_lucky_evaluation():
    r = np.full(len(STEPS), 500.0)
    r[5] = 4000.0                       # one lucky evaluation at 30k: trailing mean (500+500+4000)/3 < 2000
    r[20:] = 3000.0                     # the real rise at 105k; the trailing mean reaches 2000 at its 2nd point (110k)
    step, reached = ls.steps_to_level(STEPS, r, level=2000.0, censor_at=305_000)
    assert reached and step == STEPS[21]
    assert ls.trailing_mean(r)[21] == pytest.approx((500 + 3000 + 3000) / 3)


def test_a_run_that_never_reaches_the_level_is_censored_at_the_budget():
    step, reached = ls.steps_to_level(STEPS, np.full(len(STEPS), 100.0), level=1000.0, censor_at=305_000)
    assert (step, reached) == (305_000, False)


def test_sac_level_is_a_fraction_of_sacs_mean_final_return():
    a = (STEPS, np.full(len(STEPS), 3000.0))
    b = (STEPS, np.concatenate([np.zeros(len(STEPS) - 3), [1000.0, 2000.0, 3000.0]]))
    assert ls.sac_level([a, b]) == pytest.approx(0.8 * (3000.0 + 2000.0) / 2)


def test_return_at_a_step_averages_its_neighbours():
    r = 0.01 * STEPS
    assert ls.return_at(STEPS, r, 100_000, half_width=5000) == pytest.approx(0.01 * 100_000)
    assert ls.return_at(STEPS, r, 400_000, half_width=5000) is None


@pytest.mark.parametrize("steps, returns, word", [([], [], "at least one"), ([1, 2], [1.0], "one length"),
                                                  ([2, 1], [1.0, 2.0], "increase"), ([1, 2], [1.0, np.nan], "finite")])
def test_bad_curves_are_rejected(steps, returns, word):
    with pytest.raises(ValueError, match=word):
        ls.area_under_curve(steps, returns)


def _ctx_with_curves(monkeypatch, rise_cdsac: float, rise_sac: float, seeds=range(5)):
    """A medium-profile report context whose Hopper curves step from 500 to 3000 at the given steps
    (plus a seed-dependent wobble, and C-DSAC's step 5000 later on odd seeds, so that the paired
    differences are not all equal)."""
    import pandas as pd

    from harness.report import ReportContext
    from reproductions.ch3 import claims, common

    rows = []
    for algo, rise in (("cdsac", rise_cdsac), ("sac", rise_sac)):
        for seed in seeds:
            for step in STEPS:
                late = 5000 * (seed % 2) if algo == "cdsac" else 0
                ret = (3000.0 if step >= rise + 5000 * seed + late else 500.0) + 10 * seed
                rows.append({"algorithm": algo, "env": "Hopper-v4", "seed": seed, "step": step, "eval_return_mean": ret})
    monkeypatch.setattr(common, "curves", lambda ctx, experiment="matrix": pd.DataFrame(rows))
    return claims, ReportContext("ch3", "medium", None, {}, {}, None)


def test_hopper_claim_supported_when_cdsac_rises_earlier_on_every_seed(monkeypatch):
    claims, ctx = _ctx_with_curves(monkeypatch, rise_cdsac=50_000, rise_sac=150_000)
    v = claims.hopper_speed(ctx, "quote")
    assert v.label == "supported", v.line()
    effects, notes = claims.hopper_measures(ctx)
    # SAC's level: 0.8 x 3000 + wobble; C-DSAC reaches it 100k steps earlier (95k on odd seeds)
    assert effects["to_sac_level"].estimate == pytest.approx(98_000)
    assert effects["auc"].estimate > 0 and "at this budget" in v.line()


def test_hopper_claim_contradicted_when_sac_rises_earlier(monkeypatch):
    claims, ctx = _ctx_with_curves(monkeypatch, rise_cdsac=150_000, rise_sac=50_000)
    assert claims.hopper_speed(ctx, "quote").label == "contradicted"


def test_hopper_claim_not_resolved_with_the_same_curves(monkeypatch):
    claims, ctx = _ctx_with_curves(monkeypatch, rise_cdsac=100_000, rise_sac=100_000)
    assert claims.hopper_speed(ctx, "quote").label == "not resolved"


def test_hopper_claim_not_resolved_with_two_seeds(monkeypatch):
    claims, ctx = _ctx_with_curves(monkeypatch, rise_cdsac=50_000, rise_sac=150_000, seeds=range(2))
    assert claims.hopper_speed(ctx, "quote").label == "not resolved"
