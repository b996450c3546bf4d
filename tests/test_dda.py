"""Tests of the DDA building blocks (base learners, diversity, bootstrapping) and the loop."""

from dataclasses import replace

import numpy as np
import pytest
import torch

from agents.ensembles.dda import (
    DDAConfig,
    DegenerateLearnerError,
    average_diversity,
    bootstrap_data,
    dda,
    diversity,
    learner_diagnostics,
    misclassified,
)
from agents.ensembles.learners import (
    TABLE_6_9_GENERATION,
    TABLE_6_9_REFINEMENT,
    TABLE_6_10_STRONG,
    TABLE_6_10_WEAK,
    LearnerConfig,
    VGGNet,
    bce_loss,
    fit_base_learner,
    linear_loss,
)
from agents.ensembles.master import active_set
from imagedata import binary_pair, load_digits_dataset

torch.set_num_threads(1)


# --------------------------------------------------------------------------------- diversity


def test_diversity_hand_computed():
    # two learners, alpha = (0.75, 0.25)
    H = np.array([[0.8, -0.4], [0.2, -1.0], [-0.6, 1.0]])
    y = np.array([1, -1, 1])
    alpha = np.array([0.75, 0.25])
    # x1: f^=0.5 -> f=+1, sum alpha y h = 0.5   -> 0.5 - 0.25 = 0.25
    # x2: f^=-0.1 -> f=-1 (right), sum = 0.1   -> 0.5 - 0.05 = 0.45
    # x3: f^=-0.2 -> f=-1 (wrong), sum = -0.2  -> -0.5 + 0.1 = -0.4
    np.testing.assert_allclose(diversity(H, y, alpha), [0.25, 0.45, -0.4])
    assert average_diversity(H, y, alpha) == pytest.approx(0.1)
    # with classifier outputs sign(h_i) as in the original definition
    # x1: sum alpha y sign(h) = 0.75 - 0.25 = 0.5 -> 0.25; x2: -(0.75 - 0.25) = -0.5 -> 0.75;
    # x3: -0.75 + 0.25 = -0.5 -> -0.5 + 0.25 = -0.25
    np.testing.assert_allclose(diversity(H, y, alpha, classifier_outputs=True), [0.25, 0.75, -0.25])


def test_diversity_negative_exactly_where_ensemble_errs():
    rng = np.random.default_rng(0)
    H = np.sign(rng.normal(size=(200, 5)))  # classifier outputs: the original setting
    y = rng.choice([-1, 1], 200)
    alpha = rng.dirichlet(np.ones(5))
    div = diversity(H, y, alpha, classifier_outputs=True)
    wrong = misclassified(H @ alpha, y)
    assert np.all(div[wrong] <= 0) and np.all(div[~wrong] >= 0)
    # G = (1 - E[sign(gamma)]) / 2 with gamma = sign(div) - 2 div
    gamma = np.sign(div) - 2 * div
    assert np.mean(wrong) == pytest.approx(0.5 * (1 - np.mean(np.sign(gamma))))


# ------------------------------------------------------------------------------ bootstrapping


@pytest.mark.parametrize("sample_from", ["complement", "all"])
def test_error_based_bootstrap_contains_every_misclassified_point(sample_from):
    rng = np.random.default_rng(1)
    y = rng.choice([-1, 1], 500)
    scores = y * rng.uniform(-0.3, 1.0, 500)  # about a quarter misclassified
    scores[:3] = 0.0  # undecided points count as errors
    wrong = np.flatnonzero(misclassified(scores, y))
    assert 50 < wrong.size < 250
    S = bootstrap_data(scores, y, rng, sample_from=sample_from)
    assert S.size == y.size
    assert np.isin(wrong, S).all()
    if sample_from == "complement":
        # exactly one copy of each misclassified point, the rest from T \ M
        assert np.isin(S, wrong).sum() == wrong.size
    with pytest.raises(ValueError, match="sample_from"):
        bootstrap_data(scores, y, rng, sample_from="some")


def test_bootstrap_all_wrong_returns_all():
    y = np.array([1, 1, -1, -1])
    S = bootstrap_data(-y.astype(float), y, np.random.default_rng(0))
    assert sorted(S.tolist()) == [0, 1, 2, 3]


# ------------------------------------------------------------------------------ base learners


