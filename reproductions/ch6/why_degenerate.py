"""The report section "Why refinement learners degenerate": each candidate cause of the constant
learners that earlier DDA runs put their weight on, the recorded experiment that tests it, and
what the records say. Drawn from the records of ``ll_nl``, ``diagnose``, ``all_data``, ``nu`` and
``strong_weak`` only (per-learner records and the refinement diagnostics of
:mod:`agents.ensembles.dda`); a hypothesis whose arms have no records yet says so.

Outcome words: "confirmed" / "ruled out" follow fixed rules stated beside each hypothesis, computed
over the runs present; with fewer than 3 runs an arm the outcome is "not resolved".
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from harness.report import ReportContext
from harness.verdicts import MIN_RUNS
from reproductions.ch6 import common

# (experiment, method) arms of the summary table, in reading order
ARMS = [("diagnose", "diag_ll_off"), ("diagnose", "diag_ll_guard"), ("ll_nl", "dda_ll"), ("diagnose", "diag_ll_all"),
        ("ll_nl", "lpboost_t69"), ("diagnose", "diag_nl_off"), ("ll_nl", "dda_nl"), ("diagnose", "diag_nl_e32"),
        ("all_data", "dda_nl_all"), ("strong_weak", "dda_strong"), ("strong_weak", "dda_weak"),
        ("strong_weak", "lpboost_strong"), ("strong_weak", "lpboost_weak")]


def _learners(df: pd.DataFrame, phase: str | None = "refinement") -> pd.DataFrame:
    """One row per learner fitted (accepted or rejected) over the runs of ``df``."""
    rows = []
    for _, r in df.iterrows():
        for rec in (r["metrics_full"].get("learners") or []):
            if phase is None or rec["phase"] == phase:
                rows.append({**rec, "seed": r["seed"], "env": r["env"], "n_train": r["n_train"]})
    return pd.DataFrame(rows)


def _refinement_rows(ctx: ReportContext, experiment: str, method: str, env: str | None = None) -> pd.DataFrame:
    cur = common.curves(ctx, experiment)
    if cur.empty:
        return cur
    cur = cur[(cur["algorithm"] == method) & (cur["phase"] == "refinement")]
    return cur[cur["env"] == env] if env is not None else cur


def _edge_ratio(ref: pd.DataFrame, degenerate: bool | None = None) -> float:
    """Median over refinement rows of the learner's edge divided by the best constant's |Σ u_j y_j|
    (rows where that is above 1e-3; ``degenerate``: only the learners whose output std is below
    0.01, or only the others)."""
    if ref.empty or "constant_edge" not in ref:
        return float("nan")
    edge = pd.to_numeric(ref["edge"], errors="coerce")
    const = pd.to_numeric(ref["constant_edge"], errors="coerce")
    std = pd.to_numeric(ref["learner_output_std"], errors="coerce")
    ok = const > 1e-3
    if degenerate is not None:
        ok &= (std < 0.01) if degenerate else (std >= 0.01)
    ratio = (edge[ok] / const[ok]).dropna()
    return float(ratio.median()) if len(ratio) else float("nan")


def _mean(x) -> float:
    x = pd.to_numeric(pd.Series(list(x)), errors="coerce").dropna()
    return float(x.mean()) if len(x) else float("nan")


def _pct(x: float) -> str:
    return "—" if x != x else f"{100 * x:.1f} %"


def _num(x: float, d: int = 3) -> str:
    return "—" if x != x else f"{x:.{d}f}"


def _arm(ctx: ReportContext, experiment: str, method: str) -> dict | None:
    df = common.sub(common.records(ctx, experiment), method, common.HARD)
    if df.empty:
        return None
    lr = _learners(df)
    acc = lr[lr["accepted"]] if not lr.empty else lr
    ref = _refinement_rows(ctx, experiment, method, common.HARD)
    full = df["metrics_full"]
    stops = full.map(lambda m: str(m.get("stop_reason", "")))
    n_tr = df["n_train"].astype(float)
    fit_err = (acc["misclassified_fit"] / acc["fit_points"]).mean() if not acc.empty else float("nan")
    out_n = (n_tr.iloc[0] - acc["fit_points"]) if not acc.empty else None
    out_err = float("nan")
    if not ref.empty and "learner_misclassified_outside_fit" in ref and out_n is not None:
        o = pd.to_numeric(ref["learner_misclassified_outside_fit"], errors="coerce")
        denom = n_tr.iloc[0] - pd.to_numeric(ref["fit_points"], errors="coerce")
        ok = denom > 0
        out_err = float((o[ok] / denom[ok]).mean()) if ok.any() else float("nan")
    return {
        "label": common.label(ctx, method), "experiment": experiment, "method": method, "runs": len(df),
        "added": _mean(full.map(lambda m: m.get("n_refinement_iters"))),
        "rejected": int(sum(m.get("n_rejected_learners", 0) or 0 for m in full)),
        "rejected_initial": int(sum(1 for m in full for r in (m.get("learners") or [])
                                    if r["phase"] == "initial" and not r["accepted"])),
        "alpha_deg": _mean(full.map(lambda m: m.get("alpha_on_degenerate"))),
        "alpha_deg_max": float(np.nanmax(pd.to_numeric(full.map(lambda m: m.get("alpha_on_degenerate")),
                                                        errors="coerce"))) if len(full) else float("nan"),
        "alpha_half": _mean(full.map(lambda m: m.get("alpha_on_half_error"))),
        "stop_degenerate": int(stops.str.startswith("degenerate").sum()),
        "stop_613": int(stops.str.startswith("(6.13)").sum()),
        "std_median": float(lr["output_std"].median()) if not lr.empty else float("nan"),
        "edge_over_constant": _edge_ratio(ref),
        "degenerate_share": float(lr["degenerate"].mean()) if not lr.empty else float("nan"),
        "edge_over_constant_degenerate": _edge_ratio(ref, degenerate=True),
        "r_misclassified": _mean(ref["active_misclassified_frac"]) if not ref.empty else float("nan"),
        "r_positive": _mean(ref["active_positive_frac"]) if not ref.empty else float("nan"),
        "fit_err": fit_err, "out_err": out_err,
        "objective": _mean(df["master_objective"]) if "master_objective" in df else float("nan"),
        "init_val": _mean(df["initial_misclassified_val"] / df["n_val"]),
        "final_val": _mean(df["misclassified_val"] / df["n_val"]),
    }


def _table(arms: list[dict]) -> str:
    header = ["arm", "runs", "refinement learners added", "degenerate fits rejected", "α on degenerate (mean / max)",
              "α on learners erring on exactly half", "runs stopped: degenerate / (6.13)", "degenerate share of refinement fits",
              "median output std (refinement fits)", "edge ÷ best constant's edge (median)", "R misclassified by the ensemble",
              "learner error on its fit set / on T outside it", "final master objective", "val. error initial → final"]
    rows = [[f"{a['label']} (`{a['experiment']}/{a['method']}`)", str(a["runs"]), _num(a["added"], 1), str(a["rejected"]),
             f"{_pct(a['alpha_deg'])} / {_pct(a['alpha_deg_max'])}", _pct(a["alpha_half"]),
             f"{a['stop_degenerate']} / {a['stop_613']}", _pct(a["degenerate_share"]), _num(a["std_median"]),
             _num(a["edge_over_constant"], 2),
             _pct(a["r_misclassified"]), f"{_pct(a['fit_err'])} / {_pct(a['out_err'])}", _num(a["objective"], 4),
             f"{_pct(a['init_val'])} → {_pct(a['final_val'])}"] for a in arms]
    return common.md_table(header, rows)


def _outcome(ok: bool | None, arms: list[dict | None]) -> str:
    if any(a is None for a in arms):
        return "**not run yet** (its arms have no records in this profile)"
    if min(a["runs"] for a in arms) < MIN_RUNS:
        return f"**not resolved** (fewer than {MIN_RUNS} runs an arm)"
    return "**confirmed**" if ok else "**ruled out**"


def section(ctx: ReportContext) -> str:
    """The markdown of the section (empty when no arm has records)."""
    arms = {(e, m): _arm(ctx, e, m) for e, m in ARMS}
    present = [a for a in arms.values() if a is not None]
    if not present:
        return ""
    g = lambda e, m: arms.get((e, m))  # noqa: E731
    lines = ["", "## Why refinement learners degenerate", "",
             "Earlier runs of this harness put most of DDA LL's ensemble weight on learners with constant outputs "
             "(two of opposite sign cancel, so the master problem shrinks every other weight). Each candidate cause "
             f"below names the runs that test it (all on {common.env_label(ctx, common.HARD)}, the pair where it was "
             "worst) and the rule for its outcome. The `diag_*_off` arms reproduce the earlier behaviour (no guard, "
             "no warm-up); every other arm runs with the guard, which refits a degenerate learner with a new seed up "
             "to twice and ends the phase when all three fits are degenerate (`agents/ensembles/dda/algorithm.py`). "
             "A learner is degenerate when the standard deviation of its scores over T is below 0.01 or when it "
             "calls more than 99 % of T one class.", "", _table(present), ""]

    off, guard, warm, ll_all = g("diagnose", "diag_ll_off"), g("diagnose", "diag_ll_guard"), g("ll_nl", "dda_ll"), \
        g("diagnose", "diag_ll_all")
    nl_off, nl, e32, nl_all = g("diagnose", "diag_nl_off"), g("ll_nl", "dda_nl"), g("diagnose", "diag_nl_e32"), \
        g("all_data", "dda_nl_all")
    weak = g("strong_weak", "dda_weak")
    hyps = []
    # H1: the linear loss from a fresh start reaches only the best constant
    ok = None if off is None else (off["degenerate_share"] > 0 and off["alpha_deg"] > 0.5
                                   and abs(off["edge_over_constant_degenerate"] - 1.0) < 0.2)
    hyps.append(("The linear pricing loss (6.10) from a fresh start converges to the constant learner of R's weighted "
                 "majority class (its tanh output saturates; the gradient vanishes), and the master puts its weight "
                 "on such constants.",
                 "`diag_ll_off` (no guard, no warm-up): the share of its refinement learners that are degenerate, the "
                 "edge of those learners divided by the best constant's edge |Σ u_j y_j| (median), and the α they get. "
                 "Confirmed if degenerate learners occur, their edge is within 20 % of the constant's (they are the "
                 "constant) and they hold more than half of α (a few suffice: two of opposite sign cancel).",
                 _outcome(ok, [off]) + ("" if off is None else
                                        f": {_pct(off['degenerate_share'])} of the refinement learners degenerate, their "
                                        f"edge ÷ constant's {_num(off['edge_over_constant_degenerate'], 2)}, α on "
                                        f"them {_pct(off['alpha_deg'])}.")))
    # H2: a cross-entropy warm-up finds non-constant learners on the same objective
    ok = None if guard is None or warm is None else (warm["added"] > guard["added"]
                                                     and warm["degenerate_share"] < guard["degenerate_share"])
    hyps.append(("The constant is a poor local optimum, not the answer of the pricing problem: a cross-entropy "
                 "warm-up (4 of 8 epochs) before the linear loss finds learners that enter the ensemble.",
                 "`diag_ll_guard` (guard, no warm-up) against `ll_nl/dda_ll` (guard and warm-up): confirmed if the "
                 "warm-up adds more refinement learners a run and a smaller share of its refinement fits is degenerate "
                 "(a share, not a count: a run that goes on fits more).",
                 _outcome(ok, [guard, warm]) + ("" if guard is None or warm is None else
                                                f": learners added a run {_num(guard['added'], 1)} → {_num(warm['added'], 1)}, "
                                                f"degenerate share of the refinement fits {_pct(guard['degenerate_share'])} → "
                                                f"{_pct(warm['degenerate_share'])} (rejected fits in all {guard['rejected']} "
                                                f"and {warm['rejected']}).")))
    # H3: the fit set (R alone vs all of T weighted by u)
    ok = None if warm is None or ll_all is None else ll_all["added"] > warm["added"]
    hyps.append(("Fitting on the few points of R alone (|R| ≈ ν|T|) is what starves the linear-loss learner; (6.18) "
                 "and DECOLEARN fit on all of T weighted by u.",
                 "`ll_nl/dda_ll` (on R) against `diagnose/diag_ll_all` (on T, weighted by u), both with guard and "
                 "warm-up: confirmed if the T reading adds more learners.",
                 _outcome(ok, [warm, ll_all]) + ("" if warm is None or ll_all is None else
                                                 f": learners added {_num(warm['added'], 1)} (R) vs "
                                                 f"{_num(ll_all['added'], 1)} (T); val. error "
                                                 f"{_pct(warm['final_val'])} vs {_pct(ll_all['final_val'])}.")))
    # H4: R holds (almost) only misclassified points: learners fitted there anti-generalise
    ok = None if nl is None else (nl["r_misclassified"] > 0.9 and nl["out_err"] > 0.5)
    hyps.append(("With ν below the ensemble's training error, R holds (almost) only points the ensemble misclassifies; "
                 "a learner fitted on them alone learns to disagree with the ensemble and errs on most of T outside R, "
                 "and the master's optimum ρ − λΣξ is near or below 0, where shrinking f (cancelling columns) pays.",
                 "`ll_nl/dda_nl`: the share of R misclassified before each refinement fit, and the learners' error "
                 "on T outside R. Confirmed if the first is above 90 % and the second above 50 %.",
                 _outcome(ok, [nl]) + ("" if nl is None else
                                       f": R misclassified {_pct(nl['r_misclassified'])}, learner error on R "
                                       f"{_pct(nl['fit_err'])} and outside R {_pct(nl['out_err'])}, final objective "
                                       f"{_num(nl['objective'], 4)}.")))
    # H5: too few optimisation steps
    ok = None if nl is None or e32 is None else e32["final_val"] < nl["final_val"] - 0.01
    hyps.append(("Too few optimisation steps: 8 epochs on a few hundred points of R are about 60 Adam steps.",
                 "`ll_nl/dda_nl` against `diagnose/diag_nl_e32` (32 epochs): confirmed if the final validation "
                 "error falls by more than 1 point.",
                 _outcome(ok, [nl, e32]) + ("" if nl is None or e32 is None else
                                            f": val. error {_pct(nl['final_val'])} (8 epochs) vs "
                                            f"{_pct(e32['final_val'])} (32 epochs).")))
    # H6: the guard changes NL
    ok = None if nl is None or nl_off is None else nl_off["alpha_deg"] > 0.05 >= nl["alpha_deg"]
    hyps.append(("NL's weight on degenerate learners comes from the same learners, and keeping them out is enough.",
                 "`diagnose/diag_nl_off` against `ll_nl/dda_nl`: confirmed if α on degenerate learners is above 5 % "
                 "without the guard and at most 5 % with it.",
                 _outcome(ok, [nl_off, nl]) + ("" if nl is None or nl_off is None else
                                               f": α on degenerate {_pct(nl_off['alpha_deg'])} → "
                                               f"{_pct(nl['alpha_deg'])}; val. error {_pct(nl_off['final_val'])} → "
                                               f"{_pct(nl['final_val'])}.")))
    # H7: relu output units die (Table 6.10's weak learners)
    ok = None if weak is None else weak["rejected_initial"] > 0
    hyps.append(("Table 6.10's weak learners (relu output) die: a relu output unit that is negative on every input "
                 "is a constant learner no gradient revives (PyTorch's default biases made that common; the configs "
                 "now use Keras's zero biases).",
                 "`strong_weak/dda_weak`: rejected initial fits. Confirmed if any initial fit was degenerate.",
                 _outcome(ok, [weak]) + ("" if weak is None else f": {weak['rejected_initial']} degenerate initial "
                                                                 f"fit(s) in {weak['runs']} runs.")))
    for i, (what, how, outcome) in enumerate(hyps, 1):
        lines += [f"{i}. **{what}** Test: {how} Outcome: {outcome}"]
    if nl_all is not None:
        lines += ["", f"For comparison, NL with its refinement learners fitted on all of T (`all_data`): learners added "
                      f"{_num(nl_all['added'], 1)}, val. error {_pct(nl_all['init_val'])} → {_pct(nl_all['final_val'])}."]
    return "\n".join(lines) + "\n"
