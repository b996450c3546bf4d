"""One run of DDA (thesis Algorithm 6.1) or of a baseline on one binary problem: a harness task.

``run(ctx)`` is the ``entry`` of the chapter 6 methods (``reproductions.ch6.task:run``). It
loads the binary problem named by the data set's config (``ctx.dataset``, see
:func:`imagedata.load_binary_problem`), runs the method that ``ctx.params_obj`` (a
:class:`DDAJobParams`) describes with seed ``ctx.seed``, logs one row per iteration to ``curve.csv`` and
returns the final metrics (recorded in ``summary.json``).

Methods (``DDAJobParams.method``):

* ``dda``: Algorithm 6.1 (initial, optional generation and refinement phases), LL or NL variant.
  One row per iteration: misclassified train/val counts of the ensemble and of the learner just
  added, master objective (6.5) and beta (6.6), the weights alpha (JSON), active-set size |R|
  (6.9) and its overlap with the previous one, the new learner's edge (6.13), average diversity
  (6.12) on train and validation, time.
  ``refine_on: all`` fits the refinement learners on all of T instead of the active set (the
  "all training data" comparison).
* ``lpboost``: LPBoost (Demiriz, Bennett and Shawe-Taylor 2002) with the same learners and master
  (:mod:`agents.ensembles.dda.lpboost`): no generation phase, every new learner fitted on all of T
  to maximise the u-weighted edge (the linear loss (6.18)), stopped by (6.13) or after
  ``refinement_iters`` learners. Rows and metrics as ``dda``.
* ``bagging``: ``n_learners`` learners of the refinement configuration, each fitted with the
  nonlinear loss on a uniform bootstrap sample of T (|S| = |T|), averaged with equal weights
  (a baseline the thesis does not have). One row per learner.
* ``big_cnn``: one CNN of the refinement architecture widened (all convolution channels and
  hidden fully connected units scaled by one factor) until its parameter count is closest to
  ``n_learners`` times one learner's, trained on all of T (the baseline "one network with the
  ensemble's parameters"). One row per epoch.
* ``single``: one learner of the refinement configuration trained on all of T, one row per epoch.

Learner configurations come from a preset (``learners``: Table 6.9, or Table 6.10's strong or
weak learners) with per-phase overrides of any :class:`~agents.ensembles.learners.LearnerConfig`
field (``initial``, ``generation``, ``refinement``), so the records show exactly what was used.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field, fields, replace
from typing import Any

import numpy as np

from agents.ensembles.learners import (
    TABLE_6_9_GENERATION,
    TABLE_6_9_REFINEMENT,
    TABLE_6_10_STRONG,
    TABLE_6_10_WEAK,
    LearnerConfig,
)
from agents.ensembles.sizing import widen_to_parameters

METHODS = ("dda", "lpboost", "bagging", "big_cnn", "single")
# preset -> (initial, generation, refinement). The thesis does not state SOLVEINITIAL's learner;
# it is the generation-phase learner here (a learner trained on all of T).
LEARNER_PRESETS: dict[str, tuple[LearnerConfig, LearnerConfig, LearnerConfig]] = {
    "table_6_9": (TABLE_6_9_GENERATION, TABLE_6_9_GENERATION, TABLE_6_9_REFINEMENT),
    "table_6_10_strong": (TABLE_6_10_STRONG, TABLE_6_10_STRONG, TABLE_6_10_STRONG),
    "table_6_10_weak": (TABLE_6_10_WEAK, TABLE_6_10_WEAK, TABLE_6_10_WEAK),
}
# alpha_i below this counts as an inactive column (Table 6.1, Figures 6.1/6.2); HiGHS returns
# vertex solutions, so inactive weights are 0 up to round-off.
INACTIVE_TOL = 1e-6


@dataclass
class DDAJobParams:
    """Parameters of one chapter 6 job (every field can be set in the chapter config)."""

    method: str = "dda"
    # data budget: None = the data set's own n_train / n_val (the thesis: 10,000 and 2,000)
    n_train: int | None = None
    n_val: int | None = None
    # Algorithm 6.1 and Table 6.8
    variant: str = "NL"
    nu: float = 0.2
    sigma: float = 0.2
    generation_phase: bool = True
    generation_stop: str = "relative"
    max_generation_iters: int = 5
    refinement_iters: int = 10
    stop_eps: float | None = None  # epsilon of (6.13); None = always run refinement_iters
    active_tol: float = 1e-3
    refine_on: str = "active"  # or "all": refinement learners fitted on all of T
    bootstrap_from: str = "complement"
    solver: str = "highs"
    # degenerate learners (agents.ensembles.dda): "refit" keeps them out of the master, "off" lets them in
    degenerate_action: str = "refit"
    max_refits: int = 2
    # LL and LPBoost learners: epochs of u-weighted cross-entropy before the linear loss
    linear_warmup_epochs: int = 0
    # every learner's weight initialisation (LearnerConfig.init): "torch" or "keras"
    weight_init: str = "torch"
    # base learners: a preset and per-phase LearnerConfig overrides
    learners: str = "table_6_9"
    initial: dict = field(default_factory=dict)
    generation: dict = field(default_factory=dict)
    refinement: dict = field(default_factory=dict)
    # baselines: ensemble size (bagging) or parameter multiple (big_cnn); epochs (big_cnn, single;
    # None = the refinement learner's)
    n_learners: int = 12
    epochs: int | None = None

    def __post_init__(self):
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}; got {self.method!r}")
        if self.learners not in LEARNER_PRESETS:
            raise ValueError(f"learners must be one of {sorted(LEARNER_PRESETS)}; got {self.learners!r}")
        if self.n_learners < 1:
            raise ValueError(f"n_learners must be >= 1; got {self.n_learners}")
        from agents.ensembles.master import SOLVERS

        if str(self.solver).lower() not in SOLVERS:
            raise ValueError(f"solver must be one of {sorted(SOLVERS)}; got {self.solver!r}")
        for name in ("n_train", "n_val", "epochs"):
            v = getattr(self, name)
            if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < 1):
                raise ValueError(f"{name} must be a positive integer or null; got {v!r}")
        # every other value is checked where it is used; build those objects now so that a bad
        # value fails when the job starts, before any data is loaded
        self.dda_config(0) if self.method in ("dda", "lpboost") else self.learner_configs()

    def learner_configs(self) -> tuple[LearnerConfig, LearnerConfig, LearnerConfig]:
        base = tuple(_override(c, {"init": self.weight_init}, "weight_init") for c in LEARNER_PRESETS[self.learners])
        return tuple(_override(c, o, name) for c, o, name in
                     zip(base, (self.initial, self.generation, self.refinement), ("initial", "generation", "refinement")))

    def dda_config(self, seed: int):
        from agents.ensembles.dda import DDAConfig

        initial, generation, refinement = self.learner_configs()
        cfg = DDAConfig(nu=self.nu, sigma=self.sigma, variant=self.variant,
                        use_generation_phase=self.generation_phase, generation_stop=self.generation_stop,
                        max_generation_iters=self.max_generation_iters, refinement_iters=self.refinement_iters,
                        stop_eps=self.stop_eps, initial=initial, generation=generation, refinement=refinement,
                        solver=self.solver, active_tol=self.active_tol, bootstrap_from=self.bootstrap_from,
                        refine_on=self.refine_on, degenerate_action=self.degenerate_action,
                        max_refits=self.max_refits, linear_warmup_epochs=self.linear_warmup_epochs, seed=seed)
        if self.method == "lpboost":
            from agents.ensembles.dda import lpboost_config

            cfg = lpboost_config(cfg)
        return cfg


def _override(cfg: LearnerConfig, over: dict, where: str) -> LearnerConfig:
    if not over:
        return cfg
    accepted = {f.name for f in fields(LearnerConfig)}
    bad = sorted(set(over) - accepted)
    if bad:
        raise ValueError(f"unknown {where} learner setting(s) {bad}; accepted: {sorted(accepted)}")
    # YAML gives lists where LearnerConfig keeps tuples
    clean = {k: tuple(v) if isinstance(v, list) else v for k, v in over.items()}
    return replace(cfg, **clean)


# ------------------------------------------------------------------------------------ helpers


def widened(config: LearnerConfig, factor: float) -> LearnerConfig:
    """``config`` with every convolution's channels and every hidden FC layer scaled by ``factor``."""
    conv = tuple(max(1, int(round(c * factor))) for c in config.conv_layers)
    fc = tuple(max(1, int(round(c * factor))) for c in config.fc_layers[:-1]) + (1,)
    return replace(config, conv_layers=conv, fc_layers=fc)


