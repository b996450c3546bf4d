"""Data-reduction ensemble learning algorithm DDA (thesis Algorithms 6.1-6.3).

Phases of Algorithm 6.1:

* initial: fit one base learner on the whole training set T (SOLVEINITIAL);
* generation (optional): fit learners on error-based bootstrap samples of T (Algorithm 6.2),
  solve the master problem after each, stop once the active sets of two consecutive
  iterations overlap: |R cap R_prev| > sigma |R| (line 11) -- ``generation_stop="relative"`` --
  or after exactly ``max_generation_iters`` iterations (``"fixed"``, Table 6.1's "Fix 5");
* refinement: fit learners on the active points R = {j : u_j > tol * lam} (6.9) only, with the
  nonlinear loss (6.11) (variant NL) or the linear pricing loss (6.10) weighted by u (variant
  LL), re-solve the master problem (Algorithm 6.3), stop after a fixed number of iterations or
  when the new learner cannot improve the ensemble (6.13).
  ``refine_on="all"`` fits them on all of T instead (the "all training data" comparison; for
  LL the u-weighted loss is zero outside R, so only NL changes).

Every iteration appends an :class:`IterationRecord` with the metrics plotted in Figures 6.3/6.4,
and every learner fitted a :class:`LearnerRecord` (its errors on its fit set, on T and on the
validation set, its output spread, its final weight alpha).

Degenerate learners. A learner whose scores barely vary over T (standard deviation below
``degenerate_std``) or that puts all but ``1 - degenerate_class_frac`` of T in one class carries
no information about x; two of them of opposite sign let the master problem shrink every other
weight (see ``reproductions/ch6`` "Why refinement learners degenerate"). With
``degenerate_action="refit"`` (the default) such a learner never enters the master problem: it is
recorded as rejected and refitted with a new seed, up to ``max_refits`` times; if every attempt is
degenerate the phase ends there (an initial learner that stays degenerate fails the run).
``degenerate_action="off"`` lets them in, as the algorithm's listing does, for comparison.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from agents.ensembles.learners import (
    TABLE_6_9_GENERATION,
    TABLE_6_9_REFINEMENT,
    BaseLearner,
    LearnerConfig,
    fit_base_learner,
)
from agents.ensembles.master import (
    DEFAULT_ACTIVE_TOL,
    MasterProblem,
    MasterSolution,
    active_set,
    solve_master,
)

VARIANTS = ("NL", "LL")
GENERATION_STOPS = ("relative", "fixed")
REFINE_ON = ("active", "all")
DEGENERATE_ACTIONS = ("refit", "off")
# A tanh/sigmoid learner that has learnt anything spreads its scores over a good part of [-1, 1]
# (standard deviation 0.3-0.9 over T for the Table 6.9/6.10 learners here); the constant learners
# of the LL refinement phase have a spread below 1e-4. 0.01 is far from both.
DEGENERATE_STD = 1e-2
DEGENERATE_CLASS_FRAC = 0.99


class DegenerateLearnerError(RuntimeError):
    """The initial learner stayed degenerate after every refit (see the module docstring).

    ``learner_records`` lists every fit; ``scores_train`` / ``scores_val`` are the last fit's
    scores (what this learner configuration produced), for a job that records the outcome."""

    def __init__(self, message: str, learner_records=(), scores_train=None, scores_val=None):
        super().__init__(message)
        self.learner_records = list(learner_records)
        self.scores_train, self.scores_val = scores_train, scores_val


def learner_diagnostics(scores: np.ndarray, y: np.ndarray, *, std_tol: float = DEGENERATE_STD,
                        class_frac_tol: float = DEGENERATE_CLASS_FRAC) -> dict:
    """Output spread, predicted-class share and error of one learner's scores on a data set, and
    whether it is degenerate (``reason`` says why, else None)."""
    scores = np.asarray(scores, dtype=np.float64)
    std = float(scores.std())
    pos = float(np.mean(scores > 0))
    reason = None
    if std < std_tol:
        reason = f"output std {std:.3g} < {std_tol:g}"
    elif max(pos, 1.0 - pos) > class_frac_tol:
        reason = f"{100 * max(pos, 1 - pos):.1f} % of T in one class (> {100 * class_frac_tol:g} %)"
    return {"output_std": std, "predicted_positive_frac": pos,
            "misclassified": int(misclassified(scores, y).sum()), "degenerate": reason is not None, "reason": reason}


# ------------------------------------------------------------------------------- building blocks


def ensemble_scores(H: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """f^(x_j) = sum_i alpha_i h_i(x_j) (Algorithm 6.3, line 3)."""
    return np.asarray(H, dtype=np.float64) @ np.asarray(alpha, dtype=np.float64)


def misclassified(scores: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Boolean mask of points with sign(score) != y; a score of exactly 0 counts as an error."""
    return np.sign(scores) != np.asarray(y)


