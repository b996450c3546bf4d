"""Hand-written policies of the RL-IK env that stop at each stage of the task, or crash at it (issue 37's H3):
what a reward pays for each plateau a learner can sit on.

Every policy is a plan of eight moves built from the scripted solution's moves
(:func:`envs.panda.scripted.scripted_waypoints`, recomputed from the current observation at every move,
as the scripted policy does) and from crash targets; a plan shorter than eight moves repeats its last move
(a hold). :data:`ORDER` lists the stopping policies from best to worst, the order a reward should rank
their returns in, every crash below them all.
"""

from __future__ import annotations

import numpy as np

from .scene import TABLE_TOP, WALL_CENTER, ik_action
from .scripted import scripted_waypoints


def _crash_target(kind: str, obs: np.ndarray) -> tuple[np.ndarray, float, bool]:
    """A TCP target that ends the move in a collision (position, yaw, gripper open)."""
    wp = scripted_waypoints(obs)
    cube, tray = obs[21:24], obs[27:30]
    if kind == "table_beside":  # the fingertips down onto the table 8 cm beside the cube
        return np.array([cube[0] + 0.08, cube[1], TABLE_TOP]), wp[0][1], True
    if kind == "wall":  # into the wall's middle
        return np.array([WALL_CENTER[0], WALL_CENTER[1], TABLE_TOP + 0.075]), 0.0, True
    if kind == "table_down":  # gripped: push the gripper down into the table
        return np.array([cube[0], cube[1], TABLE_TOP]), wp[1][1], False
    if kind == "low_carry":  # gripped, 3 cm up: straight at the tray, low, into the wall
        return np.array([tray[0], tray[1], TABLE_TOP + 0.06]), wp[1][1], False
    if kind == "wall_top":  # lifted: down onto the wall's crest
        return np.array([cube[0], WALL_CENTER[1], TABLE_TOP + 0.13]), wp[2][1], False
    if kind == "tray_rim":  # over the tray: down into its rim, still holding the cube
        return np.array([tray[0] + 0.11, tray[1], TABLE_TOP + 0.03]), 0.0, False
    raise ValueError(f"unknown crash target {kind!r}")


# name -> (what it does, plan: scripted move indices or crash targets)
POLICIES: dict[str, tuple[str, list]] = {
    "success": ("the scripted solution", [0, 1, 2, 3, 4, 5, 6, 7]),
    "carry_tray_hold": ("grasp, lift, carry over the wall and hold the cube above the tray", [0, 1, 2, 3, 4]),
    "carry_wall_hold": ("grasp, lift and hold the cube above the wall", [0, 1, 2, 3]),
    "grasp_hold": ("grasp, lift and hold the cube above its start", [0, 1, 2]),
    "grip": ("close the gripper on the cube and stay", [0, 1]),
    "hover": ("move above the cube and stay", [0]),
    "crash_table_first": ("crash into the table beside the cube in the first move", ["table_beside"]),
    "crash_wall_first": ("crash into the wall in the first move", ["wall"]),
    "crash_table_gripped": ("grip the cube, then push it into the table", [0, 1, "table_down"]),
    "crash_wall_low_carry": ("grip, then carry the cube low straight at the tray, into the wall", [0, 1, "low_carry"]),
    "crash_wall_top": ("grasp and lift, then down onto the wall's crest", [0, 1, 2, "wall_top"]),
    "crash_tray_rim": ("carry over the wall, then into the tray's rim", [0, 1, 2, 3, 4, "tray_rim"]),
    "crash_table_late": ("hover above the cube for seven moves, crash into the table on the eighth",
                         [0, 0, 0, 0, 0, 0, 0, "table_beside"]),
}
#: the stopping policies, best first: a reward should rank their returns in this strict order
ORDER = ("success", "carry_tray_hold", "carry_wall_hold", "grasp_hold", "grip", "hover")
CRASHES = tuple(name for name in POLICIES if name.startswith("crash_"))


def handwritten_action(name: str, obs) -> np.ndarray:
    """The action of policy ``name`` for an ``"euler"`` observation (its "moves used" entry picks the move)."""
    if name not in POLICIES:
        raise ValueError(f"unknown hand-written policy {name!r}; accepted: {', '.join(POLICIES)}")
    obs = np.asarray(obs, dtype=float)
    plan = POLICIES[name][1]
    step = plan[min(int(round(obs[30])), len(plan) - 1)]
    xyz, yaw, open_ = scripted_waypoints(obs)[step] if isinstance(step, int) else _crash_target(step, obs)
    return ik_action(xyz, yaw=yaw, gripper_open=open_)


def run_episode(env, name: str, seed: int) -> dict:
    """One episode of policy ``name`` on an RL-IK env (any observation and reward): its return, how it
    ended and whether the cube was lifted."""
    env.reset(seed=seed)
    base = env.unwrapped
    total, moves = 0.0, 0
    while True:
        _, r, terminated, truncated, info = env.step(handwritten_action(name, base.euler_observation()))
        total += float(r)
        moves += 1
        if terminated or truncated:
            break
    return {"policy": name, "return": total, "moves": moves, "termination": info["termination"],
            "collision_with": info.get("collision_with"), "cube_lifted": bool(info["cube_lifted"])}


def order_holds(returns: dict[str, float]) -> tuple[bool, list[str]]:
    """Whether ``returns`` (policy -> return) rank :data:`ORDER` strictly, best first, with every crash
    below the last of them; and the broken pairs, as ``"a <= b"``."""
    broken = [f"{a} <= {b}" for a, b in zip(ORDER, ORDER[1:]) if not returns[a] > returns[b]]
    broken += [f"{ORDER[-1]} <= {c}" for c in CRASHES if not returns[c] < returns[ORDER[-1]]]
    return not broken, broken