def n_parameters(config: LearnerConfig, in_shape: tuple[int, int, int]) -> int:
    from agents.ensembles.learners import VGGNet, count_parameters

    return count_parameters(VGGNet(tuple(in_shape), config))


def match_cnn_parameters(config: LearnerConfig, in_shape: tuple[int, int, int],
                         target: int) -> tuple[LearnerConfig, float]:
    """The widening of ``config`` (:func:`widened`) whose CNN parameter count is closest to ``target``."""
    return widen_to_parameters(config, target, lambda c: n_parameters(c, in_shape), widened, bisection_steps=40)


def errors(scores: np.ndarray, y: np.ndarray) -> int:
    from agents.ensembles.dda import misclassified

    return int(misclassified(scores, y).sum())


# ---------------------------------------------------------------------------------- the task


def run(ctx) -> dict[str, Any]:
    """Harness entry: one method on one binary problem with one seed (see the module docstring)."""
    from imagedata import load_binary_problem

    p: DDAJobParams = ctx.params_obj
    t0 = time.perf_counter()
    pair, info = load_binary_problem(ctx.dataset, p.n_train, p.n_val, seed=ctx.seed, data_dir=ctx.data_dir)
    load_s = time.perf_counter() - t0
    common = {
        "data_source": info["source"], "data_set": info["dataset"], "data_stand_in": info["stand_in"],
        "data_wanted": info["wanted"], "data_classes": info["classes"], "data_class_names": info["class_names"],
        "n_train": pair.n_train, "n_val": pair.n_val, "data_load_s": load_s, "method": p.method,
    }
    runner = {"dda": _run_dda, "lpboost": _run_dda, "bagging": _run_bagging, "big_cnn": _run_big_cnn, "single": _run_single}[p.method]
    metrics = runner(ctx, p, pair)
    metrics.update(common)
    for key in ("train", "val"):
        n = pair.n_train if key == "train" else pair.n_val
        metrics[f"{key}_error"] = metrics[f"misclassified_{key}"] / n
        metrics[f"{key}_accuracy"] = 100.0 * (1.0 - metrics[f"{key}_error"])
    return metrics


