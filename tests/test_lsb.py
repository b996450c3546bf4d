"""Tests of Latent Space Boosting (thesis Algorithm 7.1, agents.ensembles.lsb)."""

import copy

import numpy as np
import pytest
import torch

import agents.ensembles.lsb.algorithm as lsb  # the module whose fit() the spies below patch
from agents.ensembles.lsb import (
    LatentSpaceBoosting,
    LSBConfig,
    build_extractor,
    diversity_term,
    fit_latent_learner,
    fit_single_learner,
    mean_parameters,
    misclassified_indices,
    partition,
)
from imagedata import load_digits_dataset

torch.set_num_threads(1)

# tiny learners on 8x8 digits: a 3-unit latent space is a real bottleneck for one learner, so the
# concatenated features of several can do better
TINY = dict(extractor="mlp", mlp_layers=(), latent_dim=3, epochs=15, learning_rate=1e-2,
            combiner_layers=(32,), combiner_epochs=30, combiner_learning_rate=1e-2)


@pytest.fixture(scope="module")
def digits():
    d = load_digits_dataset(seed=0)
    return d.x_train, d.y_train, d.x_test, d.y_test


@pytest.fixture(scope="module")
def boosted(digits):
    """p = 2 initial learners plus two added ones; records each learner's weights when it was
    fitted and the extractors' weights around every combination-layer fit."""
    x, y, _, _ = digits
    cfg = LSBConfig(p=2, max_learners=4, delta=0.01, seed=0, **TINY)
    model = LatentSpaceBoosting(cfg)
    at_fit, around_combiner = [], []
    real_fit_learner, real_fit_combiner = lsb.fit_latent_learner, lsb.fit_combiner

    def spy_learner(*args, **kwargs):
        learner = real_fit_learner(*args, **kwargs)
        at_fit.append(copy.deepcopy(learner.extractor.state_dict()))
        return learner

    def spy_combiner(*args, **kwargs):
        before = [copy.deepcopy(lr.extractor.state_dict()) for lr in model.learners]
        combiner = real_fit_combiner(*args, **kwargs)
        after = [copy.deepcopy(lr.extractor.state_dict()) for lr in model.learners]
        around_combiner.append((before, after, combiner))
        return combiner

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(lsb, "fit_latent_learner", spy_learner)
        mp.setattr(lsb, "fit_combiner", spy_combiner)
        model.fit(x, y)
    return model, at_fit, around_combiner


def _same_state(a, b):
    return a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


# ------------------------------------------------------------------------------ diversity term


@pytest.mark.parametrize("norm", ["sum", "mean"])
def test_diversity_term_gradient_matches_finite_differences(norm):
    torch.manual_seed(0)
    w = [torch.randn(3, 4, dtype=torch.float64, requires_grad=True), torch.randn(5, dtype=torch.float64, requires_grad=True)]
    ref = [torch.randn(3, 4, dtype=torch.float64), torch.randn(5, dtype=torch.float64)]
    delta = 0.7
    val = diversity_term(w, ref, delta, norm)
    val.backward()
    grads = [t.grad.clone() for t in w]
    assert all(g.abs().sum() > 0 for g in grads)
    eps = 1e-6
    for i, t in enumerate(w):
        for j in range(t.numel()):
            with torch.no_grad():
                flat = t.view(-1)
                old = flat[j].item()
                flat[j] = old + eps
                up = diversity_term(w, ref, delta, norm).item()
                flat[j] = old - eps
                down = diversity_term(w, ref, delta, norm).item()
                flat[j] = old
            assert grads[i].view(-1)[j].item() == pytest.approx((up - down) / (2 * eps), rel=1e-6, abs=1e-8)
    # the sign of (7.3): lowering the objective moves w away from w_bar
    n = 17 if norm == "mean" else 1
    for g, t, r in zip(grads, w, ref):
        torch.testing.assert_close(g, -2 * delta * (t.detach() - r) / n)


