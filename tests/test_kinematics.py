"""Franka Panda kinematics (thesis Sections 4.1-4.2): FK against PyBullet and the URDF, Jacobians, IK."""

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from envs.panda import kinematics as K

pybullet = pytest.importorskip("pybullet")
pybullet_data = pytest.importorskip("pybullet_data")

URDF = Path(pybullet_data.getDataPath()) / "franka_panda" / "panda.urdf"
FLANGE_LINK = "panda_link8"  # the flange: panda_link7 + 0.107 m along z, no rotation

# IK acceptance thresholds for the tests (the solver's own defaults are 1e-6 m / 1e-5 rad)
POS_TOL = 1e-4  # m
ORI_TOL = 1e-3  # rad


@pytest.fixture(scope="module")
def panda():
    cid = pybullet.connect(pybullet.DIRECT)
    robot = pybullet.loadURDF(str(URDF), useFixedBase=True, physicsClientId=cid)
    names = [pybullet.getJointInfo(robot, j, physicsClientId=cid)[12].decode() for j in range(pybullet.getNumJoints(robot, physicsClientId=cid))]
    yield cid, robot, names.index(FLANGE_LINK)
    pybullet.disconnect(cid)


def _pybullet_flange(panda, q):
    cid, robot, link = panda
    for j in range(7):
        pybullet.resetJointState(robot, j, q[j], physicsClientId=cid)
    state = pybullet.getLinkState(robot, link, computeForwardKinematics=True, physicsClientId=cid)
    T = np.eye(4)
    T[:3, :3] = np.reshape(pybullet.getMatrixFromQuaternion(state[5]), (3, 3))
    T[:3, 3] = state[4]  # URDF link frame, not the inertial frame
    return T


def _rot(axis, angle):
    c, s = math.cos(angle), math.sin(angle)
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _urdf_chain_fk(q):
    """Flange pose composed straight from the URDF joint origins (independent of the DH table)."""
    joints = {j.get("name"): j for j in ET.parse(URDF).getroot().iter("joint")}
    T = np.eye(4)
    for i, name in enumerate([f"panda_joint{k}" for k in range(1, 9)]):
        origin = joints[name].find("origin")
        r, p, y = (float(v) for v in origin.get("rpy").split())
        A = np.eye(4)
        A[:3, :3] = _rot("z", y) @ _rot("y", p) @ _rot("x", r)
        A[:3, 3] = [float(v) for v in origin.get("xyz").split()]
        B = np.eye(4)
        if i < 7:
            B[:3, :3] = _rot("z", q[i])  # every arm joint turns about its local z
        T = T @ A @ B
    return T


def _random_q(n, seed):
    return K.random_configurations(n, np.random.default_rng(seed))


# ------------------------------------------------------------------ forward kinematics
def test_dh_table_and_limits_are_franka_documented_values():
    np.testing.assert_allclose(K.DH_MODIFIED[:, 0], [0, 0, 0, 0.0825, -0.0825, 0, 0.088])
    np.testing.assert_allclose(K.DH_MODIFIED[:, 1], [0.333, 0, 0.316, 0, 0.384, 0, 0])
    np.testing.assert_allclose(K.DH_MODIFIED[:, 2] / (math.pi / 2), [0, -1, 1, 1, -1, 1, 1])
    assert K.FLANGE_OFFSET == 0.107
    np.testing.assert_allclose(K.Q_MAX[[0, 1, 3, 5]], [2.8973, 1.7628, -0.0698, 3.7525])
    np.testing.assert_allclose(K.Q_MIN[[0, 1, 3, 5]], [-2.8973, -1.7628, -3.0718, -0.0175])
    # Franka's limits lie inside the URDF's, so every in-limit configuration is valid in PyBullet
    for j, joint in enumerate(ET.parse(URDF).getroot().iter("joint")):
        if j < 7:
            limit = joint.find("limit")
            assert float(limit.get("lower")) <= K.Q_MIN[j] < K.Q_MAX[j] <= float(limit.get("upper"))


def test_fk_matches_pybullet_link_frames(panda):
    Q = _random_q(100, 0)
    T = K.forward_kinematics(Q)
    for q, T_ours in zip(Q, T):
        T_pb = _pybullet_flange(panda, q)
        # PyBullet's reported link frames carry ~1e-7 of their own rounding
        assert np.linalg.norm(T_ours[:3, 3] - T_pb[:3, 3]) < 1e-6
        assert K.orientation_error(T_ours, T_pb) < 1e-5