run.params_class = DDAJobParams


def _learner_stats(H_train, H_val, y_train, y_val) -> dict[str, Any]:
    """Per-learner errors and the best single learner of an ensemble (Tables 6.6 and 6.7)."""
    err_tr = [errors(H_train[:, i], y_train) for i in range(H_train.shape[1])]
    err_va = [errors(H_val[:, i], y_val) for i in range(H_val.shape[1])]
    n_tr, n_va = len(y_train), len(y_val)
    by_train = int(np.argmin(err_tr))
    return {
        "learner_misclassified_train": err_tr,
        "learner_misclassified_val": err_va,
        # the thesis's "highest BL accuracy", train and validation maximised separately
        "best_learner_train_accuracy": 100.0 * (1 - min(err_tr) / n_tr),
        "best_learner_val_accuracy": 100.0 * (1 - min(err_va) / n_va),
        # the learner one would pick without looking at the validation set
        "best_train_learner_val_accuracy": 100.0 * (1 - err_va[by_train] / n_va),
        "best_learner_misclassified_val": int(min(err_va)),
    }


def _run_dda(ctx, p: DDAJobParams, pair) -> dict[str, Any]:
    from agents.ensembles.dda import DegenerateLearnerError, dda

    cfg = p.dda_config(ctx.seed)
    total_iters = 1 + (cfg.max_generation_iters if cfg.use_generation_phase else 0) + cfg.refinement_iters
    n_done = [0]

    def log(rec):
        row = {k: v for k, v in rec.__dict__.items() if k not in ("alpha", "wall_time")}
        alpha = np.asarray(rec.alpha)
        row["alpha"] = json.dumps([round(float(a), 8) for a in alpha])
        row["n_active_learners"] = int((alpha > INACTIVE_TOL).sum())
        row["active_overlap_frac"] = (rec.active_overlap / rec.active_set_size
                                      if rec.active_overlap is not None and rec.active_set_size else None)
        row["dda_time_s"] = rec.wall_time
        ctx.log_row(row)
        n_done[0] += 1
        ctx.progress(min(n_done[0], total_iters), total_iters)

    t_start = time.perf_counter()
    try:
        res = dda(pair.x_train, pair.y_train, cfg, pair.x_val, pair.y_val, log=log)
    except DegenerateLearnerError as exc:
        return _no_ensemble(ctx, exc, cfg, pair, time.perf_counter() - t_start)
    hist = res.history
    last = hist[-1]
    gen = [r for r in hist if r.phase == "generation"]
    ref = [r for r in hist if r.phase == "refinement"]
    # Table 6.1: columns of the ensemble after the generation phase that have weight 0 one
    # iteration later (the first refinement iteration)
    inactive_frac = inactive_frac_gen = None
    if gen and ref:
        n_cols = gen[-1].n_learners
        a = np.asarray(ref[0].alpha[:n_cols])
        inactive_frac = float(np.mean(a <= INACTIVE_TOL))
        inactive_frac_gen = float(np.mean(a[1:] <= INACTIVE_TOL)) if n_cols > 1 else None
    after_gen = ref[0] if ref else last
    n_params = [int(h.n_parameters) for h in res.learners]
    alpha = np.asarray(res.alpha)
    n_tr, n_va = len(pair.y_train), len(pair.y_val)
    learner_records = [asdict(r) for r in res.learner_records]
    accepted = [r for r in res.learner_records if r.accepted and r.alpha is not None]
    # constants misclassify exactly half of a balanced set; the guard's flag covers them and any
    # learner that is near-constant or calls (almost) all of T one class
    half = [r for r in accepted if 2 * r.misclassified_train == n_tr and
            (r.misclassified_val is None or 2 * r.misclassified_val == n_va)]
    metrics = {
        "variant": cfg.variant,
        "degenerate_action": cfg.degenerate_action,
        "learners": learner_records,
        "n_rejected_learners": sum(not r.accepted and r.degenerate for r in res.learner_records),
        "alpha_on_degenerate": float(sum(r.alpha for r in accepted if r.degenerate)),
        "alpha_on_half_error": float(sum(r.alpha for r in half)),
        "nu": p.nu,
        "initial_misclassified_train": hist[0].misclassified_train,
        "initial_misclassified_val": hist[0].misclassified_val,
        "misclassified_train": last.misclassified_train,
        "misclassified_val": last.misclassified_val,
        "n_learners": len(res.learners),
        "n_active_learners": int((alpha > INACTIVE_TOL).sum()),
        "n_generation_iters": len(gen),
        "n_refinement_iters": len(ref),
        "generation_inactive_frac": inactive_frac,
        "generation_inactive_frac_excl_initial": inactive_frac_gen,
        "after_generation_misclassified_train": after_gen.misclassified_train,
        "after_generation_misclassified_val": after_gen.misclassified_val,
        "master_objective": last.master_objective,
        "diversity_train": last.diversity_train,
        "diversity_val": last.diversity_val,
        "active_set_size": last.active_set_size,
        "total_params": int(sum(n_params)),
        "active_params": int(sum(n for n, a in zip(n_params, alpha) if a > INACTIVE_TOL)),
        "learner_params": n_params[-1],
        "alpha": [float(a) for a in alpha],
        "stop_reason": res.stop_reason,
        "dda_time_s": last.wall_time,
        "learner_configs": {k: c.to_dict() for k, c in zip(("initial", "generation", "refinement"), p.learner_configs())},
    }
    metrics.update(_learner_stats(res.H_train, res.H_val, pair.y_train, pair.y_val))
    return metrics


