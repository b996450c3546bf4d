"""IK benchmark: our Levenberg-Marquardt solver (eq. 4.7) against PyBullet's calculateInverseKinematics.

Usage::

    python bench/bench_ik.py [--n 1000] [--out results/bench/ik.json] [--seed 0]

Both solvers get the same N reachable targets (flange poses of uniformly random
in-limit configurations) and the same random in-limit start configuration per
target.  PyBullet runs on the Panda URDF of pybullet_data in DIRECT mode, with
the target position and orientation of the flange link ``panda_link8``.  Every
final configuration, ours included, is judged by PyBullet's own link state, so
both are measured with the same ruler.  Success: position error <= 1e-4 m,
orientation error (geodesic angle) <= 1e-3 rad and all joints inside Franka's
limits.  Per-target solves of the solvers are interleaved, so load from other
processes on the machine falls on all of them alike.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import pybullet  # noqa: E402
import pybullet_data  # noqa: E402

from envs.panda import kinematics as K  # noqa: E402

SUCCESS_POS = 1e-4  # m
SUCCESS_ORI = 1e-3  # rad
GOAL_SINGLE_SOLVE_S = 1e-3  # issue 19: one solve_ik call in at most 1 ms (median) ...
GOAL_SUCCESS_RATE = 1.0  # ... at 100 % success on the benchmark's targets
FLANGE_LINK = 7  # panda_link8 in panda.urdf

# PyBullet settings: its defaults, and two with more iterations and a tighter
# position threshold (residualThreshold only looks at the position).
PYBULLET_CONFIGS = {
    "pybullet-default (20 it, 1e-4)": dict(maxNumIterations=20, residualThreshold=1e-4),
    "pybullet (200 it, 1e-7)": dict(maxNumIterations=200, residualThreshold=1e-7),
    "pybullet (1000 it, 1e-10)": dict(maxNumIterations=1000, residualThreshold=1e-10),
    "pybullet-nullspace limits (1000 it, 1e-10)": dict(maxNumIterations=1000, residualThreshold=1e-10, nullspace=True),
}


def _pybullet_solver(cid, robot):
    lower = list(K.Q_MIN) + [0.0, 0.0]
    upper = list(K.Q_MAX) + [0.04, 0.04]
    ranges = [hi - lo for lo, hi in zip(lower, upper)]

    def solve(T, q0, maxNumIterations, residualThreshold, nullspace=False):
        for j in range(7):
            pybullet.resetJointState(robot, j, q0[j], physicsClientId=cid)
        pos = T[:3, 3].tolist()
        quat = pybullet.getQuaternionFromEuler(K.pose_vector(T)[3:].tolist())
        kw = dict(maxNumIterations=maxNumIterations, residualThreshold=residualThreshold, physicsClientId=cid)
        if nullspace:
            kw.update(lowerLimits=lower, upperLimits=upper, jointRanges=ranges, restPoses=list(q0) + [0.0, 0.0])
        t = time.perf_counter()
        sol = pybullet.calculateInverseKinematics(robot, FLANGE_LINK, pos, quat, **kw)
        return np.asarray(sol[:7]), time.perf_counter() - t

    return solve


def _measure(cid, robot, q):
    """Flange pose of q by PyBullet's own link state."""
    for j in range(7):
        pybullet.resetJointState(robot, j, q[j], physicsClientId=cid)
    state = pybullet.getLinkState(robot, FLANGE_LINK, computeForwardKinematics=True, physicsClientId=cid)
    T = np.eye(4)
    T[:3, :3] = np.reshape(pybullet.getMatrixFromQuaternion(state[5]), (3, 3))
    T[:3, 3] = state[4]
    return T


