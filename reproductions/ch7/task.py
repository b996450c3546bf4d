"""One run of Latent Space Boosting (thesis Algorithm 7.1) or of a baseline: a harness task.

``run(ctx)`` is the ``entry`` of the chapter 7 methods (``reproductions.ch7.task:run``).
It loads the classification problem named by the data set's config (``ctx.dataset``, see
:func:`load_problem`), runs the method that ``ctx.params_obj`` (a :class:`LSBJobParams`) describes with
seed ``ctx.seed``, logs one row per ensemble size to ``curve.csv`` and returns the final metrics
(recorded in ``summary.json``).

Every row, whatever the method, has ``step`` (0, 1, ...), ``n_learners``, ``added`` (what the step
added), ``train_accuracy``, ``val_accuracy`` and ``test_accuracy`` (in %) of the model of that size,
``n_parameters`` (what the model needs at prediction time) and ``fit_s`` (seconds for the step).

Methods (``LSBJobParams.method``):

* ``lsb``: Algorithm 7.1 (:class:`~agents.ensembles.lsb.LatentSpaceBoosting`): p initial
  extractors on a partition of T, then one diverse extractor per round on the misclassified set,
  each round followed by a fresh combination MLP; ``delta`` weighs the diversity term of (7.3)
  (``delta = 0`` is the ablation without it). The first row is the ensemble of the p initial
  learners, then one row per added learner. The final model is the ensemble size with the best
  validation accuracy (``restore_best``); the metrics also hold the largest ensemble's numbers
  (``last_*``).
* ``single``: one extractor + head (the architecture of one LSB learner) fitted on all of T.
* ``single_big``: one extractor + head widened (convolution channels, hidden units and latent
  width scaled by one factor) until its parameter count is closest to that of an LSB ensemble of
  ``target_learners`` extractors with its combination MLP (default ``max_learners``), fitted on
  all of T.
* ``bagging``: ``n_learners`` (default ``max_learners``) learners of the LSB architecture, each
  fitted on a uniform bootstrap sample of T (|S| = |T|); the ensemble averages their heads' class
  probabilities. One row per added learner.
* ``dda``: chapter 6's DDA (:func:`agents.ensembles.dda.dda`) with its own learners, for binary
  problems only; ``dda`` holds overrides of chapter 6's :class:`reproductions.ch6.task.DDAJobParams`
  (its DDA fields and learner preset). One row per DDA iteration.

Data: training and validation images are disjoint class-stratified draws from the data set's
training split (validation drives LSB's stopping and DDA's bookkeeping), test images a
class-stratified draw from its test split; all depend on the run's seed only.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np

from agents.ensembles.sizing import widen_to_parameters
from imagedata.sampling import stratified_indices

METHODS = ("lsb", "single", "single_big", "bagging", "dda")
# LSBConfig fields that LSBJobParams sets itself (everything else goes through ``learner``)
_OWN_LSB_FIELDS = ("delta", "p", "max_learners", "patience", "seed")


def _pos_int_or_none(name: str, v) -> None:
    if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < 1):
        raise ValueError(f"{name} must be a positive integer or null; got {v!r}")


@dataclass
class LSBJobParams:
    """Parameters of one chapter 7 job (every field can be set in the chapter config)."""

    method: str = "lsb"
    # data budget: None = the data set spec's own n_train / n_val / n_test
    n_train: int | None = None
    n_val: int | None = None
    n_test: int | None = None
    # Algorithm 7.1
    delta: float = 0.0
    p: int = 4
    max_learners: int = 8
    patience: int | None = None  # None = max_learners: the curve runs to the end, the best size is kept
    # any other LSBConfig field (architecture, epochs, learning rates, combiner, partition, ...)
    learner: dict = field(default_factory=dict)
    # baselines
    target_learners: int | None = None  # single_big: the ensemble size to match (None = max_learners)
    n_learners: int | None = None  # bagging: ensemble size (None = max_learners)
    dda: dict = field(default_factory=dict)  # dda: overrides of chapter 6's DDAJobParams

    def __post_init__(self):
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}; got {self.method!r}")
        for name in ("n_train", "n_val", "n_test", "patience", "target_learners", "n_learners"):
            _pos_int_or_none(name, getattr(self, name))
        if not isinstance(self.learner, dict):
            raise ValueError(f"learner must be a mapping of LSBConfig fields; got {self.learner!r}")
        if not isinstance(self.dda, dict):
            raise ValueError(f"dda must be a mapping of chapter 6 DDAJobParams fields; got {self.dda!r}")
        # build what the method uses now, so that a bad value fails before any data is loaded
        self.lsb_config(0)
        if self.method == "dda":
            self.dda_params()

    def lsb_config(self, seed: int):
        from agents.ensembles.lsb import LSBConfig

        accepted = {f.name for f in fields(LSBConfig)}
        bad = sorted(set(self.learner) - (accepted - set(_OWN_LSB_FIELDS)))
        if bad:
            raise ValueError(f"unknown learner setting(s) {bad}; accepted: {sorted(accepted - set(_OWN_LSB_FIELDS))} "
                             f"({', '.join(_OWN_LSB_FIELDS[:-1])} are fields of their own)")
        clean = {k: tuple(v) if isinstance(v, list) else v for k, v in self.learner.items()}
        patience = self.max_learners if self.patience is None else self.patience
        return LSBConfig(**clean, delta=self.delta, p=self.p, max_learners=self.max_learners, patience=patience,
                         seed=seed)

    def dda_params(self):
        from reproductions.ch6.task import DDAJobParams

        over = dict(self.dda)
        if over.get("method", "dda") != "dda":
            raise ValueError(f"dda overrides cannot change the method; got method={over['method']!r}")
        over.pop("method", None)
        accepted = {f.name for f in fields(DDAJobParams)} - {"method", "n_train", "n_val"}
        bad = sorted(set(over) - accepted)
        if bad:
            raise ValueError(f"unknown dda setting(s) {bad}; accepted: {sorted(accepted)}")
        return DDAJobParams(method="dda", **over)


# ------------------------------------------------------------------------------------- data


@dataclass(frozen=True)
class Problem:
    """A classification problem with labels 0..M-1 (``class_names[m]`` is label m)."""

    x_train: np.ndarray
    y_train: np.ndarray
    x_val: np.ndarray
    y_val: np.ndarray
    x_test: np.ndarray
    y_test: np.ndarray
    class_names: tuple[str, ...]
    source: str

    @property
    def n_classes(self) -> int:
        return len(self.class_names)


def load_problem(spec: dict, n_train: int | None = None, n_val: int | None = None, n_test: int | None = None,
                 seed: int = 0, *, data_dir=None) -> tuple[Problem, dict]:
    """The problem a data-set config describes, with stand-ins for missing data sets.

    ``spec``: ``{dataset: name, classes: [..] or absent (every class), n_train, n_val, n_test}``,
    or an ordered list of ``{dataset, classes}`` under ``candidates`` sharing the sizes (the
    first one found is used; a stand-in's sizes are capped at what it has). Arguments override
    the spec's sizes; a size of None means every image (n_val: 0 is not allowed).
    """
    from imagedata import load_dataset
    from imagedata.common import DatasetNotFoundError, spec_candidates

    candidates = spec_candidates(spec, "problem")
    sizes = {"n_train": spec.get("n_train") if n_train is None else n_train,
             "n_val": spec.get("n_val") if n_val is None else n_val,
             "n_test": spec.get("n_test") if n_test is None else n_test}
    if sizes["n_val"] is None:
        raise ValueError("n_val must be given (validation images are held out of the training split)")
    tried, last_error = [], None
    for i, cand in enumerate(candidates):
        if not isinstance(cand, dict) or "dataset" not in cand:
            raise ValueError(f"candidate {i} must be {{dataset: name, classes: [...] (optional)}}; got {cand!r}")
        name, classes = cand["dataset"], cand.get("classes")
        if classes is not None and (not isinstance(classes, (list, tuple)) or len(classes) < 2):
            raise ValueError(f"classes of {name} must be a list of at least 2 classes or absent; got {classes!r}")
        is_cifar = name.lower().replace("_", "-") in ("cifar10", "cifar-10")
        try:
            ds = load_dataset(name, data_dir, classes=tuple(classes) if (classes and is_cifar) else None)
        except DatasetNotFoundError as exc:
            tried.append(f"{name}: {str(exc).splitlines()[0]}")
            last_error = exc
            continue
        labels = [ds.class_index(c) for c in classes] if classes else list(range(len(ds.classes)))
        if len(set(labels)) != len(labels):
            raise ValueError(f"classes of {name} must differ; got {classes!r}")
        remap = np.full(len(ds.classes), -1, dtype=np.int64)
        remap[labels] = np.arange(len(labels))
        rng = np.random.default_rng(seed)
        tr_rows = np.flatnonzero(remap[ds.y_train] >= 0)
        te_rows = np.flatnonzero(remap[ds.y_test] >= 0)
        want = dict(sizes)
        if i > 0:  # a stand-in: at most what it has (a fifth of its training split for validation)
            if want["n_val"] >= len(tr_rows):
                want["n_val"] = len(tr_rows) // 5
            if want["n_train"] is not None and want["n_train"] >= len(tr_rows) - want["n_val"]:
                want["n_train"] = None
            if want["n_test"] is not None and want["n_test"] >= len(te_rows):
                want["n_test"] = None
        y_tr_all = remap[ds.y_train[tr_rows]]
        val_pick = stratified_indices(y_tr_all, want["n_val"], rng, "n_val")
        rest = np.setdiff1d(np.arange(len(tr_rows)), val_pick)
        if len(rest) == 0:
            raise ValueError(f"n_val = {want['n_val']} leaves no training images of {name}")
        train_pick = rest[stratified_indices(y_tr_all[rest], want["n_train"], rng, "n_train")]
        test_pick = stratified_indices(remap[ds.y_test[te_rows]], want["n_test"], rng, "n_test")
        rows_tr, rows_va, rows_te = tr_rows[train_pick], tr_rows[val_pick], te_rows[test_pick]
        prob = Problem(ds.x_train[rows_tr], remap[ds.y_train[rows_tr]], ds.x_train[rows_va], remap[ds.y_train[rows_va]],
                       ds.x_test[rows_te], remap[ds.y_test[rows_te]], tuple(ds.classes[j] for j in labels), ds.source)
        info = {"dataset": name, "classes": [ds.classes[j] for j in labels], "source": ds.source,
                "wanted": candidates[0]["dataset"], "stand_in": i > 0, "tried": tried,
                "n_train": len(rows_tr), "n_val": len(rows_va), "n_test": len(rows_te)}
        return prob, info
    raise last_error  # type: ignore[misc]


# ---------------------------------------------------------------------------------- helpers


def widened(config, factor: float):
    """``config`` with convolution channels, hidden units (extractor MLP, head) and latent width
    scaled by ``factor`` (each at least 1)."""
    def s(t):
        return tuple(max(1, int(round(c * factor))) for c in t)

    return replace(config, conv_layers=s(config.conv_layers), mlp_layers=s(config.mlp_layers),
                   head_layers=s(config.head_layers), latent_dim=max(1, int(round(config.latent_dim * factor))))


def learner_parameters(config, in_shape: tuple[int, ...], n_classes: int) -> int:
    """Parameters of one extractor + head."""
    from agents.ensembles.lsb import build_extractor, build_head

    mods = (build_extractor(tuple(in_shape), config), build_head(n_classes, config))
    return int(sum(p.numel() for m in mods for p in m.parameters()))


def ensemble_parameters(config, in_shape: tuple[int, ...], n_classes: int, n_extractors: int) -> int:
    """Parameters an LSB ensemble of ``n_extractors`` extractors needs at prediction time
    (extractors and combination MLP, as :meth:`LatentSpaceBoosting.parameter_counts`)."""
    from agents.ensembles.lsb import build_combiner, build_extractor

    ext = sum(p.numel() for p in build_extractor(tuple(in_shape), config).parameters())
    comb = sum(p.numel() for p in build_combiner(n_extractors, n_classes, config).parameters())
    return int(n_extractors * ext + comb)


def match_learner_parameters(config, in_shape, n_classes: int, target: int):
    """The widening of ``config`` (:func:`widened`) whose extractor + head parameter count is closest to ``target``."""
    return widen_to_parameters(config, target, lambda c: learner_parameters(c, in_shape, n_classes), widened,
                               bisection_steps=30)



def _accuracy_percent(pred: np.ndarray, y: np.ndarray) -> float:
    return 100.0 * float(np.mean(np.asarray(pred) == np.asarray(y)))


def _curve_row(step: int, n_learners: int, added: str, accuracies: tuple[float, float | None, float],
               n_parameters: int, fit_s: float, **extra) -> dict[str, Any]:
    """One ``curve.csv`` row: the model of ``n_learners`` after step ``step``; ``accuracies`` are
    (train, validation, test) in %."""
    train, val, test = accuracies
    return {"step": step, "n_learners": n_learners, "added": added, "train_accuracy": train, "val_accuracy": val,
            "test_accuracy": test, "n_parameters": int(n_parameters), "fit_s": fit_s, **extra}


# ---------------------------------------------------------------------------------- the task


def run(ctx) -> dict[str, Any]:
    """Harness entry: one method on one problem with one seed (see the module docstring)."""
    p: LSBJobParams = ctx.params_obj
    if not isinstance(p, LSBJobParams):
        raise ValueError(f"params must be a chapter 7 LSBJobParams; got {type(p).__name__}")
    t0 = time.perf_counter()
    prob, info = load_problem(ctx.dataset, p.n_train, p.n_val, p.n_test, seed=ctx.seed, data_dir=ctx.data_dir)
    load_s = time.perf_counter() - t0
    if p.method == "dda" and prob.n_classes != 2:
        raise ValueError(f"method 'dda' needs a binary problem; {info['dataset']} has {prob.n_classes} classes "
                         f"({', '.join(info['classes'])})")
    runner = {"lsb": _run_lsb, "single": _run_single, "single_big": _run_single_big, "bagging": _run_bagging,
              "dda": _run_dda}[p.method]
    t1 = time.perf_counter()
    metrics = runner(ctx, p, prob)
    metrics["fit_wall_time_s"] = time.perf_counter() - t1
    metrics.update({
        "method": p.method, "delta": p.delta if p.method == "lsb" else None,
        "data_source": info["source"], "data_set": info["dataset"], "data_stand_in": info["stand_in"],
        "data_wanted": info["wanted"], "data_classes": info["classes"], "n_classes": prob.n_classes,
        "n_train": info["n_train"], "n_val": info["n_val"], "n_test": info["n_test"], "data_load_s": load_s,
    })
    return metrics


run.params_class = LSBJobParams


def _finish(ctx, rows_total: int) -> None:
    ctx.progress(rows_total, rows_total)


def _run_lsb(ctx, p: LSBJobParams, prob: Problem) -> dict[str, Any]:
    import torch

    from agents.ensembles.lsb import LatentSpaceBoosting

    cfg = p.lsb_config(ctx.seed)
    x_test, y_test = prob.x_test, prob.y_test
    test_feats: list[np.ndarray] = []
    total = cfg.max_learners - cfg.p + 1

    def on_step(r, model: LatentSpaceBoosting) -> None:
        """One curve row per ensemble size, test accuracy included."""
        q = r.n_learners
        test_feats.extend(lr.latent(x_test) for lr in model.learners[len(test_feats):q])
        with torch.no_grad():
            te_pred = model.combiners[q](torch.from_numpy(np.concatenate(test_feats[:q], axis=1))).argmax(1).numpy()
        accuracies = (100 * r.train_accuracy, None if r.val_accuracy is None else 100 * r.val_accuracy,
                      _accuracy_percent(te_pred, y_test))
        ctx.log_row(_curve_row(len(model.history) - 1, q, r.added, accuracies, r.n_parameters, r.seconds,
                               n_extractor_parameters=r.n_extractor_parameters,
                               n_combiner_parameters=r.n_combiner_parameters, working_set_size=r.working_set_size,
                               learner_accuracy_on_working_set=100 * r.learner_accuracy_on_working_set,
                               distance_to_mean=r.distance_to_mean))
        ctx.progress(len(model.history), total)

    model = LatentSpaceBoosting(cfg).fit(prob.x_train, prob.y_train, prob.x_val, prob.y_val, n_classes=prob.n_classes,
                                         on_step=on_step)
    rows = ctx.rows
    best = next(r for r in rows if r["n_learners"] == model.n_learners)
    last = rows[-1]
    counts = model.parameter_counts()
    return {
        "train_accuracy": best["train_accuracy"], "val_accuracy": best["val_accuracy"],
        "test_accuracy": best["test_accuracy"], "n_parameters": counts["total"], "n_learners": model.n_learners,
        "last_train_accuracy": last["train_accuracy"], "last_val_accuracy": last["val_accuracy"],
        "last_test_accuracy": last["test_accuracy"], "last_n_parameters": last["n_parameters"],
        "last_n_learners": last["n_learners"],
        "initial_test_accuracy": rows[0]["test_accuracy"], "initial_n_parameters": rows[0]["n_parameters"],
        "single_learner_parameters": counts["single_learner"], "combiner_parameters": counts["combiner"],
        "stop_reason": model.stop_reason, "lsb_config": cfg.to_dict(),
        "curve_test_accuracy": [r["test_accuracy"] for r in rows],
        "curve_n_parameters": [r["n_parameters"] for r in rows],
    }


def _single_metrics(ctx, learner, prob: Problem, cfg, fit_s: float, what: str) -> dict[str, Any]:
    train, val, test = (_accuracy_percent(learner.predict(x), y)
                        for x, y in ((prob.x_train, prob.y_train), (prob.x_val, prob.y_val), (prob.x_test, prob.y_test)))
    ctx.log_row(_curve_row(0, 1, what, (train, val, test), learner.n_parameters, fit_s))
    _finish(ctx, 1)
    return {"train_accuracy": train, "val_accuracy": val, "test_accuracy": test, "n_parameters": learner.n_parameters,
            "n_learners": 1, "lsb_config": cfg.to_dict()}


def _run_single(ctx, p: LSBJobParams, prob: Problem) -> dict[str, Any]:
    from agents.ensembles.lsb import fit_single_learner

    cfg = p.lsb_config(ctx.seed)
    t0 = time.perf_counter()
    learner = fit_single_learner(prob.x_train, prob.y_train, cfg, n_classes=prob.n_classes)
    return _single_metrics(ctx, learner, prob, cfg, time.perf_counter() - t0, "single")


def _run_single_big(ctx, p: LSBJobParams, prob: Problem) -> dict[str, Any]:
    from agents.ensembles.lsb import fit_single_learner

    base = p.lsb_config(ctx.seed)
    in_shape = tuple(prob.x_train.shape[1:])
    q = p.max_learners if p.target_learners is None else p.target_learners
    target = ensemble_parameters(base, in_shape, prob.n_classes, q)
    cfg, factor = match_learner_parameters(base, in_shape, prob.n_classes, target)
    t0 = time.perf_counter()
    learner = fit_single_learner(prob.x_train, prob.y_train, cfg, n_classes=prob.n_classes)
    m = _single_metrics(ctx, learner, prob, cfg, time.perf_counter() - t0, "single_big")
    m.update({"target_parameters": target, "target_learners": q, "width_factor": factor,
              "base_learner_parameters": learner_parameters(base, in_shape, prob.n_classes)})
    return m


def _run_bagging(ctx, p: LSBJobParams, prob: Problem) -> dict[str, Any]:
    import torch

    from agents.ensembles.lsb import derive_seed, fit_latent_learner

    cfg = p.lsb_config(ctx.seed)
    n = p.max_learners if p.n_learners is None else p.n_learners
    rng = np.random.default_rng(derive_seed(ctx.seed, 100))
    sets = ((prob.x_train, prob.y_train), (prob.x_val, prob.y_val), (prob.x_test, prob.y_test))
    prob_sums = [np.zeros((len(y), prob.n_classes)) for _, y in sets]
    n_params = 0
    for i in range(n):
        t0 = time.perf_counter()
        S = rng.integers(0, len(prob.y_train), len(prob.y_train))  # uniform bootstrap, |S| = |T|
        lr = fit_latent_learner(prob.x_train[S], prob.y_train[S], prob.n_classes, cfg, derive_seed(ctx.seed, 101, i),
                                kind="single")
        n_params += lr.n_parameters
        accs = []
        for k, (x, y) in enumerate(sets):
            with torch.no_grad():
                prob_sums[k] += torch.softmax(lr.head(torch.from_numpy(lr.latent(x))), 1).numpy()
            accs.append(_accuracy_percent(prob_sums[k].argmax(1), y))
        ctx.log_row(_curve_row(i, i + 1, "bootstrap", tuple(accs), n_params, time.perf_counter() - t0,
                               working_set_size=int(len(np.unique(S)))))
        ctx.progress(i + 1, n)
    last = ctx.rows[-1]
    return {"train_accuracy": last["train_accuracy"], "val_accuracy": last["val_accuracy"],
            "test_accuracy": last["test_accuracy"], "n_parameters": n_params, "n_learners": n,
            "lsb_config": cfg.to_dict()}


def _run_dda(ctx, p: LSBJobParams, prob: Problem) -> dict[str, Any]:
    from agents.ensembles.dda import dda, ensemble_scores

    dp = p.dda_params()
    cfg = dp.dda_config(ctx.seed)

    def pm(y):  # label 0 (the first class) is +1, as chapter 6's class_pos
        return np.where(np.asarray(y) == 0, 1, -1).astype(np.int64)

    y_tr, y_va, y_te = pm(prob.y_train), pm(prob.y_val), pm(prob.y_test)
    res = dda(prob.x_train, y_tr, cfg, prob.x_val, y_va)
    H_test = np.column_stack([h.predict(prob.x_test) for h in res.learners])
    n_params = np.cumsum([int(h.n_parameters) for h in res.learners])
    prev_t = 0.0
    for k, rec in enumerate(res.history):
        alpha = np.asarray(rec.alpha)
        q = len(alpha)
        te_pred = np.sign(ensemble_scores(H_test[:, :q], alpha))
        accuracies = (100 * (1 - rec.misclassified_train / len(y_tr)), 100 * (1 - rec.misclassified_val / len(y_va)),
                      _accuracy_percent(te_pred, y_te))
        ctx.log_row(_curve_row(k, q, rec.phase, accuracies, n_params[q - 1], rec.wall_time - prev_t,
                               n_active_learners=int((alpha > 1e-6).sum())))
        prev_t = rec.wall_time
    _finish(ctx, len(res.history))
    last = ctx.rows[-1]
    return {"train_accuracy": last["train_accuracy"], "val_accuracy": last["val_accuracy"],
            "test_accuracy": last["test_accuracy"], "n_parameters": int(n_params[-1]),
            "n_learners": len(res.learners), "stop_reason": res.stop_reason,
            "dda_settings": {k: v for k, v in dp.__dict__.items()}}
