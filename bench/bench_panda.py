"""Move execution of the chapter 4 envs: today's against the execution it replaced, side by side.

Usage::

    python bench/bench_panda.py [--episodes 20] [--rounds 3] [--out results/bench/panda.json]
                                [--record results/medium/ch4/env_speed.json]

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
reference's rate in the same run. Goal: >= 3x the moves per second of the reference.

Then, apart from the rates (timing each call costs time), where a step's time goes: the PyBullet calls,
the IK iterates and the rest, and in the IK env the physics steps of each phase of a move (driving to the
IK iterates, settling, the gripper). stepSimulation's share bounds what any execution of the same physics
can gain. ``--record`` writes the result where the chapter 4 report reads it (its "Env speed" section).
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

from bench.panda_reference import ReferenceIKEnv, ReferenceJointEnv  # noqa: E402
from envs.panda.pick_place import PandaPickPlaceWallEnv, PandaPickPlaceWallIKEnv  # noqa: E402
from envs.panda.scripted import scripted_ik_policy  # noqa: E402
from harness import versions  # noqa: E402
from harness.records import write_json_atomic  # noqa: E402

GOAL_RATIO = 3.0
JOINT_STEPS_PER_EPISODE = 25  # joint env: random control steps (each from its own reset) per --episodes and round
# the PyBullet calls the envs make every physics step or move, timed one by one in the breakdown
TIMED_CALLS = {"stepSimulation": "physics (stepSimulation)", "getContactPoints": "contact queries",
               "getJointStates": "joint-state reads", "setJointMotorControlArray": "motor commands"}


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


def breakdown(make_env, n: int, scripted: bool) -> dict:
    """Where a step's time goes: the same moves as ``_moves`` with the PyBullet calls, the IK iterates and
    (IK env) the phases of a move timed one by one. Returns seconds per step of each part and the physics steps
    per step of each phase. Timed apart from the rates, since timing every call costs time itself."""
    import pybullet

    from envs.panda import kinematics as K
    from envs.panda.scene import ARM_JOINTS

    env = make_env()
    seconds: dict[str, float] = dict.fromkeys([*TIMED_CALLS.values(), "IK iterates (LM)"], 0.0)
    phases: dict[str, list] = {}
    originals = {name: getattr(pybullet, name) for name in TIMED_CALLS}
    original_iterates = K.ik_iterates

    def timed(name, f):
        def call(*a, **k):
            t0 = time.perf_counter()
            try:
                return f(*a, **k)
            finally:
                seconds[TIMED_CALLS[name]] += time.perf_counter() - t0
        return call

    def timed_iterates(*a, **k):
        it = original_iterates(*a, **k)
        while True:
            t0 = time.perf_counter()
            try:
                x = next(it)
            except StopIteration:
                return
            finally:
                seconds["IK iterates (LM)"] += time.perf_counter() - t0
            yield x

    def phase(name_of, f):
        def call(*a, **k):
            n0 = env._n_physics
            out = f(*a, **k)
            phases.setdefault(name_of(*a), [0])[0] += env._n_physics - n0
            return out
        return call

    try:
        for name, f in originals.items():
            setattr(pybullet, name, timed(name, f))
        K.ik_iterates = timed_iterates
        if hasattr(env, "_drive_to"):
            env._drive_to = phase(lambda *a: "drive to the IK iterates", env._drive_to)
            env._hold = phase(lambda secs, deadline, joints, *a: "settle" if list(joints) == list(ARM_JOINTS) else "gripper",
                              env._hold)
        steps, total, _ = _moves(env, n, scripted)
    finally:
        for name, f in originals.items():
            setattr(pybullet, name, f)
        K.ik_iterates = original_iterates
        env.close()
    physics = sum(v[0] for v in phases.values()) or None
    seconds = {k: v / steps for k, v in seconds.items() if v > 0}
    seconds["other Python (observation, reward, smoothness, env logic)"] = total / steps - sum(seconds.values())
    return {"steps": steps, "seconds_per_step": total / steps, "parts_s": seconds,
            "physics_steps_per_step": {k: v[0] / steps for k, v in phases.items()} if physics else {}}


def _print_breakdown(name: str, unit: str, b: dict) -> None:
    total = b["seconds_per_step"]
    print(f"\n{name}: where a {unit}'s time goes ({b['steps']} {unit}s, {1000 * total:.2f} ms each, timed call by call)")
    for part, sec in b["parts_s"].items():
        print(f"  {part:58s} {1000 * sec:8.2f} ms  {100 * sec / total:5.1f} %")
    if b["physics_steps_per_step"]:
        n = sum(b["physics_steps_per_step"].values())
        print(f"  physics steps per {unit}: {n:.0f} = " + ", ".join(
            f"{k} {v:.0f} ({100 * v / n:.0f} %)" for k, v in b["physics_steps_per_step"].items()))
    share = b["parts_s"].get(TIMED_CALLS["stepSimulation"], 0.0) / total
    if share:
        print(f"  the same physics cannot run faster than x{1 / share:.2f} this execution (stepSimulation alone "
              f"takes {100 * share:.0f} %)")


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--episodes", type=int, default=20, help="random single moves per variant and round (plus 2 scripted episodes)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--out", default="results/bench/panda.json")
    ap.add_argument("--record", type=Path, default=None,
                    help="also write the result here as a chapter 4 record that its report reads "
                         "(results/<profile>/ch4/env_speed.json)")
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
                m, s, e = _moves(env, JOINT_STEPS_PER_EPISODE * args.episodes if joint else (2 if scripted else args.episodes), scripted)
                totals[name][0] += m
                totals[name][1] += s
                ends.setdefault(name, []).extend(e)
    for env in envs.values():
        env.close()
    rates = {k: m / s for k, (m, s) in totals.items()}
    out = {"machine": platform.platform(), "python": platform.python_version(), "host": versions.host(),
           "commit": versions.git_commit(), "date": time.strftime("%Y-%m-%d", time.gmtime()),
           "load_average": os.getloadavg()[0], "episodes": args.episodes,
           "joint_steps": JOINT_STEPS_PER_EPISODE * args.episodes,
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
    out["breakdown"] = {}
    for name, (unit, n, scripted) in {"IK env, current, random moves": ("move", args.episodes, False),
                                      "IK env, current, scripted episodes": ("move", 2, True),
                                      "joint env, current": ("control step", JOINT_STEPS_PER_EPISODE * args.episodes, False)}.items():
        make = variants[name.split(",")[0] + ", current"]
        out["breakdown"][name] = b = breakdown(make, n, scripted)
        _print_breakdown(name, unit, b)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(out, indent=2) + "\n")
    if args.record is not None:
        args.record.parent.mkdir(parents=True, exist_ok=True)
        write_json_atomic(args.record, out)
        print(f"wrote {args.record}")
    return out


if __name__ == "__main__":
    main()
