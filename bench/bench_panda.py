"""Move execution of the chapter 4 envs: today's against the execution it replaced, side by side.

Usage::

    python bench/bench_panda.py [--episodes 20] [--rounds 3] [--out results/bench/panda.json]

The same moves (single random moves, each from a reset with its own seed, and two scripted
8-move episodes; in the joint env single random control steps) run through

* ``reference``: the execution before the speed-up (``bench/panda_reference.py``: three contact
  queries per physics step, the targets of a stretch interpolated tick by tick);
* ``current``: the envs as they are (the same physics, bit for bit: ``tests/test_panda_speed.py``);
* ``current, joint_speed 2.0`` (IK env only): the arm follows the IK iterates at 2 rad/s instead of
  1 rad/s (Franka's limits are 2.175-2.61 rad/s): different physics, fewer physics steps a move;
  the bench prints how far its moves end from the reference's (TCP position, joint angles).

Rounds alternate the variants, so load from other processes falls on all alike; the rates are
moves (IK env) or control steps (joint env) per second spent in ``step()``, the ratio is over the
reference's rate in the same run. Goal (issue 13): >= 3x the moves per second of the reference.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench.panda_reference import ReferenceIKEnv, ReferenceJointEnv  # noqa: E402
from envs.panda.pick_place import PandaPickPlaceWallEnv, PandaPickPlaceWallIKEnv  # noqa: E402
from envs.panda.scripted import scripted_ik_policy  # noqa: E402

GOAL_RATIO = 3.0


def _moves(env, n: int, scripted: bool):
    """The same moves for every variant: n single random moves, each from a fresh reset with its own
    seed (so every variant starts each move from the same state), or with ``scripted`` n scripted
    episodes of 8 moves. Returns (moves, seconds, end state per move: (q, TCP xyz))."""
    ends, moves, seconds = [], 0, 0.0
    for seed in range(n):
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(seed)
        for _ in range(env.max_moves if scripted else 1):
            a = scripted_ik_policy(obs) if scripted else rng.uniform(-1, 1, env.action_space.shape)
            t0 = time.perf_counter()
            obs, _, term, trunc, _ = env.step(a)
            seconds += time.perf_counter() - t0
            moves += 1
            ends.append((obs[:7].astype(float), obs[15:18].astype(float)))
            if term or trunc:
                break
    return moves, seconds, ends


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--episodes", type=int, default=20, help="random single moves per variant and round (plus 2 scripted episodes)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--out", default="results/bench/panda.json")
    args = ap.parse_args(argv)
    if args.episodes < 1 or args.rounds < 1:
        ap.error(f"--episodes and --rounds must be >= 1; got {args.episodes}, {args.rounds}")
    variants = {
        "IK env, reference": lambda: ReferenceIKEnv(reward="shaped"),
        "IK env, current": lambda: PandaPickPlaceWallIKEnv(reward="shaped"),
        "IK env, current, joint_speed 2.0": lambda: PandaPickPlaceWallIKEnv(reward="shaped", joint_speed=2.0),
        "joint env, reference": lambda: ReferenceJointEnv(reward="shaped"),
        "joint env, current": lambda: PandaPickPlaceWallEnv(reward="shaped"),
    }
    envs = {k: f() for k, f in variants.items()}
    totals = {k: [0, 0.0] for k in variants}
    ends: dict[str, list] = {}
    for _ in range(args.rounds):
        for name, env in envs.items():
            joint = name.startswith("joint")
            for scripted in ((False,) if joint else (False, True)):
                m, s, e = _moves(env, 5 * args.episodes if joint else (2 if scripted else args.episodes), scripted)
                totals[name][0] += m
                totals[name][1] += s
                ends.setdefault(name, []).extend(e)
    for env in envs.values():
        env.close()
    rates = {k: m / s for k, (m, s) in totals.items()}
    out = {"machine": platform.platform(), "python": platform.python_version(), "episodes": args.episodes,
           "rounds": args.rounds, "rates": rates, "unit": {k: "control steps/s" if k.startswith("joint") else "moves/s"
                                                           for k in rates}}
    print(f"{'variant':36s} {'rate':>9s}  {'x reference':>11s}")
    for k, r in rates.items():
        ref = rates["joint env, reference" if k.startswith("joint") else "IK env, reference"]
        out.setdefault("ratio", {})[k] = r / ref
        print(f"{k:36s} {r:9.2f}  {r / ref:11.2f}   {out['unit'][k]}")
    # how far the moves end from the reference's: identical for "current" (same physics)
    for k in ("IK env, current", "IK env, current, joint_speed 2.0"):
        a, b = ends[k], ends["IK env, reference"]
        n = min(len(a), len(b))
        dq = max(float(np.abs(x[0] - y[0]).max()) for x, y in zip(a[:n], b[:n]))
        dp = max(float(np.linalg.norm(x[1] - y[1])) for x, y in zip(a[:n], b[:n]))
        same_len = len(a) == len(b)
        out.setdefault("end_difference", {})[k] = {"max_joint_rad": dq, "max_tcp_m": dp, "same_number_of_moves": same_len}
        print(f"{k}: move ends differ from the reference's by at most {dq:.3g} rad, {1000 * dp:.3g} mm"
              f"{'' if same_len else ' (the scripted episodes end after different numbers of moves)'}")
    best = max(out["ratio"]["IK env, current"], out["ratio"]["IK env, current, joint_speed 2.0"])
    print(f"\ngoal: >= {GOAL_RATIO}x the reference's moves/s (IK env): same physics "
          f"{out['ratio']['IK env, current']:.2f}x, joint_speed 2.0 {out['ratio']['IK env, current, joint_speed 2.0']:.2f}x: "
          f"{'met' if best >= GOAL_RATIO else 'not met'}")
    out["goal"] = {"goal_ratio": GOAL_RATIO, "same_physics_ratio": out["ratio"]["IK env, current"], "met": best >= GOAL_RATIO}
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(out, indent=2) + "\n")
    return out


if __name__ == "__main__":
    main()