def test_diversity_term_reaches_a_real_learners_parameters(digits):
    x, y, _, _ = digits
    cfg = LSBConfig(**TINY)
    g1, g2, g = (build_extractor((1, 8, 8), cfg) for _ in range(3))
    ref = mean_parameters([g1, g2])
    for r, a, b in zip(ref, g1.parameters(), g2.parameters()):
        torch.testing.assert_close(r, (a.detach() + b.detach()) / 2)
    diversity_term(list(g.parameters()), ref, 0.5).backward()
    for p, r in zip(g.parameters(), ref):
        assert p.grad is not None and p.grad.abs().sum() > 0
        torch.testing.assert_close(p.grad, -2 * 0.5 * (p.detach() - r))
    assert diversity_term(list(g.parameters()), ref, 0.0).item() == 0.0


def test_diversity_term_pushes_the_fitted_learner_away(digits):
    x, y, _, _ = digits
    cfg = LSBConfig(**{**TINY, "epochs": 5})
    xs, ys = x[:300], y[:300]
    others = [fit_latent_learner(xs, ys, 10, cfg, seed=s).extractor for s in (1, 2)]
    ref = mean_parameters(others)
    plain = fit_latent_learner(xs, ys, 10, cfg, seed=3, reference=ref, delta=0.0)
    pushed = fit_latent_learner(xs, ys, 10, cfg, seed=3, reference=ref, delta=0.05)
    assert pushed.distance_to_mean > plain.distance_to_mean
    assert not _same_state(plain.extractor.state_dict(), pushed.extractor.state_dict())
    # the earlier learners serve as a fixed reference and are not changed
    for r, a, b in zip(ref, *(o.parameters() for o in others)):
        torch.testing.assert_close(r, (a + b) / 2)


# ------------------------------------------------------------------------------- the algorithm


def test_extractors_frozen_while_combination_layer_trains(boosted):
    model, at_fit, around = boosted
    assert len(around) == 3  # after the initial learners, then after each added one
    for before, after, _ in around:
        assert before and all(_same_state(b, a) for b, a in zip(before, after))
    # and every extractor still has exactly the weights it had when it was fitted
    assert len(at_fit) == len(model.learners) == 4
    for state, learner in zip(at_fit, model.learners):
        assert _same_state(state, learner.extractor.state_dict())
        assert not any(p.requires_grad for p in learner.extractor.parameters())


