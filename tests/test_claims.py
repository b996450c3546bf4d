"""Chapter 3's claim tests on synthetic curves with known answers."""

import pandas as pd

from harness import verdicts as V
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
    sep = claims.per_run(_curves({("a", "E"): [[10], [11.5], [12]], ("b", "E"): [[0], [1], [2]]}))
    e = claims.compare(sep, "a", "b", "E", "final")
    assert e.paired and e.low > 0 and abs(e.estimate - 61 / 6) < 1e-9
    assert V.directional(e, +1, profile="full").label == "supported"
    assert V.directional(claims.compare(sep, "b", "a", "E", "final"), +1, profile="full").label == "contradicted"
    over = claims.per_run(_curves({("a", "E"): [[0], [5], [10]], ("b", "E"): [[1], [6], [8]]}))
    e = claims.compare(over, "a", "b", "E", "final")
    assert e.low < 0 < e.high and V.directional(e, +1, profile="full").label == "not resolved"
    # two seeds a side never resolve, however far apart
    two = claims.per_run(_curves({("a", "E"): [[100], [101]], ("b", "E"): [[0], [1]]}))
    assert V.directional(claims.compare(two, "a", "b", "E", "final"), +1, profile="full").label == "not resolved"
    assert claims.compare(two, "a", "missing", "E", "final") is None


def test_claims_table_from_fixture_curves():
    """Chapter 3's claims rebuilt from a few runs: speed claims judged at a reduced budget, end-of-training
    claims not testable, every cell with n, the effect and its interval."""
    class Ctx:
        profile = "quick"
        reference = {"Fig 3.4": {"statements": [{"id": "hopper", "text": "considerably faster (line 1)"}]}}
        cfg = {"algorithms": {"cdsac": {"label": "C-DSAC"}, "sac": {"label": "SAC"}}}

    spec = {("cdsac", "Hopper-v4"): [[5, 9, 9, 9], [6.5, 9, 9, 9], [7, 9, 9, 9]],
            ("sac", "Hopper-v4"): [[0, 9, 9, 9], [1, 9, 9, 9], [2, 9, 9, 9]],
            ("cdsac", "Walker2d-v4"): [[1, 2], [1, 2], [1, 2]], ("sac", "Walker2d-v4"): [[1, 2], [1, 2], [1, 2]]}
    curves = _curves(spec)
    orig = claims.common.curves
    claims.common.curves = lambda ctx, experiment="matrix": curves if experiment == "matrix" else curves.iloc[0:0]
    try:
        verdicts = {v.claim.split(":")[0]: v for v in claims.evaluate(Ctx())}
    finally:
        claims.common.curves = orig
    hopper = verdicts["Hopper"]
    assert hopper.label == "supported" and hopper.quote == "considerably faster (line 1)"
    assert hopper.cell().startswith("supported at this budget (area under the curve to 4k steps C-DSAC − SAC +1, 95 % CI [+1, +1]")
    assert "(n = 3/3 paired)" in hopper.cell()
    assert verdicts["Walker2d"].label == "not testable at this budget" and "2k of 1M steps" in verdicts["Walker2d"].cell()
    assert verdicts["Humanoid"].cell() == "not testable at this budget (not run)"


def test_humanoid_at_a_reduced_budget_is_judged_by_its_lead(monkeypatch):
    """Humanoid below 1M steps: the lead by area under the curve and by the best model, both paired;
    where each arm's best model stands against 5730 is stated, not judged."""
    from harness.report import ReportContext

    def case(cd_auc, sac_auc, cd_best, sac_best):
        spec = {("cdsac", "Humanoid-v4"): [[v, v] for v in cd_auc], ("sac", "Humanoid-v4"): [[v, v] for v in sac_auc]}
        recs = pd.DataFrame([{"algorithm": a, "env": "Humanoid-v4", "seed": s, "state": "complete",
                              "best_model_eval_mean": v}
                             for a, vals in (("cdsac", cd_best), ("sac", sac_best)) for s, v in enumerate(vals)])
        curves = _curves(spec)
        monkeypatch.setattr(claims.common, "curves", lambda ctx, experiment="matrix": curves if experiment == "matrix"
                            else curves.iloc[0:0])
        monkeypatch.setattr(claims.common, "records", lambda ctx, experiment="matrix": recs)
        ctx = ReportContext("ch3", "medium", None, {"algorithms": {}}, {}, None)
        return {v.claim.split(":")[0]: v for v in claims.evaluate(ctx)}["Humanoid"]

    ahead = case([900, 950, 1000], [500, 520, 610], [5000, 5200, 5100], [3000, 2500, 2800])
    assert ahead.label == "supported" and ahead.claim == claims.HUMANOID_CLAIM
    assert "C-DSAC 5100 (89 % of the thesis's 5730 at 1M), SAC 2767 (48 %)" in ahead.note
    assert "(n = 3/3 paired)" in ahead.cell()
    behind = case([500, 520, 610], [900, 950, 1000], [3000, 2500, 2800], [5000, 5200, 5100])
    assert behind.label == "contradicted"
    split = case([900, 950, 1000], [500, 520, 610], [3000, 2500, 2800], [5000, 5200, 5100])
    assert split.label == "contradicted"  # a conjunction: one measure against the claim is enough
