"""The IK env's faster move execution (one contact query per physics step, the targets of a
stretch computed at once) drives the same physics as the execution it replaced
(``bench/panda_reference.py``): the same observations, rewards and endings, bit for bit, on
random moves (collisions, time limits and all) and on the scripted solution."""

import numpy as np
import pytest

from bench.panda_reference import ReferenceIKEnv
from envs.panda.pick_place import PandaPickPlaceWallIKEnv
from envs.panda.scripted import scripted_ik_policy


def _rollout(env, policy, seeds):
    out = []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(seed)
        for _ in range(env.max_moves):
            obs, r, term, trunc, info = env.step(policy(obs, rng))
            out.append((obs.copy(), r, term, trunc, info["termination"], info["collision_with"], info["sim_time"],
                        info["joint_mean_sq_jerk"]))
            if term or trunc:
                break
    return out


def _random_actions(obs, rng):
    return rng.uniform(-1, 1, 7)


def _scripted_actions(obs, rng):
    return scripted_ik_policy(obs)


@pytest.mark.parametrize("actions_for, seeds", [(_random_actions, range(6)), (_scripted_actions, range(2))])
def test_fast_execution_gives_the_reference_physics_bit_for_bit(actions_for, seeds):
    new, ref = PandaPickPlaceWallIKEnv(reward="shaped"), ReferenceIKEnv(reward="shaped")
    try:
        a, b = _rollout(new, actions_for, seeds), _rollout(ref, actions_for, seeds)
    finally:
        new.close()
        ref.close()
    assert len(a) == len(b) > len(list(seeds))
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x[0], y[0])
        assert x[1:] == y[1:]
    if actions_for is _random_actions:  # the random moves include endings other than the move limit
        assert {x[4] for x in a} - {None, "move_limit"}


def test_joint_speed_is_checked():
    for bad in (0.0, -1.0, 3.0, float("nan"), True):
        with pytest.raises(ValueError, match="joint_speed must lie in"):
            PandaPickPlaceWallIKEnv(joint_speed=bad)


def test_breakdown_accounts_for_every_physics_step_and_restores_pybullet(monkeypatch):
    """bench_panda's breakdown: the phases' physics steps add up to the physics steps actually taken (counted
    here on our own), the parts to the step's time, and the timed PyBullet calls and IK iterates are put back."""
    import pybullet

    from bench import bench_panda
    from envs.panda import kinematics as K

    original = pybullet.stepSimulation
    count = [0]

    def counted(*a, **k):
        count[0] += 1
        return original(*a, **k)

    monkeypatch.setattr(pybullet, "stepSimulation", counted)
    before = (pybullet.stepSimulation, pybullet.getContactPoints, pybullet.getJointStates, K.ik_iterates)
    make = lambda: PandaPickPlaceWallIKEnv(reward="shaped")  # noqa: E731
    count[0] = 0
    b = bench_panda.breakdown(make, 2, scripted=True)
    assert (pybullet.stepSimulation, pybullet.getContactPoints, pybullet.getJointStates, K.ik_iterates) == before
    assert b["steps"] > 2  # two scripted episodes of several moves
    phases = b["physics_steps_per_step"]
    assert set(phases) == {"drive to the IK iterates", "settle", "gripper"}
    resets = count[0] - round(sum(phases.values()) * b["steps"])
    assert resets >= 0  # reset() may step the physics too; moves never step it outside the three phases
    env = make()
    count[0] = 0
    env.reset(seed=0)
    per_reset = count[0]
    env.close()
    assert resets == 2 * per_reset
    assert sum(b["parts_s"].values()) == pytest.approx(b["seconds_per_step"])
    assert b["parts_s"][bench_panda.TIMED_CALLS["stepSimulation"]] > 0.3 * b["seconds_per_step"]
    assert b["parts_s"]["IK iterates (LM)"] > 0