def test_misclassified_set_is_exactly_the_current_ensembles_errors(boosted, digits):
    x, y, _, _ = digits
    model, _, _ = boosted
    assert [len(s) for s in model.working_sets[:2]] == [len(x) // 2 + len(x) % 2, len(x) // 2]
    for q in (2, 3):  # the ensemble of q learners chose the working set of learner q + 1
        wrong = np.flatnonzero(model.predict(x, n_learners=q) != y)
        assert 0 < len(wrong) < len(x)
        np.testing.assert_array_equal(model.working_sets[q], wrong)
        assert model.history[q - 1].working_set_size == len(wrong)
        assert model.history[q - 2].train_accuracy == pytest.approx(1 - len(wrong) / len(x))


def test_misclassified_indices_hand_example():
    np.testing.assert_array_equal(misclassified_indices(np.array([0, 2, 1, 1]), np.array([0, 1, 1, 2])), [1, 3])
    with pytest.raises(ValueError, match="same shape"):
        misclassified_indices(np.array([0, 1]), np.array([0, 1, 2]))


def test_two_added_learners_beat_a_single_learner_on_held_out_digits(boosted, digits):
    x, y, x_te, y_te = digits
    model, _, _ = boosted
    assert [r.n_learners for r in model.history] == [2, 3, 4]
    assert [r.added for r in model.history] == ["initial", "diverse", "diverse"]
    assert model.stop_reason == "max_learners" and model.n_learners == 4
    assert model.score(x, y) == pytest.approx(model.history[-1].train_accuracy)
    # on the 450 test images, which no model saw: a 3-unit latent space holds one learner back, the
    # four learners' 12 features do not (measured: 0.93 against 0.83, about 5 standard errors of a
    # difference of two accuracies on 450 images; seeds 1 and 2 give 0.90 against 0.67, 0.93 against 0.62)
    single = fit_single_learner(x, y, model.config)
    single_test = float(np.mean(single.predict(x_te) == y_te))
    assert model.score(x_te, y_te) > single_test + 0.05
    # and the two added learners, not the initial pair alone, make the difference
    assert model.score(x_te, y_te) > model.score(x_te, y_te, n_learners=2) + 0.03


def test_parameter_counts(boosted):
    model, _, _ = boosted
    counts = model.parameter_counts()
    one_extractor = 64 * 3 + 3  # 8x8 pixels -> 3 latent units
    assert counts["extractors"] == [one_extractor] * 4
    assert counts["heads"] == [3 * 10 + 10] * 4
    assert counts["combiner"] == (4 * 3 * 32 + 32) + (32 * 10 + 10)
    assert counts["total"] == 4 * one_extractor + counts["combiner"] == model.history[-1].n_parameters
    assert counts["single_learner"] == one_extractor + 40
    assert model.parameter_counts(n_learners=2)["total"] == model.history[0].n_parameters


def test_same_seed_same_history_and_seed_matters(digits):
    x, y, _, _ = digits
    xs, ys = x[:400], y[:400]
    cfg = dict(TINY, epochs=4, combiner_epochs=5, p=2, max_learners=3, delta=0.01, extractor="cnn",
               conv_layers=(2,), partition="stratified")

    def run(seed):
        m = LatentSpaceBoosting(LSBConfig(seed=seed, **cfg)).fit(xs, ys, x[400:500], y[400:500])
        return [{k: v for k, v in r.items() if k != "seconds"} for r in m.history_dicts()], m

    h1, m1 = run(5)
    h2, m2 = run(5)
    assert h1 == h2
    np.testing.assert_array_equal(m1.decision_function(x[500:600]), m2.decision_function(x[500:600]))
    h3, _ = run(6)
    assert h3 != h1


def _stopping_run(digits, **overrides):
    x, y, _, _ = digits
    cfg = LSBConfig(**{**TINY, "epochs": 3, "combiner_epochs": 4}, p=1, max_learners=4, seed=1, **overrides)
    return LatentSpaceBoosting(cfg).fit(x[:300], y[:300], x[300:450], y[300:450])


def test_validation_stopping_without_improvement_stops_and_keeps_the_initial_ensemble(digits):
    # no added learner can raise the validation accuracy by more than 1 (100 %): the first one stops the loop
    m = _stopping_run(digits, patience=1, min_improvement=1.0)
    assert m.stop_reason == "no_improvement"
    assert [r.n_learners for r in m.history] == [1, 2] and len(m.learners) == 2
    assert m.n_learners == m.best_n_learners == 1
    x, y, _, _ = digits
    assert m.score(x[300:450], y[300:450]) == pytest.approx(m.history[0].val_accuracy)


def test_validation_stopping_runs_to_max_learners_and_restores_the_earliest_best(digits):
    # patience 3 = every possible added learner: the loop cannot stop early
    m = _stopping_run(digits, patience=3)
    vals = [r.val_accuracy for r in m.history]
    assert m.stop_reason == "max_learners" and len(m.learners) == 4 and len(vals) == 4
    assert all(v is not None for v in vals)
    assert m.n_learners == m.history[int(np.argmax(vals))].n_learners  # np.argmax: the earliest best
    assert m.n_learners < 4  # measured: the fourth learner lowers the validation accuracy (0.51 -> 0.39)
    x, y, _, _ = digits
    assert m.score(x[300:450], y[300:450]) == pytest.approx(max(vals))
    full = _stopping_run(digits, patience=3, restore_best=False)
    assert full.n_learners == len(full.learners) == 4


def test_partition_is_disjoint_and_balanced():
    y = np.repeat(np.arange(3), [10, 7, 5])
    for method in ("random", "stratified"):
        parts = partition(y, 4, seed=0, method=method)
        allidx = np.concatenate(parts)
        assert sorted(allidx) == list(range(len(y)))
        assert max(map(len, parts)) - min(map(len, parts)) <= 1
    # stratified: every class is shared out with at most one point difference between parts
    for p in (2, 3):
        counts = np.array([np.bincount(y[part], minlength=3) for part in partition(y, p, 0, "stratified")])
        assert np.all(counts.max(0) - counts.min(0) <= 1)
    first, second = partition(y, 3, seed=1), partition(y, 3, seed=2)
    assert any(not np.array_equal(a, b) for a, b in zip(first, second))


# ------------------------------------------------------------------------------------ bad inputs


@pytest.mark.parametrize("kwargs, match", [
    (dict(p=0), "p must"),
    (dict(p=2.5), "p must"),
    (dict(delta=-0.1), "delta must"),
    (dict(delta=float("nan")), "delta must"),
    (dict(extractor="resnet"), "extractor must.*'resnet'"),
    (dict(partition="sorted"), "partition must"),
    (dict(diversity_params="heads"), "diversity_params must"),
    (dict(diversity_norm="max"), "diversity_norm must"),
    (dict(activation="gelu"), "activation must"),
    (dict(p=4, max_learners=3), "max_learners must be >= p"),
    (dict(latent_dim=0), "latent_dim must"),
    (dict(learning_rate=0.0), "learning_rate must"),
    (dict(filter_size=(3,)), "filter_size must"),
    (dict(combiner_layers=(8, 0)), "combiner_layers must"),
])
def test_bad_config_raises(kwargs, match):
    with pytest.raises(ValueError, match=match):
        LSBConfig(**kwargs)


def test_bad_data_raises(digits):
    x, y, _, _ = digits
    model = LatentSpaceBoosting(p=2, max_learners=2, **TINY)
    with pytest.raises(ValueError, match=r"\(N, C, H, W\).*\(10, 64\)"):
        model.fit(x[:10].reshape(10, 64), y[:10])
    with pytest.raises(ValueError, match="one label per image"):
        model.fit(x[:10], y[:9])
    with pytest.raises(ValueError, match="must lie in 0"):
        model.fit(x[:10], y[:10] - 5)
    with pytest.raises(ValueError, match="integer class indices"):
        model.fit(x[:10], y[:10] + 0.5)
    with pytest.raises(ValueError, match="both x_val and y_val"):
        model.fit(x[:10], y[:10], x_val=x[:5])
    with pytest.raises(ValueError, match="x_val images must have"):
        model.fit(x[:10], y[:10], x[:5, :, :4], y[:5])
    with pytest.raises(ValueError, match="at least p training points"):
        LatentSpaceBoosting(p=3, max_learners=3, **TINY).fit(x[:2], y[:2])
    with pytest.raises(ValueError, match="n_classes must"):
        model.fit(x[:10], y[:10], n_classes=1)
    with pytest.raises(RuntimeError, match="fit"):
        model.predict(x[:3])


def test_bad_prediction_inputs_raise(boosted, digits):
    x, _, _, _ = digits
    model, _, _ = boosted
    with pytest.raises(ValueError, match="n_learners must be one of"):
        model.predict(x[:3], n_learners=7)
    with pytest.raises(ValueError, match="x must be images"):
        model.predict(x[:3, :, :4])


def test_diversity_on_all_parameters_measures_extractor_and_head(digits):
    x, y, _, _ = digits
    cfg = LSBConfig(**{**TINY, "epochs": 2, "combiner_epochs": 2}, p=1, max_learners=2, delta=0.01,
                    diversity_params="all")
    m = LatentSpaceBoosting(cfg).fit(x[:200], y[:200])
    first, second = m.learners
    # with one learner in G, w_bar(G) is that learner's parameters
    w1 = torch.cat([p.flatten() for p in [*first.extractor.parameters(), *first.head.parameters()]])
    w2 = torch.cat([p.flatten() for p in [*second.extractor.parameters(), *second.head.parameters()]])
    assert second.distance_to_mean == pytest.approx(float(((w2 - w1) ** 2).sum()), rel=1e-5)
    assert m.history[-1].distance_to_mean == second.distance_to_mean
    e1 = torch.cat([p.flatten() for p in first.extractor.parameters()])
    e2 = torch.cat([p.flatten() for p in second.extractor.parameters()])
    assert second.distance_to_mean > float(((e2 - e1) ** 2).sum())