def test_fk_equals_urdf_chain_to_machine_precision():
    for q in _random_q(20, 1):
        np.testing.assert_allclose(K.forward_kinematics(q), _urdf_chain_fk(q), atol=1e-10)


def test_fk_shapes_and_batch_equals_single():
    Q = _random_q(5, 2)
    T = K.forward_kinematics(Q)
    assert T.shape == (5, 4, 4)
    assert K.forward_kinematics(Q[0]).shape == (4, 4)
    for q, Tq in zip(Q, T):
        np.testing.assert_allclose(K.forward_kinematics(q), Tq, atol=1e-14)
    np.testing.assert_allclose(T[:, 3], np.tile([0, 0, 0, 1.0], (5, 1)))
    frames = K.joint_frames(Q[0])
    assert frames.shape == (8, 4, 4)
    np.testing.assert_allclose(frames[-1], T[0])


def test_pose_vector_follows_eq_4_4_and_pybullet_euler_convention():
    Q = _random_q(50, 3)
    T = K.forward_kinematics(Q)
    p = K.pose_vector(T)
    np.testing.assert_allclose(K.pose_matrix(p), T, atol=1e-12)
    for Tk, pk in zip(T, p):
        R = Tk[:3, :3]
        assert pk[3] == pytest.approx(math.atan2(R[2, 1], R[2, 2]))
        assert pk[4] == pytest.approx(math.atan2(-R[2, 0], math.hypot(R[2, 1], R[2, 2])))
        assert pk[5] == pytest.approx(math.atan2(R[1, 0], R[0, 0]))
        # R = Rz(yaw) Ry(pitch) Rx(roll), which is PyBullet's getQuaternionFromEuler convention
        R_pb = np.reshape(pybullet.getMatrixFromQuaternion(pybullet.getQuaternionFromEuler(pk[3:])), (3, 3))
        np.testing.assert_allclose(R_pb, R, atol=1e-7)


# ------------------------------------------------------------------ Jacobians
def test_pose_jacobian_matches_finite_differences():
    h = 1e-6
    rng = np.random.default_rng(4)
    checked = 0
    while checked < 20:
        q = K.random_configurations(1, rng)[0]
        p = K.pose_vector(K.forward_kinematics(q))
        if abs(abs(p[4]) - math.pi / 2) < 0.2 or np.any(np.abs(np.abs(p[3:]) - math.pi) < 0.01):
            continue  # stay clear of gimbal lock and of the +-pi seam of the angles
        steps = h * np.eye(7)
        dp = K.pose_vector(K.forward_kinematics(q + steps)) - K.pose_vector(K.forward_kinematics(q - steps))
        J_fd = (dp / (2 * h)).T
        np.testing.assert_allclose(K.pose_jacobian(q), J_fd, atol=1e-6)
        checked += 1


def test_geometric_jacobian_matches_finite_differences():
    h = 1e-6
    for q in _random_q(20, 5):
        J = K.geometric_jacobian(q)
        T0 = K.forward_kinematics(q)
        for j in range(7):
            Tp = K.forward_kinematics(q + h * np.eye(7)[j])
            Tm = K.forward_kinematics(q - h * np.eye(7)[j])
            np.testing.assert_allclose(J[:3, j], (Tp[:3, 3] - Tm[:3, 3]) / (2 * h), atol=1e-7)
            W = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ T0[:3, :3].T  # = [omega]_x
            np.testing.assert_allclose(J[3:, j], [W[2, 1], W[0, 2], W[1, 0]], atol=1e-7)


# ------------------------------------------------------------------ inverse kinematics
def _reachable_targets(n, seed):
    Q = _random_q(n, seed)
    return Q, K.forward_kinematics(Q)


def _assert_solutions(res, targets, min_rate):
    T_reached = K.forward_kinematics(res.q)
    pos = K.position_error(T_reached, targets)
    ori = K.orientation_error(T_reached, targets)
    ok = (pos <= POS_TOL) & (ori <= ORI_TOL)
    assert ok.mean() >= min_rate, f"reached {ok.mean():.3f} of the targets"
    np.testing.assert_array_equal(ok | ~res.success, True)  # reported success is real success
    assert np.all(res.q >= K.Q_MIN) and np.all(res.q <= K.Q_MAX)


@pytest.mark.parametrize("residual", ["euler", "rotation"])
def test_ik_reaches_reachable_targets_from_random_starts(residual):
    _, targets = _reachable_targets(400, 6)
    q0 = _random_q(400, 7)
    res = K.solve_ik_batch(targets, q0, seeding="random", residual=residual, seed=0)
    _assert_solutions(res, targets, 0.99)