def _summary(q, times, targets, cid, robot):
    q = np.asarray(q)
    T = np.stack([_measure(cid, robot, qk) for qk in q])
    pos = K.position_error(T, targets)
    ori = K.orientation_error(T, targets)
    in_limits = np.all((q >= K.Q_MIN - 1e-9) & (q <= K.Q_MAX + 1e-9), axis=1)
    within_tol = (pos <= SUCCESS_POS) & (ori <= SUCCESS_ORI)
    times = np.asarray(times)
    return {
        "success_rate": float(np.mean(within_tol & in_limits)),
        "success_rate_ignoring_limits": float(np.mean(within_tol)),
        "in_limits_rate": float(np.mean(in_limits)),
        "position_error_median_m": float(np.median(pos)),
        "position_error_p95_m": float(np.percentile(pos, 95)),
        "orientation_error_median_rad": float(np.median(ori)),
        "orientation_error_p95_rad": float(np.percentile(ori, 95)),
        "time_per_solve_median_s": float(np.median(times)),
        "time_per_solve_mean_s": float(np.mean(times)),
    }


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=1000, help="number of targets (default 1000)")
    parser.add_argument("--out", type=Path, default=Path("results/bench/ik.json"))
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    if args.n < 1:
        parser.error(f"--n must be >= 1, got {args.n}")

    rng = np.random.default_rng(args.seed)
    targets = K.forward_kinematics(K.random_configurations(args.n, rng))
    starts = K.random_configurations(args.n, rng)

    cid = pybullet.connect(pybullet.DIRECT)
    robot = pybullet.loadURDF(
        str(Path(pybullet_data.getDataPath()) / "franka_panda" / "panda.urdf"), useFixedBase=True, physicsClientId=cid
    )
    pb_solve = _pybullet_solver(cid, robot)

    ours = {
        "ours LM (eq. 4.7, defaults)": {},
        "ours LM, rotation residual": {"residual": "rotation"},
        "ours LM, random starts only": {"seeding": "random"},
    }
    K.solve_ik(targets[0], starts[0])  # builds the nearest-seed table once, outside the timing
    q_res = {name: [] for name in [*ours, *PYBULLET_CONFIGS]}
    t_res = {name: [] for name in q_res}
    for k in range(args.n):
        for name, opts in ours.items():
            t = time.perf_counter()
            res = K.solve_ik(targets[k], starts[k], seed=args.seed * 100003 + k, **opts)
            t_res[name].append(time.perf_counter() - t)
            q_res[name].append(res.q)
        for name, cfg in PYBULLET_CONFIGS.items():
            q, dt = pb_solve(targets[k], starts[k], **cfg)
            q_res[name].append(q)
            t_res[name].append(dt)

    # the vectorised solver on all targets at once: amortised time per solve
    t = time.perf_counter()
    batch = K.solve_ik_batch(targets, starts, seed=args.seed)
    t_batch = time.perf_counter() - t
    name_batch = f"ours LM batched (N={args.n}, amortised)"
    q_res[name_batch] = list(batch.q)
    t_res[name_batch] = [t_batch / args.n] * args.n

    results = {name: _summary(q_res[name], t_res[name], targets, cid, robot) for name in q_res}
    pybullet.disconnect(cid)

    reference = "ours LM (eq. 4.7, defaults)"
    for r in results.values():
        r["time_ratio_ours_over_this"] = results[reference]["time_per_solve_median_s"] / r["time_per_solve_median_s"]

    header = f"{'solver':44s} {'success':>8s} {'succ*':>6s} {'pos med':>9s} {'pos p95':>9s} {'ori med':>9s} {'ori p95':>9s} {'t med ms':>9s} {'ours/this':>9s}"
    print(f"IK benchmark: {args.n} reachable targets, random in-limit starts, success = pos <= {SUCCESS_POS} m, "
          f"ori <= {SUCCESS_ORI} rad, inside Franka limits (succ* ignores the limits)")
    print(header)
    print("-" * len(header))
    for name, r in results.items():
        print(
            f"{name:44s} {r['success_rate']:8.3f} {r['success_rate_ignoring_limits']:6.3f} "
            f"{r['position_error_median_m']:9.1e} {r['position_error_p95_m']:9.1e} "
            f"{r['orientation_error_median_rad']:9.1e} {r['orientation_error_p95_rad']:9.1e} "
            f"{1e3 * r['time_per_solve_median_s']:9.3f} {r['time_ratio_ours_over_this']:9.2f}"
        )

    ours = results[reference]
    met = ours["time_per_solve_median_s"] <= GOAL_SINGLE_SOLVE_S and ours["success_rate"] >= GOAL_SUCCESS_RATE
    print(f"goal: {reference} single solve {1e3 * ours['time_per_solve_median_s']:.3f} ms (median) at "
          f"{100 * ours['success_rate']:.1f} % success, against <= {1e3 * GOAL_SINGLE_SOLVE_S:g} ms at "
          f"{100 * GOAL_SUCCESS_RATE:g} %: {'met' if met else 'not met'} (load average "
          f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; a loaded machine measures more)")

    report = {
        "n_targets": args.n,
        "goal": {"single_solve_median_s": GOAL_SINGLE_SOLVE_S, "success_rate": GOAL_SUCCESS_RATE, "met": met},
        "seed": args.seed,
        "success_position_m": SUCCESS_POS,
        "success_orientation_rad": SUCCESS_ORI,
        "errors_measured_by": "pybullet getLinkState of panda_link8 (URDF link frame)",
        "pybullet_configs": {k: {kk: vv for kk, vv in v.items()} for k, v in PYBULLET_CONFIGS.items()},
        "results": results,
        "machine": {
            "platform": platform.platform(),
            "python": platform.python_version(),
            "numpy": np.__version__,
            "cpu_count": os.cpu_count(),
            "load_average_1min_at_end": os.getloadavg()[0] if hasattr(os, "getloadavg") else None,
        },
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=2))
    print(f"written {args.out}")
    return report


if __name__ == "__main__":
    main()