@pytest.mark.parametrize("last", ["tanh", "sigmoid", "relu"])
def test_learner_output_in_range_for_cifar_shape(last):
    cfg = LearnerConfig(last_activation=last)
    net = VGGNet((3, 32, 32), cfg)
    with torch.no_grad():
        out = net(torch.randn(7, 3, 32, 32) * 5)
    assert out.shape == (7,)
    assert float(out.min()) >= -1.0 and float(out.max()) <= 1.0
    # three 2x2 poolings on 32x32 leave 4x4 maps of 16 channels before FC (8, 1)
    assert net.head[1].in_features == 16 * 4 * 4 and net.head[1].out_features == 8


def test_table_presets():
    assert TABLE_6_9_GENERATION.conv_layers == (32, 32, 16) and TABLE_6_9_GENERATION.epochs == 5
    assert TABLE_6_9_REFINEMENT.epochs == 8 and TABLE_6_9_REFINEMENT.batch_size == 50
    assert TABLE_6_10_STRONG.last_activation == "sigmoid" and TABLE_6_10_STRONG.fc_layers == (15, 1)
    assert TABLE_6_10_WEAK.last_activation == "relu" and TABLE_6_10_WEAK.conv_layers == (64, 32, 32)
    with pytest.raises(ValueError, match="fc_layers must end"):
        LearnerConfig(fc_layers=(8, 2))
    with pytest.raises(ValueError, match="loss must be one of"):
        LearnerConfig(loss="hinge")


def test_losses_match_formulas():
    h = torch.tensor([0.6, -0.2, 1.0])
    y = torch.tensor([1.0, -1.0, -1.0])
    eps = 1e-7
    p = np.clip((h.numpy() + 1) / 2, eps, 1 - eps)
    t = (y.numpy() + 1) / 2
    expected = -np.mean(t * np.log(p + eps) + (1 - t) * np.log(1 - p + eps))  # (6.17)
    assert float(bce_loss(h, y)) == pytest.approx(expected, rel=1e-5)
    u = torch.tensor([0.5, 0.25, 0.25])
    # the batch mean of u_j * (-y_j h_j): a batch's pull is proportional to the weight it holds
    assert float(linear_loss(h, y, u)) == pytest.approx(-(0.5 * 0.6 + 0.25 * 0.2 - 0.25 * 1.0) / 3)
    w = torch.tensor([2.0, 0.0, 1.0])
    ll = t * np.log(p + eps) + (1 - t) * np.log(1 - p + eps)
    assert float(bce_loss(h, y, w)) == pytest.approx(-np.mean(w.numpy() * ll), rel=1e-5)


@pytest.fixture(scope="module")
def digits_pair():
    return binary_pair(load_digits_dataset(), 3, 8, seed=0)


SMALL = LearnerConfig(conv_layers=(8, 8), fc_layers=(8, 1), batch_size=25, epochs=3, learning_rate=3e-3)


