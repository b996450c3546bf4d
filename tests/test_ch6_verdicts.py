"""Chapter 6 claim rules: each verdict follows the records, in both directions."""

import numpy as np
import pandas as pd

from reproductions.ch6 import verdicts
from reproductions.ch6.fig_6_3_6_4 import diversity_trend_note, refinement_course, refinement_learners


def _runs(values, **cols):
    return pd.DataFrame({"seed": range(len(values)), "misclassified_val": values, **cols})


Q = {"profile": "quick"}


def test_lower_by_factor_separates_direction_from_size():
    fix, rel = _runs([100, 110, 90]), _runs([200, 230, 170])
    assert verdicts.lower_by_factor(fix, rel, "misclassified_val", "fix", "rel", **Q).label == "supported"
    close = _runs([105, 116, 96])
    v = verdicts.lower_by_factor(fix, close, "misclassified_val", "fix", "rel", **Q)
    assert v.label == "partly supported" and "factor rel/fix 1.06" in v.cell()
    assert verdicts.lower_by_factor(rel, fix, "misclassified_val", "rel", "fix", **Q).label == "contradicted"
    assert verdicts.lower_by_factor(fix.iloc[:2], rel.iloc[:2], "misclassified_val", "a", "b", **Q).label == \
        "not resolved"
    assert verdicts.lower_by_factor(fix.iloc[0:0], rel, "misclassified_val", "a", "b", **Q).label == \
        "not testable at this budget"


def test_nl_beats_ll_needs_every_problem():
    runs = pd.concat([
        _runs([90, 93, 95], env="A", variant="NL"), _runs([100, 101, 100], env="A", variant="LL"),
        _runs([300, 310, 305], env="B", variant="NL"), _runs([290, 301, 294], env="B", variant="LL")])
    assert verdicts.nl_beats_ll(runs, **Q).label == "mixed"
    assert verdicts.nl_beats_ll(runs[runs["env"] == "A"], **Q).label == "supported"
    assert verdicts.nl_beats_ll(runs[runs["env"] == "B"], **Q).label == "contradicted"
    # the Fig 6.3 case: a small mean gap with the runs split 3/2 is not resolved
    split = pd.concat([_runs([87, 86, 90, 88, 88], env="A", variant="NL"),
                       _runs([88, 89, 87, 89, 88], env="A", variant="LL")])
    assert verdicts.nl_beats_ll(split, **Q).label == "not resolved"


def test_generation_phase_time_ratio():
    with_gen = _runs([90, 93, 95], dda_time_s=[40.0, 42, 38])
    without = _runs([100, 101, 100], dda_time_s=[20.0, 21, 19])
    assert verdicts.generation_phase_helps(with_gen, without, **Q).label == "supported"
    slow = with_gen.assign(dda_time_s=100.0)
    assert verdicts.generation_phase_helps(slow, without, **Q).label == "partly supported"


def test_nu_band_best_compares_the_best_inside_with_the_best_outside():
    runs = pd.DataFrame({"nu": [0.1] * 3 + [0.5] * 3 + [1.0] * 3, "seed": [0, 1, 2] * 3,
                         "misclassified_val": [300, 310, 320, 250, 255, 260, 280, 270, 290]})
    assert verdicts.nu_band_best(runs, **Q).label == "supported"
    runs.loc[runs["nu"] == 1.0, "misclassified_val"] = 200
    assert verdicts.nu_band_best(runs, **Q).label == "contradicted"


def test_ensemble_beats_best_learner_per_run():
    df = pd.DataFrame({"seed": [0, 1, 2], "val_accuracy": [78.0, 77.8, 79.0],
                       "best_learner_val_accuracy": [76.0, 76.5, 77.0]})
    assert verdicts.ensemble_beats_best_learner({"strong": df}, **Q).label == "supported"
    worse = df.assign(val_accuracy=[0.0, 77.5, 70.0])
    assert verdicts.ensemble_beats_best_learner({"weak": worse}, **Q).label == "not resolved"
    clearly_worse = df.assign(val_accuracy=[70.0, 71.0, 72.0])
    assert verdicts.ensemble_beats_best_learner({"weak": clearly_worse}, **Q).label == "contradicted"