def _no_ensemble(ctx, exc, cfg, pair, seconds: float) -> dict[str, Any]:
    """The outcome of a run whose initial learner stayed degenerate in every fit: no master problem
    was solved and no ensemble built. Recorded (not failed: rerunning gives the same fits) with the
    last fit's errors, the classifier this learner configuration produced on this data."""
    from agents.ensembles.dda import average_diversity

    s_tr, s_va = exc.scores_train, exc.scores_val
    one = np.array([1.0])
    row = {"phase": "initial", "iteration": 0, "n_learners": 0, "misclassified_train": errors(s_tr, pair.y_train),
           "misclassified_val": errors(s_va, pair.y_val), "learner_misclassified_train": errors(s_tr, pair.y_train),
           "learner_misclassified_val": errors(s_va, pair.y_val), "alpha": "[]", "n_active_learners": 0,
           "rejected_attempts": len(exc.learner_records), "fit_points": pair.n_train,
           "diversity_train": average_diversity(s_tr[:, None], pair.y_train, one),
           "diversity_val": average_diversity(s_va[:, None], pair.y_val, one), "dda_time_s": seconds}
    ctx.log_row(row)
    return {
        "variant": cfg.variant, "degenerate_action": cfg.degenerate_action, "nu": cfg.nu,
        "outcome": "no ensemble: the initial learner was degenerate in every fit",
        "stop_reason": str(exc),
        "learners": [asdict(r) for r in exc.learner_records],
        "n_rejected_learners": len(exc.learner_records), "alpha_on_degenerate": 0.0, "alpha_on_half_error": 0.0,
        "initial_misclassified_train": row["misclassified_train"], "initial_misclassified_val": row["misclassified_val"],
        "misclassified_train": row["misclassified_train"], "misclassified_val": row["misclassified_val"],
        "n_learners": 0, "n_active_learners": 0, "n_generation_iters": 0, "n_refinement_iters": 0, "dda_time_s": seconds,
        "alpha": [], "total_params": 0, "active_params": 0,
        "learner_configs": {k: c.to_dict() for k, c in zip(("initial", "generation", "refinement"),
                                                            (cfg.initial, cfg.generation, cfg.refinement))},
        # the constant learner as the run's only learner (Tables 6.6 and 6.7 read these)
        **_learner_stats(s_tr[:, None], s_va[:, None], pair.y_train, pair.y_val),
    }