def test_ik_default_options_reach_targets_to_default_tolerance():
    _, targets = _reachable_targets(300, 8)
    res = K.solve_ik_batch(targets, seed=1)
    _assert_solutions(res, targets, 0.99)
    assert np.all(res.position_error[res.success] <= 1e-6)
    assert np.all(res.orientation_error[res.success] <= 1e-5)


@pytest.mark.parametrize("method", ["lm", "levenberg", "gauss-newton"])
def test_ik_methods_are_selectable(method):
    _, targets = _reachable_targets(60, 9)
    res = K.solve_ik_batch(targets, method=method, seed=2)
    assert res.method == method
    _assert_solutions(res, targets, 0.95)


def test_methods_take_different_steps():
    _, targets = _reachable_targets(1, 10)
    q0 = K.Q_NEUTRAL
    first = {}
    for method, damping in (("lm", 0.5), ("levenberg", 0.5), ("gauss-newton", None)):
        its = K.ik_iterates(targets[0], q0, method=method, damping=damping, adaptive=False)
        next(its)
        first[method] = next(its).q
    assert not np.allclose(first["lm"], first["levenberg"])
    assert not np.allclose(first["lm"], first["gauss-newton"])


def test_fixed_damping_is_available():
    _, targets = _reachable_targets(40, 11)
    res = K.solve_ik_batch(targets, adaptive=False, damping=1e-3, seed=3)
    _assert_solutions(res, targets, 0.9)


def test_solve_ik_single_target_contract():
    q_true, targets = _reachable_targets(1, 12)
    res_T = K.solve_ik(targets[0], seed=4)
    res_p = K.solve_ik(K.pose_vector(targets[0]), seed=4)
    for res in (res_T, res_p):
        assert isinstance(res, K.IKResult)
        assert res.success and res.q.shape == (7,)
        assert res.position_error <= 1e-6 and res.orientation_error <= 1e-5
        assert res.iterations >= 1 and res.error >= 0
        np.testing.assert_allclose(K.forward_kinematics(res.q), targets[0], atol=1e-5)
    np.testing.assert_allclose(res_T.q, res_p.q, atol=1e-6)
    # a start that already solves the problem is returned unchanged
    res0 = K.solve_ik(targets[0], q_true[0])
    assert res0.success and res0.iterations == 0
    np.testing.assert_array_equal(res0.q, q_true[0])


def test_same_seed_same_solution():
    _, targets = _reachable_targets(20, 13)
    a = K.solve_ik_batch(targets, seeding="random", seed=5)
    b = K.solve_ik_batch(targets, seeding="random", seed=5)
    np.testing.assert_array_equal(a.q, b.q)


def test_nearest_seeds_are_the_nearest_table_poses_by_brute_force():
    from envs.panda import ik

    q_tab = np.random.default_rng(20250).uniform(K.Q_MIN, K.Q_MAX, size=(ik.SEED_TABLE_SIZE, 7))
    T_tab = K.forward_kinematics(q_tab)
    _, targets = _reachable_targets(5, 21)
    seeds = ik.nearest_seeds(targets, 7)
    assert seeds.shape == (5, 7, 7)
    for target, found in zip(targets, seeds):
        # the distance the search stands for, computed here without the k-d tree
        dist = np.sqrt(
            np.sum((T_tab[:, :3, 3] - target[:3, 3]) ** 2, axis=1)
            + np.sum((T_tab[:, :3, :3] - target[:3, :3]) ** 2, axis=(1, 2)) * (0.2**2 / 2)
        )
        np.testing.assert_array_equal(found, q_tab[np.argsort(dist, kind="stable")[:7]])
    # more starts than the table holds go round it again
    assert ik.nearest_seeds(targets[:1], ik.SEED_TABLE_SIZE + 3).shape == (1, ik.SEED_TABLE_SIZE + 3, 7)


def test_a_solve_that_converges_from_its_first_starts_draws_no_random_number():
    _, targets = _reachable_targets(1, 22)
    gen = np.random.default_rng(3)
    before = gen.bit_generator.state
    res = K.solve_ik(targets[0], rng=gen)
    assert res.success and res.restarts == 0
    assert gen.bit_generator.state == before
    # a solve that does restart draws from the generator it was given
    target = np.eye(4)
    target[:3, 3] = [2.0, 0.0, 0.5]
    K.solve_ik(target, restarts=1, rng=gen)
    assert gen.bit_generator.state != before
    with pytest.raises(ValueError, match="seed must be an integer"):
        K.solve_ik(targets[0], seed="7")  # checked before any solving, as before