def _curves(errors_by_run, variant="NL", n_gen=2):
    rows = []
    for run, errs in enumerate(errors_by_run):
        for k, e in enumerate(errs):
            phase = "initial" if k == 0 else "generation" if k <= n_gen else "refinement"
            rows.append({"variant": variant, "run": f"{variant}{run}", "seed": run, "k": k, "phase": phase,
                         "iteration": k if k <= n_gen else k - n_gen, "misclassified_val": e, "n_val": 1000,
                         "n_train": 2000, "diversity_train": 0.1 + 0.01 * k})
    return pd.DataFrame(rows)


def test_improvement_after_iteration_six_and_its_opposite():
    falling = _curves([[300, 280, 260] + [250 - (5 + r) * i for i in range(10)] for r in range(3)])
    flat = _curves([[300, 280, 260] + [250] * 6 + [260 + 2 * r] * 4 for r in range(3)], variant="LL")
    comps = verdicts.improves_after(pd.concat([falling, flat]).query("phase == 'refinement'"), 6)
    assert verdicts.keeps_improving(comps["NL"], 6, True, "NL", 5.0, **Q).label == "supported"
    assert verdicts.keeps_improving(comps["LL"], 6, False, "LL", 5.0, **Q).label == "supported"
    assert verdicts.keeps_improving(comps["NL"], 6, False, "NL", 5.0, **Q).label == "contradicted"
    assert verdicts.keeps_improving(comps["LL"], 6, True, "LL", 5.0, **Q).label == "contradicted"
    assert verdicts.keeps_improving(None, 6, True, "NL", 5.0, **Q).label == "not testable at this budget"


def test_refinement_course_finds_the_rise_and_the_return():
    c = _curves([[280, 260, 240, 300, 320, 290, 250, 240, 230]])
    row = refinement_course(c).iloc[0]
    assert row["after_generation"] == 24.0 and row["peak"] == 32.0 and row["last"] == 23.0
    assert row["back_at"] == 5  # refinement iteration 5 is the first at or below 24 %
    never = refinement_course(_curves([[280, 260, 240, 300, 320]])).iloc[0]
    assert np.isnan(never["back_at"])


def test_refinement_learners_flags_constant_outputs():
    c = _curves([[280, 260, 240, 300, 320]]).assign(learner_misclassified_train=[500, 600, 700, 1000, 900],
                                                    learner_misclassified_val=[250, 300, 350, 500, 450],
                                                    active_set_size=400)
    out = refinement_learners(c).loc["NL"]
    assert out["learners"] == 2 and out["constant_share"] == 0.5 and out["train_error"] == 47.5


def testdiversity_trend_note_reports_how_diversity_follows_the_iteration():
    rising = _curves([[300, 280, 260, 250, 240, 230, 220]]).query("phase == 'refinement'")
    assert "NL +1.00" in diversity_trend_note(rising)
    falling = rising.assign(diversity_train=rising["diversity_train"].to_numpy()[::-1])
    assert "NL -1.00" in diversity_trend_note(falling)
    assert diversity_trend_note(rising.iloc[0:0]) == ""


def _iterations(per_run):
    """Refinement curves: per run a list of (diversity, validation error) pairs, one per iteration."""
    return pd.DataFrame([{"run": r, "variant": "NL", "iteration": i, "diversity_train": d, "misclassified_val": e}
                         for r, pairs in enumerate(per_run) for i, (d, e) in enumerate(pairs)])


def test_diversity_rising_as_error_falls_is_judged_on_a_correlation_scale():
    falling = [[(1, 30), (2, 28), (3, 29), (4, 25), (5, 24)], [(1, 31), (2, 29), (4, 26), (3, 27), (5, 25)],
               [(2, 30), (1, 31), (3, 28), (4, 27), (5, 27.5)]]  # ρ −0.9, −1, −0.9
    v = verdicts.diversity_grows_as_error_falls(_iterations(falling), **Q)
    (e,) = v.effects
    assert v.label == "supported" and -1 <= e.low <= e.high < 0
    mixed = [[(1, 30), (2, 28), (3, 27), (4, 25)], [(1, 25), (2, 27), (3, 28), (4, 30)],
             [(1, 30), (2, 31), (3, 28), (4, 29)]]
    v = verdicts.diversity_grows_as_error_falls(_iterations(mixed), **Q)
    (e,) = v.effects
    assert v.label == "not resolved" and -1 <= e.low < 0 < e.high <= 1  # the plain t-interval left [-1, 1]