def diversity(H: np.ndarray, y: np.ndarray, alpha: np.ndarray, *, classifier_outputs: bool = False) -> np.ndarray:
    """Per-point diversity (6.12): div = 1/2 margin(f, y) - 1/2 sum_i alpha_i margin(h_i, y).

    f = sign(sum_i alpha_i h_i) is the ensemble classifier. The base-learner term uses the
    scores h_i in [-1, 1] (the chapter's broader definition) or, with ``classifier_outputs``,
    their classes sign(h_i) as in the original definition.

    The first line of (6.12), Err(f) - sum_i alpha_i Err(f_i), equals the negative of this; the
    second line is used because it is the one consistent with the text (div < 0 where the
    ensemble errs) and with G = (1 - E[sign(gamma)]) / 2.
    """
    H = np.asarray(H, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    alpha = np.asarray(alpha, dtype=np.float64)
    f = np.sign(H @ alpha)
    h = np.sign(H) if classifier_outputs else H
    return 0.5 * y * f - 0.5 * y * (h @ alpha)


def average_diversity(H, y, alpha, **kw) -> float:
    """Mean diversity over the data set (section 6.4)."""
    return float(np.mean(diversity(H, y, alpha, **kw)))


def bootstrap_data(scores_h: np.ndarray, y: np.ndarray, rng: np.random.Generator,
                   *, sample_from: str = "complement") -> np.ndarray:
    """Error-based bootstrapping (Algorithm 6.2): indices S with |S| = |T|.

    S holds every point M misclassified by the learner with scores ``scores_h`` plus a uniform
    sample with replacement of |T| - |M| points. The text samples from T \\ M, the listing from
    T; ``sample_from`` = "complement" (default) or "all" chooses.
    """
    y = np.asarray(y)
    n = len(y)
    wrong = np.flatnonzero(misclassified(scores_h, y))
    if sample_from == "complement":
        pool = np.flatnonzero(~misclassified(scores_h, y))
    elif sample_from == "all":
        pool = np.arange(n)
    else:
        raise ValueError(f"sample_from must be 'complement' or 'all'; got {sample_from!r}")
    extra = rng.choice(pool, n - wrong.size, replace=True) if pool.size and n > wrong.size else np.zeros(0, int)
    return np.concatenate([wrong, extra]).astype(np.int64)


# ----------------------------------------------------------------------------------- the loop


@dataclass(frozen=True)
class DDAConfig:
    """Meta-parameters of Algorithm 6.1 (defaults from Tables 6.8 and 6.9)."""

    nu: float = 0.2
    sigma: float = 0.2
    variant: str = "NL"
    use_generation_phase: bool = True
    generation_stop: str = "relative"  # line 11 of Algorithm 6.1, or "fixed": max_generation_iters
    max_generation_iters: int = 5
    refinement_iters: int = 10
    stop_eps: float | None = None  # epsilon of (6.13); None: run all refinement_iters
    # "active": fit refinement learners on R (6.9), as DDA does; "all": on all of T (LL: weighted
    # by u over T), the "all training data" comparison
    refine_on: str = "active"
    initial: LearnerConfig = TABLE_6_9_GENERATION
    generation: LearnerConfig = TABLE_6_9_GENERATION
    refinement: LearnerConfig = TABLE_6_9_REFINEMENT
    solver: str = "highs"
    # re-solve the master problem from the previous basis (MasterProblem; HiGHS only, Clarabel
    # always solves cold); False: one cold solve_master per iteration, for comparison
    warm_start: bool = True
    active_tol: float = DEFAULT_ACTIVE_TOL
    bootstrap_from: str = "complement"
    # degenerate learners (module docstring): "refit" keeps them out of the master, "off" lets them in
    degenerate_action: str = "refit"
    max_refits: int = 2
    degenerate_std: float = DEGENERATE_STD
    degenerate_class_frac: float = DEGENERATE_CLASS_FRAC
    # LL (and LPBoost) learners: epochs of u-weighted cross-entropy before the linear loss (0: none)
    linear_warmup_epochs: int = 0
    seed: int = 0

    def __post_init__(self):
        if self.degenerate_action not in DEGENERATE_ACTIONS:
            raise ValueError(f"degenerate_action must be one of {DEGENERATE_ACTIONS}; got {self.degenerate_action!r}")
        if isinstance(self.max_refits, bool) or not isinstance(self.max_refits, int) or self.max_refits < 0:
            raise ValueError(f"max_refits must be an integer >= 0; got {self.max_refits!r}")
        if isinstance(self.linear_warmup_epochs, bool) or not isinstance(self.linear_warmup_epochs, int) \
                or not 0 <= self.linear_warmup_epochs < self.refinement.epochs:
            raise ValueError(f"linear_warmup_epochs must be an integer in [0, refinement epochs = "
                             f"{self.refinement.epochs}); got {self.linear_warmup_epochs!r}")
        if not 0.0 <= self.degenerate_std < 1.0:
            raise ValueError(f"degenerate_std must lie in [0, 1); got {self.degenerate_std!r}")
        if not 0.5 < self.degenerate_class_frac <= 1.0:
            raise ValueError(f"degenerate_class_frac must lie in (0.5, 1]; got {self.degenerate_class_frac!r}")
        if self.variant not in VARIANTS:
            raise ValueError(f"variant must be one of {VARIANTS}; got {self.variant!r}")
        if self.refine_on not in REFINE_ON:
            raise ValueError(f"refine_on must be one of {REFINE_ON}; got {self.refine_on!r}")
        if self.generation_stop not in GENERATION_STOPS:
            raise ValueError(f"generation_stop must be one of {GENERATION_STOPS}; got {self.generation_stop!r}")
        if not 0.0 < self.nu <= 1.0:
            raise ValueError(f"nu must lie in (0, 1]; got {self.nu!r}")
        if not 0.0 <= self.sigma <= 1.0:
            raise ValueError(f"sigma must lie in [0, 1]; got {self.sigma!r}")

    def refinement_learner(self) -> LearnerConfig:
        # NL: nonlinear loss (6.11); LL: linear pricing loss (6.10) weighted by u, after
        # linear_warmup_epochs of weighted cross-entropy (LearnerConfig.warmup_epochs)
        if self.variant == "NL":
            return replace(self.refinement, loss="bce", warmup_epochs=0)
        return replace(self.refinement, loss="linear", warmup_epochs=self.linear_warmup_epochs)


@dataclass
class IterationRecord:
    phase: str  # "initial", "generation" or "refinement"
    iteration: int
    n_learners: int
    misclassified_train: int
    misclassified_val: int | None
    learner_misclassified_train: int  # of the learner added in this iteration, on T
    learner_misclassified_val: int | None  # of the same learner on the validation set
    master_objective: float | None
    beta: float | None  # dual value of (6.6) as the solver reports it
    alpha: list[float]
    active_set_size: int | None
    active_overlap: int | None  # |R cap R_prev| (generation phase)
    edge: float | None  # sum_j u_j y_j h(x_j) of the new learner under the previous u
    diversity_train: float
    diversity_val: float | None
    fit_points: int
    wall_time: float  # seconds since the start of the run
    master_time: float | None
    # diagnostics of the refinement phase (None elsewhere), taken before the learner is fitted:
    # the share of positive labels in R, the share of R the ensemble misclassifies, and the edge
    # of the best constant learner |sum_j u_j y_j| (what a learner without features can reach)
    active_positive_frac: float | None = None
    active_misclassified_frac: float | None = None
    constant_edge: float | None = None
    # the learner added in this iteration: score spread over T, its errors on its own fit set and
    # on T outside it, and how many degenerate attempts were rejected before it
    learner_output_std: float | None = None
    learner_misclassified_fit: int | None = None
    learner_misclassified_outside_fit: int | None = None
    rejected_attempts: int = 0


@dataclass
class LearnerRecord:
    """One learner fitted by the run: accepted (it is a column of the master) or rejected."""

    phase: str
    iteration: int
    attempt: int  # 0 = first fit, k = k-th refit
    seed: int
    fit_points: int
    misclassified_fit: int  # on the points it was fitted on (S, R or T)
    misclassified_train: int  # on all of T
    misclassified_val: int | None
    output_std: float  # of its scores over T
    predicted_positive_frac: float
    degenerate: bool
    reason: str | None
    accepted: bool
    alpha: float | None = None  # its final ensemble weight (accepted learners)


@dataclass
class DDAResult:
    learners: list[BaseLearner]
    alpha: np.ndarray
    history: list[IterationRecord]
    master: MasterSolution | None
    stop_reason: str
    config: DDAConfig
    H_train: np.ndarray = field(repr=False)
    H_val: np.ndarray | None = field(repr=False, default=None)
    learner_records: list[LearnerRecord] = field(default_factory=list)  # accepted and rejected, in fit order

    def decision_function(self, x: np.ndarray) -> np.ndarray:
        H = np.column_stack([h.predict(x) for h in self.learners])
        return ensemble_scores(H, self.alpha)

    def predict(self, x: np.ndarray) -> np.ndarray:
        """sign(f^) (Algorithm 6.1, line 18)."""
        return np.sign(self.decision_function(x)).astype(np.int64)

    def history_dicts(self) -> list[dict]:
        return [asdict(r) for r in self.history]


FitFn = Callable[..., BaseLearner]


# (learner, its scores on T, its scores on the validation set or None, its record, rejected attempts before it)
Fitted = tuple[BaseLearner, np.ndarray, np.ndarray | None, LearnerRecord, int]


class _DDARun:
    """One run of Algorithm 6.1: the data, the learners accepted so far with their outputs, and every
    record. :func:`dda` calls the phases in order: :meth:`initial_phase`, :meth:`generation_phase`
    (optional), :meth:`refinement_phase`, then :meth:`result`."""

    def __init__(self, x_train: np.ndarray, y_train: np.ndarray, config: DDAConfig, x_val: np.ndarray | None,
                 y_val: np.ndarray | None, fit: FitFn, log: Callable[[IterationRecord], None] | None):
        self.t0 = time.perf_counter()
        y_train = np.asarray(y_train)
        if not np.all(np.isin(y_train, (-1, 1))):
            raise ValueError(f"y_train must be -1 or +1; got {np.unique(y_train)[:5].tolist()}")
        self.x_train, self.y_train, self.x_val, self.y_val = x_train, y_train, x_val, y_val
        self.config, self.fit, self.log = config, fit, log
        self.have_val = x_val is not None and y_val is not None
        self.rng = np.random.default_rng(config.seed)
        self.all_idx = np.arange(len(y_train))
        self.learners: list[BaseLearner] = []
        self.cols_train: list[np.ndarray] = []
        self.cols_val: list[np.ndarray] = []
        self.history: list[IterationRecord] = []
        self.records: list[LearnerRecord] = []  # every fit, accepted or rejected
        self.accepted_records: list[LearnerRecord] = []
        self.seed = config.seed * 1000  # the last learner seed handed out
        self.guard = config.degenerate_action == "refit"
        self.last_scores: tuple = (None, None)  # the last fit's scores on T and on the validation set
        warm = config.warm_start and str(config.solver).lower() == "highs"
        self.master_problem = MasterProblem(y_train, config.nu) if warm else None
        self.master: MasterSolution | None = None
        self.stop_reason = "refinement iterations done"

    # ------------------------------------------------------------------------------- helpers

    def next_seed(self) -> int:
        self.seed += 1
        return self.seed

    def fit_checked(self, idx: np.ndarray, lcfg: LearnerConfig, phase: str, it: int, weight=None) -> Fitted | None:
        """Fit on T[idx]; refit with new seeds while the learner is degenerate (guard on). None when
        every attempt was degenerate."""
        config, x_train, y_train, y_val = self.config, self.x_train, self.y_train, self.y_val
        for attempt in range(config.max_refits + 1 if self.guard else 1):
            seed = self.next_seed()
            h = self.fit(x_train[idx], y_train[idx], lcfg, sample_weight=weight, seed=seed)
            h_tr = h.predict(x_train)
            h_va = h.predict(self.x_val) if self.have_val else None
            d = learner_diagnostics(h_tr, y_train, std_tol=config.degenerate_std,
                                    class_frac_tol=config.degenerate_class_frac)
            ok = not (self.guard and d["degenerate"])
            rec = LearnerRecord(phase=phase, iteration=it, attempt=attempt, seed=seed, fit_points=int(idx.size),
                                misclassified_fit=int(misclassified(h_tr[idx], y_train[idx]).sum()),
                                misclassified_train=d["misclassified"],
                                misclassified_val=int(misclassified(h_va, y_val).sum()) if self.have_val else None,
                                output_std=d["output_std"], predicted_positive_frac=d["predicted_positive_frac"],
                                degenerate=d["degenerate"], reason=d["reason"], accepted=ok)
            self.records.append(rec)
            self.last_scores = (h_tr, h_va)
            if ok:
                return h, h_tr, h_va, rec, attempt
        return None

    def add(self, fitted: Fitted) -> None:
        h, h_tr, h_va, rec, _ = fitted
        self.learners.append(h)
        self.cols_train.append(h_tr)
        if self.have_val:
            self.cols_val.append(h_va)
        self.accepted_records.append(rec)

    def record(self, phase: str, it: int, master: MasterSolution | None, R: np.ndarray | None, overlap: int | None,
               edge: float | None, fit_points: int, master_time: float | None, diag: dict | None = None) -> None:
        """Append the iteration's :class:`IterationRecord` (the ensemble as it is now) and pass it to ``log``."""
        y_train, y_val, have_val = self.y_train, self.y_val, self.have_val
        H = np.column_stack(self.cols_train)
        alpha = np.array([1.0]) if master is None else master.alpha
        Hv = np.column_stack(self.cols_val) if have_val else None
        rec = IterationRecord(
            phase=phase,
            iteration=it,
            n_learners=len(self.learners),
            misclassified_train=int(misclassified(ensemble_scores(H, alpha), y_train).sum()),
            misclassified_val=int(misclassified(ensemble_scores(Hv, alpha), y_val).sum()) if have_val else None,
            learner_misclassified_train=int(misclassified(self.cols_train[-1], y_train).sum()),
            learner_misclassified_val=int(misclassified(self.cols_val[-1], y_val).sum()) if have_val else None,
            master_objective=None if master is None else master.objective,
            beta=None if master is None else float(master.beta),
            alpha=alpha.tolist(),
            active_set_size=None if R is None else int(R.size),
            active_overlap=overlap,
            edge=edge,
            diversity_train=average_diversity(H, y_train, alpha),
            diversity_val=average_diversity(Hv, y_val, alpha) if have_val else None,
            fit_points=int(fit_points),
            wall_time=time.perf_counter() - self.t0,
            master_time=master_time,
            learner_output_std=self.accepted_records[-1].output_std,
            learner_misclassified_fit=self.accepted_records[-1].misclassified_fit,
            **(diag or {}),
        )
        self.history.append(rec)
        if self.log is not None:
            self.log(rec)

    def solve_and_update(self) -> MasterSolution:
        """SOLVEMPANDUPDATEENS (Algorithm 6.3): the master problem over every learner accepted so far."""
        if self.master_problem is not None:  # the new learners' columns, then a re-solve from the last basis
            for col in self.cols_train[self.master_problem.n_learners:]:
                self.master_problem.add_column(col)
            return self.master_problem.solve()
        # cold: rank the working set's points by the old weights
        master = self.master
        alpha0 = None if master is None else np.append(master.alpha, np.zeros(len(self.learners) - master.alpha.size))
        return solve_master(np.column_stack(self.cols_train), self.y_train, self.config.nu, self.config.solver,
                            alpha0=alpha0)

    # -------------------------------------------------------------------------------- phases

    def initial_phase(self) -> None:
        """Line 2: one learner on all of T (raises DegenerateLearnerError when it stays degenerate)."""
        config = self.config
        fitted = self.fit_checked(self.all_idx, config.initial, "initial", 0)
        if fitted is None:
            raise DegenerateLearnerError(
                f"the initial learner is degenerate in all {config.max_refits + 1} fits "
                f"({self.records[-1].reason}); its configuration cannot fit this data: {config.initial}",
                self.records, *self.last_scores)
        self.add(fitted)
        self.record("initial", 0, None, None, None, None, len(self.y_train), None, {"rejected_attempts": fitted[4]})

    def generation_phase(self) -> None:
        """Lines 4-11: learners on error-based bootstrap samples until two active sets overlap (or a fixed count)."""
        config = self.config
        R = np.zeros(0, dtype=np.int64)
        for it in range(1, config.max_generation_iters + 1):
            R_prev = R
            S = bootstrap_data(self.cols_train[-1], self.y_train, self.rng, sample_from=config.bootstrap_from)
            fitted = self.fit_checked(S, config.generation, "generation", it)
            if fitted is None:  # no usable learner from this sample: the phase ends here
                break
            self.add(fitted)
            self.master = master = self.solve_and_update()
            R = active_set(master, config.active_tol)
            overlap = int(np.intersect1d(R, R_prev).size)
            self.record("generation", it, master, R, overlap, None, S.size, master.solve_time,
                        {"rejected_attempts": fitted[4]})
            if config.generation_stop == "relative" and overlap > config.sigma * R.size:  # line 11
                break

    def refinement_phase(self) -> None:
        """Lines 12-17: learners on the active set R (or all of T), stopped by (6.13) or the iteration count."""
        config, y_train, all_idx = self.config, self.y_train, self.all_idx
        if self.master is None:
            self.master = self.solve_and_update()
        refine_cfg = config.refinement_learner()
        for it in range(1, config.refinement_iters + 1):
            master = self.master
            R = active_set(master, config.active_tol)
            fit_idx = R if config.refine_on == "active" else all_idx
            weight = master.u[fit_idx] if config.variant == "LL" else None
            diag = {
                "active_positive_frac": float(np.mean(y_train[R] > 0)) if R.size else None,
                "active_misclassified_frac": float(np.mean(master.margins[R] <= 0)) if R.size else None,
                "constant_edge": float(abs(np.dot(master.u, y_train))),
            }
            fitted = self.fit_checked(fit_idx, refine_cfg, "refinement", it, weight)
            if fitted is None:
                self.stop_reason = (f"degenerate learner: all {config.max_refits + 1} fits of refinement iteration "
                                    f"{it} were degenerate ({self.records[-1].reason})")
                break
            h_train = fitted[1]
            edge = float(np.dot(master.u * y_train, h_train))
            if config.stop_eps is not None and edge <= master.beta + config.stop_eps:  # (6.13)
                self.stop_reason = f"(6.13): edge {edge:.6g} <= beta {master.beta:.6g} + eps"
                fitted[3].accepted, fitted[3].reason = False, f"not added: {self.stop_reason}"
                break
            outside = np.setdiff1d(all_idx, fit_idx, assume_unique=True)
            diag["learner_misclassified_outside_fit"] = int(misclassified(h_train[outside], y_train[outside]).sum())
            diag["rejected_attempts"] = fitted[4]
            self.add(fitted)
            self.master = master = self.solve_and_update()
            self.record("refinement", it, master, active_set(master, config.active_tol), None, edge, fit_idx.size,
                        master.solve_time, diag)

    def result(self) -> DDAResult:
        master = self.master
        for rec, a in zip(self.accepted_records, master.alpha):
            rec.alpha = float(a)
        return DDAResult(
            learners=self.learners,
            alpha=master.alpha,
            history=self.history,
            master=master,
            stop_reason=self.stop_reason,
            config=self.config,
            H_train=np.column_stack(self.cols_train),
            H_val=np.column_stack(self.cols_val) if self.have_val else None,
            learner_records=self.records,
        )


def dda(
    x_train: np.ndarray,
    y_train: np.ndarray,
    config: DDAConfig = DDAConfig(),
    x_val: np.ndarray | None = None,
    y_val: np.ndarray | None = None,
    *,
    fit: FitFn = fit_base_learner,
    log: Callable[[IterationRecord], None] | None = None,
) -> DDAResult:
    """Run Algorithm 6.1 on training images x_train (N, C, H, W) with labels y_train in {-1, 1}.

    Raises :class:`DegenerateLearnerError` when the initial learner stays degenerate.

    Args:
        config: meta-parameters and learner configurations.
        x_val, y_val: optional validation set, only evaluated (never fitted on).
        fit: ``fit(x, y, learner_config, sample_weight=None, seed=...) -> BaseLearner``.
        log: called with each IterationRecord as soon as it is complete.
    """
    run = _DDARun(x_train, y_train, config, x_val, y_val, fit, log)
    run.initial_phase()
    if config.use_generation_phase:
        run.generation_phase()
    run.refinement_phase()
    return run.result()