def _run_bagging(ctx, p: DDAJobParams, pair) -> dict[str, Any]:
    from agents.ensembles.dda import average_diversity
    from agents.ensembles.learners import fit_base_learner

    cfg = replace(p.learner_configs()[2], loss="bce")
    rng = np.random.default_rng(ctx.seed)
    t0 = time.perf_counter()
    cols_tr, cols_va, n_params = [], [], []
    for i in range(p.n_learners):
        S = rng.integers(0, pair.n_train, pair.n_train)  # uniform bootstrap, |S| = |T|
        h = fit_base_learner(pair.x_train[S], pair.y_train[S], cfg, seed=ctx.seed * 1000 + i + 1)
        cols_tr.append(h.predict(pair.x_train))
        cols_va.append(h.predict(pair.x_val))
        n_params.append(h.n_parameters)
        H, Hv = np.column_stack(cols_tr), np.column_stack(cols_va)
        alpha = np.full(H.shape[1], 1.0 / H.shape[1])
        ctx.log_row({"phase": "bagging", "iteration": i + 1, "n_learners": i + 1,
                     "misclassified_train": errors(H @ alpha, pair.y_train),
                     "misclassified_val": errors(Hv @ alpha, pair.y_val),
                     "learner_misclassified_train": errors(cols_tr[-1], pair.y_train),
                     "learner_misclassified_val": errors(cols_va[-1], pair.y_val),
                     "diversity_train": average_diversity(H, pair.y_train, alpha),
                     "diversity_val": average_diversity(Hv, pair.y_val, alpha),
                     "fit_points": int(S.size), "dda_time_s": time.perf_counter() - t0})
        ctx.progress(i + 1, p.n_learners)
    last = ctx.rows[-1]
    metrics = {"misclassified_train": last["misclassified_train"], "misclassified_val": last["misclassified_val"],
               "n_learners": p.n_learners, "total_params": int(sum(n_params)), "learner_params": n_params[-1],
               "diversity_train": last["diversity_train"], "dda_time_s": time.perf_counter() - t0,
               "learner_configs": {"bagging": cfg.to_dict()}}
    metrics.update(_learner_stats(np.column_stack(cols_tr), np.column_stack(cols_va), pair.y_train, pair.y_val))
    return metrics


