"""Time the DDA master problem (6.5)/(6.6) at 10,000 points x 40 learners, HiGHS and Clarabel.

    python bench/bench_master.py [--out results/bench/master.json] [--repeats 3]

The instance is synthetic: learner outputs tanh(z + 0.6 y) with z standard normal, i.e. weak
learners correlated with the labels, nu = 0.2 (Table 6.8). Times are wall-clock seconds of one
``solve_master`` call (model building included), median over the repeats. The goal is a
master solve below 0.5 s.

It then times one DDA refinement iteration (Algorithm 6.3) at the thesis's size, unless
``--no-refinement``: fit one Table 6.9 refinement learner (8 epochs) on the active set of nu |T|
synthetic 3x32x32 images, predict all |T| training and 2,000 validation images, and re-solve the
master problem with the new column (HiGHS), one torch thread.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agents.ensembles.master import active_set, solve_master  # noqa: E402

GOAL_S = 0.5

# (label, solver, keyword arguments); the first row per solver is its default configuration.
CONFIGS = [
    ("highs default: (6.6), working set, highspy", "highs", {}),
    ("highs (6.6), working set, cvxpy", "highs", dict(backend="cvxpy")),
    ("highs (6.6), full LP, cvxpy", "highs", dict(working_set=False, backend="cvxpy")),
    ("clarabel default: (6.6), working set", "clarabel", {}),
    ("clarabel (6.5), working set", "clarabel", dict(formulation="primal")),
    ("clarabel (6.5), full LP", "clarabel", dict(formulation="primal", working_set=False)),
]


def make_instance(n_points: int, n_learners: int, seed: int):
    rng = np.random.default_rng(seed)
    y = rng.choice([-1.0, 1.0], size=n_points)
    H = np.tanh(rng.normal(size=(n_points, n_learners)) + 0.6 * y[:, None])
    return H, y


def time_refinement_iteration(H: np.ndarray, y: np.ndarray, nu: float, n_val: int = 2000, seed: int = 0) -> dict:
    """Seconds of one refinement iteration (fit on R, predict T and the validation set, re-solve)."""
    import time

    import torch

    from agents.ensembles.learners import TABLE_6_9_REFINEMENT, fit_base_learner

    torch.set_num_threads(1)
    rng = np.random.default_rng(seed)
    # images whose mean brightness carries the label weakly, so the learner has something to fit
    x = (rng.normal(size=(len(y), 3, 32, 32)) + 0.3 * y[:, None, None, None]).astype(np.float32)
    x_val = rng.normal(size=(n_val, 3, 32, 32)).astype(np.float32)
    master = solve_master(H, y, nu, "highs")
    R = active_set(master)
    t0 = time.perf_counter()
    h = fit_base_learner(x[R], y[R], TABLE_6_9_REFINEMENT, seed=seed)
    t1 = time.perf_counter()
    col = h.predict(x)
    h.predict(x_val)
    t2 = time.perf_counter()
    res = solve_master(np.column_stack([H, col]), y, nu, "highs")
    t3 = time.perf_counter()
    return dict(fit_points=int(R.size), epochs=TABLE_6_9_REFINEMENT.epochs, fit_s=t1 - t0, predict_s=t2 - t1,
                master_s=t3 - t2, total_s=t3 - t0, n_val=n_val, objective_after=res.objective)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("results/bench/master.json"),
                    help="write the results as JSON here (default: %(default)s)")
    ap.add_argument("--points", type=int, default=10_000)
    ap.add_argument("--learners", type=int, default=40)
    ap.add_argument("--nu", type=float, default=0.2)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-refinement", action="store_true", help="skip timing one DDA refinement iteration")
    args = ap.parse_args(argv)
    if args.points < 2 or args.learners < 1 or args.repeats < 1 or not 0 < args.nu <= 1:
        ap.error(f"need --points >= 2, --learners >= 1, --repeats >= 1 and 0 < --nu <= 1; got "
                 f"{args.points}, {args.learners}, {args.repeats}, {args.nu}")

    H, y = make_instance(args.points, args.learners, args.seed)
    solve_master(H[:200], y[:200], args.nu, "highs")  # import/initialise both solvers once
    solve_master(H[:200], y[:200], args.nu, "clarabel")

    rows = []
    for label, solver, kw in CONFIGS:
        times, res = [], None
        for _ in range(args.repeats):
            res = solve_master(H, y, args.nu, solver, **kw)
            times.append(res.solve_time)
        rows.append(
            dict(
                config=label,
                solver=solver,
                formulation=res.formulation,
                backend=res.backend,
                working_set=kw.get("working_set", True),
                median_s=statistics.median(times),
                min_s=min(times),
                times_s=times,
                objective=res.objective,
                n_rounds=res.n_rounds,
                working_set_size=res.working_set_size,
                u_positive=int(np.count_nonzero(res.u > 0)),
                active_set_size=int(active_set(res).size),
                nonzero_alpha=int(np.count_nonzero(res.alpha > 1e-9)),
            )
        )

    print(f"master problem: {args.points} points x {args.learners} learners, nu={args.nu}, "
          f"lambda={1 / (args.nu * args.points):.3g}, {args.repeats} repeats, "
          f"{os.cpu_count()} CPUs")
    head = f"{'configuration':44s} {'median s':>9s} {'min s':>7s} {'rounds':>6s} {'|W|':>6s} " \
           f"{'u>0':>6s} {'|R|':>6s} {'objective':>14s}"
    print(head)
    print("-" * len(head))
    for r in rows:
        print(f"{r['config']:44s} {r['median_s']:9.3f} {r['min_s']:7.3f} {r['n_rounds']:6d} "
              f"{r['working_set_size']:6d} {r['u_positive']:6d} {r['active_set_size']:6d} "
              f"{r['objective']:14.10f}")
    goals = {}
    for solver in ("highs", "clarabel"):
        default = next(r for r in rows if r["solver"] == solver)
        goals[solver] = default["median_s"] < GOAL_S
        print(f"goal: {solver} (default configuration) master solve {default['median_s']:.3f} s "
              f"{'<' if goals[solver] else '>='} {GOAL_S} s: {'met' if goals[solver] else 'NOT met'}")

    refinement = None
    if not args.no_refinement:
        refinement = time_refinement_iteration(H, y, args.nu, seed=args.seed)
        print(f"one DDA refinement iteration (Table 6.9 learner, {refinement['epochs']} epochs on |R| = "
              f"{refinement['fit_points']}, predict {args.points} + {refinement['n_val']} images, HiGHS re-solve): "
              f"{refinement['total_s']:.1f} s (fit {refinement['fit_s']:.1f}, predict {refinement['predict_s']:.1f}, "
              f"master {refinement['master_s']:.2f})")

    if args.out is not None:
        from importlib.metadata import version

        import cvxpy

        payload = dict(
            benchmark="master problem (6.5)/(6.6)",
            n_points=args.points,
            n_learners=args.learners,
            nu=args.nu,
            repeats=args.repeats,
            seed=args.seed,
            goal_s=GOAL_S,
            goal_met=goals,
            rows=rows,
            refinement_iteration=refinement,
            environment=dict(
                python=platform.python_version(),
                machine=platform.machine(),
                cpu_count=os.cpu_count(),
                cvxpy=cvxpy.__version__,
                highspy=version("highspy"),
                clarabel=version("clarabel"),
                numpy=np.__version__,
            ),
        )
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(payload, indent=2))
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