def test_start_outside_limits_is_projected():
    _, targets = _reachable_targets(1, 14)
    res = K.solve_ik(targets[0], K.Q_MAX + 0.5, seed=6)
    assert res.success
    assert np.all(res.q >= K.Q_MIN) and np.all(res.q <= K.Q_MAX)


def test_unreachable_target_fails_cleanly():
    target = np.eye(4)
    target[:3, 3] = [2.0, 0.0, 0.5]  # beyond the ~0.86 m reach of the arm
    res = K.solve_ik(target, restarts=2, seed=7)
    assert not res.success
    assert res.position_error > 0.5
    assert np.all(res.q >= K.Q_MIN) and np.all(res.q <= K.Q_MAX)


def test_ik_iterates_drive_monotonically_to_the_target():
    q_true, targets = _reachable_targets(1, 15)
    q0 = q_true[0] + 0.2  # a nearby start, as in one move of Algorithm 4.1
    q0 = np.clip(q0, K.Q_MIN, K.Q_MAX)
    steps = list(K.ik_iterates(targets[0], q0))
    assert steps[0].iteration == 0
    np.testing.assert_allclose(steps[0].q, q0)
    errors = [s.error for s in steps]
    assert all(b < a for a, b in zip(errors, errors[1:]))  # Marquardt's rule takes only improving steps
    assert steps[-1].converged and steps[-1].position_error <= 1e-6
    for s in steps:
        assert np.all(s.q >= K.Q_MIN) and np.all(s.q <= K.Q_MAX)
        np.testing.assert_allclose(s.pose, K.forward_kinematics(s.q))


# ------------------------------------------------------------------ bad inputs
GOOD_T = K.forward_kinematics(K.Q_NEUTRAL)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: K.forward_kinematics(np.zeros(6)), r"shape \(7,\) or \(N, 7\)"),
        (lambda: K.forward_kinematics(np.zeros((2, 3, 7))), r"shape \(7,\) or \(N, 7\)"),
        (lambda: K.forward_kinematics(np.full(7, np.nan)), "finite"),
        (lambda: K.solve_ik(np.zeros(5)), "4x4 pose or a 6-vector"),
        (lambda: K.solve_ik(np.zeros((3, 4))), "4x4 pose or a 6-vector"),
        (lambda: K.solve_ik(np.full(6, np.inf)), "finite"),
        (lambda: K.solve_ik(np.diag([2.0, 1, 1, 1])), "orthonormal"),
        (lambda: K.solve_ik(np.diag([1.0, 1, -1, 1])), "determinant"),
        (lambda: K.solve_ik(GOOD_T + np.eye(4)[3] * 0.5), r"last row"),
        (lambda: K.solve_ik(GOOD_T, method="newton"), "accepted: lm, levenberg, gauss-newton"),
        (lambda: K.solve_ik(GOOD_T, damping=-1.0), "damping"),
        (lambda: K.solve_ik(GOOD_T, damping=float("nan")), "damping"),
        (lambda: K.solve_ik(GOOD_T, method="gauss-newton", damping=0.1), "gauss-newton has no damping"),
        (lambda: K.solve_ik(GOOD_T, tolerance=0), "tolerance"),
        (lambda: K.solve_ik(GOOD_T, max_iterations=0), "max_iterations"),
        (lambda: K.solve_ik(GOOD_T, restarts=-1), "restarts"),
        (lambda: K.solve_ik(GOOD_T, starts=0), "starts"),
        (lambda: K.solve_ik(GOOD_T, residual="quaternion"), "accepted: euler, rotation"),
        (lambda: K.solve_ik(GOOD_T, seeding="grid"), "accepted: nearest, random"),
        (lambda: K.solve_ik(GOOD_T, rng="x"), "rng"),
        (lambda: K.solve_ik(GOOD_T, q0=np.zeros(6)), "q0"),
        (lambda: K.solve_ik(GOOD_T, q0=np.full(7, np.nan)), "finite"),
        (lambda: K.solve_ik(GOOD_T, tol=1e-3), "unknown IK option"),
        (lambda: K.solve_ik_batch(np.stack([GOOD_T] * 3), q0=np.zeros((2, 7))), r"\(3, 7\)"),
        (lambda: next(K.ik_iterates(GOOD_T, np.zeros(8))), "q0"),
    ],
)
def test_bad_inputs_raise_value_error(call, match):
    with pytest.raises(ValueError, match=match):
        call()