def _fit_logged(ctx, cfg: LearnerConfig, pair, seed: int, what: str) -> dict[str, Any]:
    from agents.ensembles.learners import BaseLearner, fit_base_learner

    t0 = time.perf_counter()

    def on_epoch(epoch, net):
        h = BaseLearner(net, cfg, [], pair.n_train)
        ctx.log_row({"phase": what, "iteration": epoch, "n_learners": 1,
                     "misclassified_train": errors(h.predict(pair.x_train), pair.y_train),
                     "misclassified_val": errors(h.predict(pair.x_val), pair.y_val),
                     "dda_time_s": time.perf_counter() - t0})
        ctx.progress(epoch, cfg.epochs)

    h = fit_base_learner(pair.x_train, pair.y_train, cfg, seed=seed, on_epoch=on_epoch)
    last = ctx.rows[-1]
    return {"misclassified_train": last["misclassified_train"], "misclassified_val": last["misclassified_val"],
            "n_learners": 1, "total_params": h.n_parameters, "learner_params": h.n_parameters,
            "dda_time_s": time.perf_counter() - t0, "learner_configs": {what: cfg.to_dict()}}


def _run_big_cnn(ctx, p: DDAJobParams, pair) -> dict[str, Any]:
    base = replace(p.learner_configs()[2], loss="bce")
    if p.epochs is not None:
        base = replace(base, epochs=p.epochs)
    in_shape = tuple(pair.x_train.shape[1:])
    one = n_parameters(base, in_shape)
    cfg, factor = match_cnn_parameters(base, in_shape, p.n_learners * one)
    metrics = _fit_logged(ctx, cfg, pair, ctx.seed * 1000 + 1, "big_cnn")
    metrics.update({"width_factor": factor, "target_params": p.n_learners * one, "base_learner_params": one})
    return metrics


def _run_single(ctx, p: DDAJobParams, pair) -> dict[str, Any]:
    cfg = replace(p.learner_configs()[2], loss="bce")
    if p.epochs is not None:
        cfg = replace(cfg, epochs=p.epochs)
    return _fit_logged(ctx, cfg, pair, ctx.seed * 1000 + 1, "single")