def test_fit_base_learner_learns_and_is_seeded(digits_pair):
    p = digits_pair
    a = fit_base_learner(p.x_train, p.y_train, SMALL, seed=3)
    b = fit_base_learner(p.x_train, p.y_train, SMALL, seed=3)
    sa = a.predict(p.x_train)
    np.testing.assert_array_equal(sa, b.predict(p.x_train))
    assert sa.dtype == np.float64 and np.all(np.abs(sa) <= 1.0)
    assert misclassified(sa, p.y_train).mean() < 0.25
    assert a.history[-1] < a.history[0]
    with pytest.raises(ValueError, match="labels must be -1 or \\+1"):
        fit_base_learner(p.x_train, (p.y_train + 1) // 2, SMALL)


# ---------------------------------------------------------------------------------- DDA loop


def _config(**kw):
    initial = LearnerConfig(conv_layers=(4,), fc_layers=(4, 1), batch_size=25, epochs=2, learning_rate=3e-3)
    refine = LearnerConfig(conv_layers=(8, 8), fc_layers=(8, 1), batch_size=10, epochs=15, learning_rate=3e-3)
    base = dict(nu=0.2, initial=initial, generation=SMALL, refinement=refine, refinement_iters=4, seed=0)
    base.update(kw)
    return DDAConfig(**base)


@pytest.mark.parametrize("variant", ["NL", "LL"])
def test_dda_improves_on_initial_learner(digits_pair, variant):
    p = digits_pair
    # LL's fresh linear-loss learners collapse to constants here (see the guard tests): let them in
    res = dda(p.x_train, p.y_train, _config(variant=variant, degenerate_action="off"), p.x_val, p.y_val)
    h = res.history
    assert h[0].phase == "initial" and h[0].n_learners == 1
    assert {r.phase for r in h[1:]} <= {"generation", "refinement"}
    assert sum(r.phase == "refinement" for r in h) == 4
    initial_errors = h[0].misclassified_train
    assert initial_errors > 10  # a weak start leaves room
    assert h[-1].misclassified_train < initial_errors
    # adding columns to (6.5) can only raise its optimum
    objs = [r.master_objective for r in h[1:]]
    assert all(b >= a - 1e-9 for a, b in zip(objs, objs[1:]))
    last = h[-1]
    assert len(last.alpha) == last.n_learners == len(res.learners)
    assert sum(last.alpha) == pytest.approx(1.0)
    assert last.active_set_size >= np.ceil(0.2 * p.n_train)
    assert last.misclassified_val is not None and last.diversity_val is not None
    assert all(b.wall_time >= a.wall_time for a, b in zip(h, h[1:]))
    # the returned ensemble reproduces the recorded training error
    assert np.count_nonzero(res.predict(p.x_train) != p.y_train) == last.misclassified_train


@pytest.mark.parametrize("sigma", [0.0, 0.2, 1.0])
def test_dda_generation_stop_rule_and_pricing_stop(digits_pair, sigma):
    p = digits_pair
    res = dda(p.x_train, p.y_train, _config(sigma=sigma, stop_eps=10.0, max_generation_iters=3))
    gen = [r for r in res.history if r.phase == "generation"]
    assert gen[0].active_overlap == 0  # R_prev is empty in the first iteration
    # line 11 of Algorithm 6.1: the phase ends after the first iteration with
    # |R cap R_prev| > sigma |R|, or after max_generation_iters
    holds = [r.active_overlap > sigma * r.active_set_size for r in gen]
    expected = holds.index(True) + 1 if True in holds else 3
    assert len(gen) == expected
    if sigma == 0.0:  # any overlap stops it: after the second iteration
        assert len(gen) == 2 and gen[1].active_overlap > 0
    if sigma == 1.0:  # |R cap R_prev| > |R| never holds
        assert len(gen) == 3
    # (6.13) with a huge epsilon: no refinement learner can improve the ensemble
    assert not any(r.phase == "refinement" for r in res.history)
    assert res.stop_reason.startswith("(6.13)")
    with pytest.raises(ValueError, match="variant must be one of"):
        DDAConfig(variant="XL")


@pytest.mark.parametrize("variant", ["NL", "LL"])
def test_dda_warm_started_master_gives_the_cold_run(digits_pair, variant):
    """MasterProblem (the default) and one cold solve_master per iteration: the same run."""
    p = digits_pair
    kw = dict(variant=variant, refinement_iters=3, degenerate_action="off")
    warm = dda(p.x_train, p.y_train, _config(**kw))
    cold = dda(p.x_train, p.y_train, _config(**kw, warm_start=False))
    assert warm.master.warm_start and not cold.master.warm_start
    assert len(warm.history) == len(cold.history) > 4
    for w, c in zip(warm.history, cold.history):
        assert (w.phase, w.n_learners, w.misclassified_train, w.active_set_size, w.fit_points) == \
               (c.phase, c.n_learners, c.misclassified_train, c.active_set_size, c.fit_points)
        if w.master_objective is not None:
            assert w.master_objective == pytest.approx(c.master_objective, abs=1e-9)
            np.testing.assert_allclose(w.alpha, c.alpha, atol=1e-9)
    # the learners were fitted on the same active sets (LL: with the same u): same outputs
    np.testing.assert_array_equal(warm.H_train, cold.H_train)
    np.testing.assert_array_equal(active_set(warm.master), active_set(cold.master))


def test_dda_fixed_generation_and_refinement_on_all_data(digits_pair):
    p = digits_pair
    res = dda(p.x_train, p.y_train, _config(generation_stop="fixed", max_generation_iters=2, refinement_iters=2,
                                            refine_on="all"), p.x_val, p.y_val)
    gen = [r for r in res.history if r.phase == "generation"]
    ref = [r for r in res.history if r.phase == "refinement"]
    assert len(gen) == 2  # "fixed" ignores line 11
    assert len(ref) == 2 and all(r.fit_points == p.n_train for r in ref)
    assert all(r.learner_misclassified_val is not None and r.beta is not None for r in ref)
    res_active = dda(p.x_train, p.y_train, _config(refinement_iters=1), p.x_val, p.y_val)
    r = [r for r in res_active.history if r.phase == "refinement"][0]
    assert r.fit_points < p.n_train  # the active set R only
    for bad in ({"refine_on": "some"}, {"generation_stop": "never"}):
        with pytest.raises(ValueError, match=repr(next(iter(bad.values())))):
            DDAConfig(**bad)


# ------------------------------------------------------------------------- degenerate learners


class _Fixed:
    """A stand-in learner whose scores are given: a constant, or the true labels shrunk."""

    n_parameters = 1

    def __init__(self, fn):
        self.fn = fn

    def predict(self, x):
        return self.fn(x)


@pytest.fixture(scope="module")
def good_learners(digits_pair):
    p = digits_pair
    return [fit_base_learner(p.x_train, p.y_train, SMALL, seed=s) for s in (11, 12)]


def _scripted_fit(plan, good=()):
    """A ``fit`` that returns, call after call, a constant learner ("c+"/"c-") or a real one
    ("ok": the next of ``good``, learners fitted on all of T beforehand)."""
    calls = []

    def fit(x, y, cfg, sample_weight=None, seed=0):
        kind = plan[min(len(calls), len(plan) - 1)]
        calls.append((kind, len(x), seed))
        if kind == "ok":
            return good[sum(k == "ok" for k, _, _ in calls[:-1]) % len(good)]
        c = 1.0 if kind == "c+" else -1.0
        return _Fixed(lambda xx: np.full(len(xx), c * 0.999))

    fit.calls = calls
    return fit


def test_learner_diagnostics_flags_constants_and_one_class_learners():
    y = np.array([1, -1] * 50)
    d = learner_diagnostics(np.full(100, 0.7), y)
    assert d["degenerate"] and "std" in d["reason"] and d["misclassified"] == 50
    d = learner_diagnostics(np.linspace(0.1, 0.9, 100), y)  # spread, but every point called positive
    assert d["degenerate"] and "one class" in d["reason"] and d["predicted_positive_frac"] == 1.0
    d = learner_diagnostics(0.8 * y + 0.01, y)
    assert not d["degenerate"] and d["reason"] is None and d["misclassified"] == 0
    assert d["output_std"] == pytest.approx(0.8)


def test_guard_rejects_degenerate_refinement_learners_and_refits(digits_pair, good_learners):
    """A constant learner never becomes a column: it is recorded, refitted with a new seed, and
    a good refit is taken; when every refit is degenerate the refinement phase stops."""
    p = digits_pair
    cfg = _config(use_generation_phase=False, refinement_iters=2, max_refits=2)
    fit = _scripted_fit(["ok", "c+", "ok", "c-", "c+", "c-"], good_learners)
    res = dda(p.x_train, p.y_train, cfg, p.x_val, p.y_val, fit=fit)
    assert [k for k, _, _ in fit.calls] == ["ok", "c+", "ok", "c-", "c+", "c-"]
    assert len({s for _, _, s in fit.calls}) == 6  # every refit has a seed of its own
    # columns: the initial learner and iteration 1's refit; iteration 2 stopped the phase
    assert res.H_train.shape[1] == len(res.alpha) == 2
    assert np.all(res.H_train.std(axis=0) > 0.01)
    assert res.stop_reason.startswith("degenerate learner: all 3 fits of refinement iteration 2")
    recs = res.learner_records
    assert [(r.phase, r.iteration, r.attempt, r.accepted) for r in recs] == [
        ("initial", 0, 0, True), ("refinement", 1, 0, False), ("refinement", 1, 1, True),
        ("refinement", 2, 0, False), ("refinement", 2, 1, False), ("refinement", 2, 2, False)]
    assert all(r.degenerate == (not r.accepted) for r in recs)
    assert [r.alpha for r in recs if r.accepted] == pytest.approx(list(res.alpha))
    assert all(r.alpha is None for r in recs if not r.accepted)
    ref = [h for h in res.history if h.phase == "refinement"]
    assert len(ref) == 1 and ref[0].rejected_attempts == 1
    # the diagnostics of the iteration: R's class shares and the best constant's edge
    assert 0.0 <= ref[0].active_positive_frac <= 1.0 and 0.0 <= ref[0].active_misclassified_frac <= 1.0
    assert 0.0 <= ref[0].constant_edge <= 1.0 and ref[0].learner_output_std > 0.01
    assert ref[0].learner_misclassified_fit is not None and ref[0].learner_misclassified_outside_fit is not None


def test_guard_off_lets_constants_in_and_degenerate_initial_learner_fails(digits_pair, good_learners):
    p = digits_pair
    fit = _scripted_fit(["ok", "c+", "c-"], good_learners)
    res = dda(p.x_train, p.y_train, _config(use_generation_phase=False, refinement_iters=2,
                                            degenerate_action="off"), fit=fit)
    assert res.H_train.shape[1] == 3 and [r.degenerate for r in res.learner_records] == [False, True, True]
    assert all(r.accepted for r in res.learner_records)
    with pytest.raises(DegenerateLearnerError, match="initial learner is degenerate in all 2 fits"):
        dda(p.x_train, p.y_train, _config(max_refits=1), fit=_scripted_fit(["c+"]))
    for bad in ({"degenerate_action": "warn"}, {"max_refits": -1}, {"degenerate_std": 1.5},
                {"degenerate_class_frac": 0.4}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            DDAConfig(**bad)


def test_sample_weights_are_scale_free_and_checked(digits_pair):
    """Weights are scaled to mean 1 over the fit set: u and 10 u train the same learner."""
    p = digits_pair
    w = np.random.default_rng(0).uniform(0.1, 1.0, p.n_train)
    a = fit_base_learner(p.x_train, p.y_train, SMALL, sample_weight=w, seed=1).predict(p.x_val)
    b = fit_base_learner(p.x_train, p.y_train, SMALL, sample_weight=10 * w, seed=1).predict(p.x_val)
    np.testing.assert_allclose(a, b, atol=1e-5)
    for bad in (w[:-1], -w, np.zeros_like(w), np.where(np.arange(p.n_train) == 0, np.nan, w)):
        with pytest.raises(ValueError, match="sample_weight must be"):
            fit_base_learner(p.x_train, p.y_train, SMALL, sample_weight=bad)


# -------------------------------------------------------------------- linear loss and LPBoost


def test_linear_loss_learner_collapses_to_a_constant_unless_warmed_up(digits_pair):
    """The root cause of DDA LL's constant learners, in miniature: after the generation phase, the
    u-weighted linear pricing loss (6.18) from a fresh start gives a learner whose edge is that of
    the best constant, |sum_j u_j y_j|; the same network after a cross-entropy warm-up finds a far
    larger edge on the same objective."""
    p = digits_pair
    base = dda(p.x_train, p.y_train, _config(refinement_iters=0))
    u = base.master.u
    const_edge = abs(float(np.dot(u, p.y_train)))
    refine = replace(_config().refinement, loss="linear")
    edges, stds = {}, {}
    for k in (0, 7):
        h = fit_base_learner(p.x_train, p.y_train, replace(refine, warmup_epochs=k), sample_weight=u, seed=0)
        s = h.predict(p.x_train)
        edges[k], stds[k] = float(np.dot(u * p.y_train, s)), float(s.std())
        assert len(h.history) == refine.epochs
    assert stds[0] < 0.01 and edges[0] == pytest.approx(const_edge, abs=0.02)
    assert stds[7] > 0.3 and edges[7] > const_edge + 0.3
    with pytest.raises(ValueError, match="warmup_epochs must lie in"):
        replace(refine, warmup_epochs=refine.epochs)
    with pytest.raises(ValueError, match="needs loss 'linear'"):
        replace(refine, loss="bce", warmup_epochs=2)


def test_lpboost_margin_equals_the_dual_objective():
    """LPBoost on a separable pair with nu = k/|T| (lam = 1/k): the master's objective
    rho - lam sum xi is the mean of the ensemble's k smallest margins, computed here from H and
    alpha; it equals the dual objective beta, a second solver (Clarabel) agrees on the final
    columns, and every margin is positive (the training set is separated)."""
    from agents.ensembles.dda import lpboost, lpboost_config
    from agents.ensembles.master import solve_master

    p = binary_pair(load_digits_dataset(), 4, 9, seed=0)
    n = p.n_train
    k = n // 4
    cfg = _config(nu=k / n, refinement_iters=4, stop_eps=1e-6, linear_warmup_epochs=5)
    cfg = replace(cfg, refinement=replace(cfg.refinement, epochs=8))
    lc = lpboost_config(cfg)
    assert lc.variant == "LL" and not lc.use_generation_phase and lc.refine_on == "all"
    assert lc.initial.loss == lc.refinement.loss == "linear" and lc.refinement_learner().warmup_epochs == 5
    res = lpboost(p.x_train, p.y_train, cfg, p.x_val, p.y_val)
    h = res.history
    assert h[0].phase == "initial" and all(r.phase == "refinement" for r in h[1:]) and len(h) >= 3
    assert h[0].misclassified_train > 0 == h[-1].misclassified_train  # the columns separate what one could not
    assert all(r.fit_points == n for r in h)
    m = res.master
    margins = p.y_train * (res.H_train @ res.alpha)
    assert m.objective == pytest.approx(np.sort(margins)[:k].mean(), abs=1e-9)
    assert m.objective == pytest.approx(m.beta, abs=1e-9)
    other = solve_master(res.H_train, p.y_train, k / n, "clarabel")
    assert other.objective == pytest.approx(m.objective, abs=1e-6)
    assert margins.min() > 0
    assert res.stop_reason.startswith(("(6.13)", "refinement iterations done", "degenerate learner"))


def test_keras_initialisation_has_zero_biases_and_glorot_weights():
    """init="keras" (the thesis's TensorFlow defaults): every bias 0, every weight inside the
    Glorot-uniform bound sqrt(6 / (fan_in + fan_out)); PyTorch's default init has non-zero biases."""
    from torch import nn

    cfg = replace(TABLE_6_10_WEAK, init="keras")
    net = VGGNet((3, 32, 32), cfg)
    layers = [m for m in net.modules() if isinstance(m, (nn.Conv2d, nn.Linear))]
    assert layers
    for m in layers:
        assert torch.count_nonzero(m.bias) == 0
        fan_in, fan_out = nn.init._calculate_fan_in_and_fan_out(m.weight)
        bound = (6.0 / (fan_in + fan_out)) ** 0.5
        largest = float(m.weight.detach().abs().max())
        assert largest <= bound
        assert largest > 0.5 * bound  # drawn over the whole range
    torch_net = VGGNet((3, 32, 32), TABLE_6_10_WEAK)
    assert any(torch.count_nonzero(m.bias) for m in torch_net.modules() if isinstance(m, (nn.Conv2d, nn.Linear)))
    with pytest.raises(ValueError, match="init must be one of"):
        replace(TABLE_6_10_WEAK, init="xavier")


def test_a_run_whose_initial_learner_stays_degenerate_is_recorded_not_failed(tmp_path, digits_pair):
    """The job records the outcome (no ensemble; the last fit's errors, every fit listed) instead
    of failing: rerunning it would make the same fits."""
    from types import SimpleNamespace

    from agents.ensembles.dda import DegenerateLearnerError
    from reproductions.ch6 import task as experiment

    p = digits_pair
    cfg = _config(max_refits=1)
    with pytest.raises(DegenerateLearnerError) as info:
        dda(p.x_train, p.y_train, cfg, p.x_val, p.y_val, fit=_scripted_fit(["c+"]))
    exc = info.value
    assert len(exc.learner_records) == 2 and exc.scores_train.shape == (p.n_train,)
    rows = []
    ctx = SimpleNamespace(log_row=rows.append)
    m = experiment._no_ensemble(ctx, exc, cfg, p, 1.5)
    assert m["outcome"].startswith("no ensemble") and m["n_learners"] == 0 and m["alpha"] == []
    assert m["misclassified_val"] == int((p.y_val != 1).sum())  # the constant +1 learner's errors
    assert m["n_rejected_learners"] == 2 and len(m["learners"]) == 2 and m["dda_time_s"] == 1.5
    assert len(rows) == 1 and rows[0]["misclassified_train"] == m["misclassified_train"]
