"""Tests of the LP master problem (6.5)/(6.6) and the active-set rule (6.9)."""

import math

import numpy as np
import pytest
import scipy.optimize
import scipy.sparse as sp

from agents.ensembles.master import (
    MasterProblem,
    MasterSolution,
    active_set,
    solve_master,
)


def _instance(m, n, seed, kind="tanh"):
    """Learner outputs correlated with the labels, like trained base learners."""
    rng = np.random.default_rng(seed)
    y = rng.choice([-1.0, 1.0], size=m)
    H = np.tanh(rng.normal(size=(m, n)) + 0.6 * y[:, None])
    if kind == "sign":  # saturated outputs: many ties among the margins
        H = np.sign(H)
    return H, y


# Independent formulations for scipy's linprog, written from the thesis's equations.


def _linprog_primal(H, y, nu):
    return _linprog_primal_solution(H, y, nu, method="highs")[0]


def _linprog_primal_solution(H, y, nu, method="highs-ds"):
    """(6.5) with x = [alpha (n), xi (m), rho]: min -rho + lam sum xi; returns (value, u).

    Dual simplex by default (a vertex), so u -- the multipliers of the margin rows -- is
    comparable with another simplex answer where the optimum is unique.
    """
    m, n = H.shape
    lam = 1.0 / (nu * m)
    c = np.concatenate([np.zeros(n), np.full(m, lam), [-1.0]])
    # rho - y_j sum_i alpha_i H_ji - xi_j <= 0
    A_ub = sp.hstack(
        [sp.csr_matrix(-(y[:, None] * H)), -sp.identity(m), sp.csr_matrix(np.ones((m, 1)))]
    ).tocsr()
    A_eq = sp.csr_matrix(np.concatenate([np.ones(n), np.zeros(m), [0.0]])[None, :])
    bounds = [(0, None)] * (n + m) + [(None, None)]
    res = scipy.optimize.linprog(
        c, A_ub=A_ub, b_ub=np.zeros(m), A_eq=A_eq, b_eq=[1.0], bounds=bounds, method=method
    )
    assert res.status == 0, res.message
    return -res.fun, -res.ineqlin.marginals


def _linprog_dual(H, y, nu):
    """(6.6) with x = [u (m), beta]: min beta."""
    m, n = H.shape
    lam = 1.0 / (nu * m)
    c = np.concatenate([np.zeros(m), [1.0]])
    A_ub = np.hstack([(y[:, None] * H).T, -np.ones((n, 1))])  # sum_j u_j y_j h_i(x_j) - beta <= 0
    A_eq = np.concatenate([np.ones(m), [0.0]])[None, :]
    bounds = [(0, lam)] * m + [(None, None)]
    res = scipy.optimize.linprog(
        c, A_ub=A_ub, b_ub=np.zeros(n), A_eq=A_eq, b_eq=[1.0], bounds=bounds, method="highs"
    )
    assert res.status == 0, res.message
    return res.fun


@pytest.fixture(scope="module")
def medium():
    H, y = _instance(1500, 12, seed=3)
    nu = 0.2
    return H, y, nu, _linprog_primal(H, y, nu), _linprog_dual(H, y, nu)


def test_linprog_references_agree(medium):
    _, _, _, primal, dual = medium
    assert primal == pytest.approx(dual, abs=1e-9)  # strong duality of the reference itself


@pytest.mark.parametrize("working_set", [True, False])
def test_highspy_backend_matches_linprog_and_cvxpy(medium, working_set):
    H, y, nu, primal, _ = medium
    direct = solve_master(H, y, nu, working_set=working_set)
    assert direct.backend == "highspy"  # the default for HiGHS on (6.6)
    modelled = solve_master(H, y, nu, backend="cvxpy", working_set=working_set)
    assert modelled.objective == pytest.approx(primal, abs=1e-7)
    assert direct.objective == pytest.approx(primal, abs=1e-7)
    assert direct.duality_gap < 1e-9
    np.testing.assert_array_equal(active_set(direct), active_set(modelled))
    with pytest.raises(ValueError, match="backend='highspy' solves \\(6.6\\) with HiGHS only"):
        solve_master(H, y, nu, "clarabel", backend="highspy")


@pytest.mark.parametrize(
    "solver,formulation,working_set,backend,tol",
    [
        ("highs", "dual", True, "auto", 1e-7),
        ("highs", "dual", False, "auto", 1e-7),
        ("highs", "dual", True, "cvxpy", 1e-7),
        ("highs", "dual", False, "cvxpy", 1e-7),
        ("highs", "primal", True, "auto", 1e-7),
        ("clarabel", "dual", True, "auto", 1e-6),
        ("clarabel", "primal", True, "auto", 1e-6),
        ("clarabel", "primal", False, "auto", 1e-6),
    ],
)
def test_optimum_matches_independent_linprog(medium, solver, formulation, working_set, backend, tol):
    H, y, nu, primal, dual = medium
    res = solve_master(H, y, nu, solver, formulation=formulation, working_set=working_set,
                       backend=backend)
    assert isinstance(res, MasterSolution)
    assert res.objective == pytest.approx(primal, abs=tol)
    assert res.objective == pytest.approx(dual, abs=tol)
    # (alpha, rho) is optimal for (6.5) and u for (6.6), not just the reported value
    assert res.primal_objective == pytest.approx(primal, abs=tol)
    assert res.dual_objective == pytest.approx(dual, abs=tol)
    assert res.duality_gap < 10 * tol


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("nu", [0.05, 0.3, 1.0])
def test_small_random_instances_match_linprog(seed, nu):
    H, y = _instance(300, 6, seed, kind="sign" if seed == 2 else "tanh")
    ref = _linprog_primal(H, y, nu)
    res = solve_master(H, y, nu)
    assert res.objective == pytest.approx(ref, abs=1e-7)
    assert res.primal_objective == pytest.approx(ref, abs=1e-7)
    assert res.dual_objective == pytest.approx(ref, abs=1e-7)


def test_solution_is_feasible_and_consistent(medium):
    H, y, nu, _, _ = medium
    res = solve_master(H, y, nu)
    m, n = H.shape
    assert res.lam == pytest.approx(1.0 / (nu * m))
    assert res.alpha.shape == (n,) and res.u.shape == (m,)
    assert np.all(res.alpha >= 0) and res.alpha.sum() == pytest.approx(1.0, abs=1e-12)
    assert np.all(res.u >= -1e-12) and np.all(res.u <= res.lam * (1 + 1e-9))
    assert res.u.sum() == pytest.approx(1.0, abs=1e-9)
    assert res.beta == pytest.approx(res.objective, abs=1e-9)
    np.testing.assert_allclose(res.margins, y * (H @ res.alpha))
    np.testing.assert_allclose(res.edges, (res.u * y) @ H)
    # complementary slackness: points strictly below the margin carry full weight lam,
    # points strictly above carry none
    below = res.margins < res.rho - 1e-9
    above = res.margins > res.rho + 1e-9
    np.testing.assert_allclose(res.u[below], res.lam, rtol=1e-9)
    assert np.all(res.u[above] == 0.0)
    assert res.solver == "highs" and res.status == "optimal" and res.solve_time > 0
    assert res.backend == "highspy" and res.formulation == "dual"


def test_highs_duals_are_sparse_vertex(medium):
    """Section 6.2.3: u is 0 or lam apart from at most n_learners + 1 entries; |R| ~ nu |T|."""
    H, y, nu, _, _ = medium
    m, n = H.shape
    res = solve_master(H, y, nu, "highs")
    positive = np.count_nonzero(res.u > 0)
    assert math.ceil(nu * m) <= positive <= math.ceil(nu * m) + n + 1
    at_bound = np.isclose(res.u, 0.0, atol=1e-15) | np.isclose(res.u, res.lam, rtol=1e-12)
    assert np.count_nonzero(~at_bound) <= n + 1
    np.testing.assert_array_equal(active_set(res, tol=0.0), np.flatnonzero(res.u > 0))


def test_clarabel_duals_dense_but_threshold_active_set_agrees(medium):
    H, y, nu, _, _ = medium
    m, n = H.shape
    # (6.5) on the full set: u are Clarabel's own multipliers of every margin row
    ipm = solve_master(H, y, nu, "clarabel", formulation="primal", working_set=False)
    simplex = solve_master(H, y, nu, "highs")
    # u_j > 0 would call (almost) every point active under the interior-point solver
    assert np.count_nonzero(ipm.u > 0) > 0.9 * m
    assert np.count_nonzero(simplex.u > 0) < 1.2 * nu * m + n + 1
    r_ipm, r_simplex = active_set(ipm), active_set(simplex)
    assert abs(r_ipm.size - nu * m) <= n + 1
    # the sets can only differ on points with margin (numerically) equal to rho
    assert np.setxor1d(r_ipm, r_simplex).size <= n + 1
    assert np.intersect1d(r_ipm, r_simplex).size >= 0.98 * r_simplex.size


def test_ties_keep_objective_and_bound_active_set():
    """Saturated (+-1) learners tie many margins; both solvers still agree on the optimum."""
    H, y = _instance(1000, 8, seed=5, kind="sign")
    nu = 0.2
    simplex = solve_master(H, y, nu, "highs")
    ipm = solve_master(H, y, nu, "clarabel")
    assert ipm.objective == pytest.approx(simplex.objective, abs=1e-6)
    r_s, r_i = active_set(simplex), active_set(ipm)
    # every point strictly below the margin is active for both; tied points may differ
    below = np.flatnonzero(simplex.margins < simplex.rho - 1e-9)
    assert np.isin(below, r_s).all() and np.isin(below, r_i).all()
    assert r_s.size >= math.ceil(nu * 1000)


def test_nu_one_gives_uniform_u():
    H, y = _instance(200, 5, seed=7)
    res = solve_master(H, y, 1.0)
    np.testing.assert_allclose(res.u, 1.0 / 200, rtol=1e-9)
    # with u uniform the objective is the mean margin of the best single learner
    assert res.objective == pytest.approx(np.max((y[:, None] * H).mean(axis=0)), abs=1e-9)


def test_warm_start_alpha0_gives_same_optimum(medium):
    H, y, nu, primal, _ = medium
    first = solve_master(H[:, :-1], y, nu)
    warm = solve_master(H, y, nu, alpha0=np.append(first.alpha, 0.0))
    assert warm.objective == pytest.approx(primal, abs=1e-7)
    with pytest.raises(ValueError, match="alpha0"):
        solve_master(H, y, nu, alpha0=first.alpha)


@pytest.mark.parametrize("solver,tol", [("highs", 1e-9), ("clarabel", 1e-6)])
def test_working_set_exact_from_a_bad_start(solver, tol):
    """A misleading alpha0 ranks the wrong points first; the violator rounds must repair it."""
    H, y = _instance(1500, 12, seed=1)
    H[:, 0] = -H[:, 0]  # anti-correlated learner
    alpha0 = np.zeros(12)
    alpha0[0] = 1.0
    ref = _linprog_primal(H, y, 0.2)
    res = solve_master(H, y, 0.2, solver, alpha0=alpha0, working_set_factor=1.0)
    assert res.n_rounds > 1 and res.working_set_size < 1500
    assert res.objective == pytest.approx(ref, abs=tol)
    assert res.duality_gap < 10 * tol


def test_single_learner():
    H, y = _instance(100, 1, seed=1)
    res = solve_master(H, y, 0.3)
    assert res.alpha.tolist() == [1.0]
    assert res.objective == pytest.approx(_linprog_primal(H, y, 0.3), abs=1e-9)


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(nu=0.0), r"nu must lie in \(0, 1\].*nu=0.0"),
        (dict(nu=1.5), r"nu must lie in \(0, 1\].*nu=1.5"),
        (dict(nu=float("nan")), r"nu must lie in \(0, 1\]"),
        (dict(nu="a"), r"nu must be a number"),
        (dict(y=np.array([1, 0, 1, -1])), r"labels y must be -1 or \+1; got other values \[0.0\]"),
        (dict(y=np.ones(3)), r"one label per row of H \(4\)"),
        (dict(H=np.full((4, 2), 1.5)), r"must lie in \[-1, 1\]; got values in \[1.5, 1.5\]"),
        (dict(H=np.array([[0.1, np.nan]] * 4)), r"H must be finite; H\[0, 1\] = nan"),
        (dict(H=np.zeros(4)), r"2-D array of shape \(n_points, n_learners\); got shape \(4,\)"),
        (dict(H=np.zeros((4, 0))), r"at least one point and one learner"),
        (dict(solver="gurobi"), r"solver must be one of \['clarabel', 'highs'\]; got 'gurobi'"),
        (dict(formulation="both"), r"formulation must be one of"),
        (dict(backend="scipy"), r"backend must be 'auto', 'cvxpy' or 'highspy'; got 'scipy'"),
    ],
)
def test_bad_inputs_raise(kwargs, match):
    args = dict(H=np.zeros((4, 2)), y=np.array([1, -1, 1, -1]), nu=0.5)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        solve_master(**args)


def test_active_set_rejects_bad_tol(medium):
    H, y, nu, _, _ = medium
    res = solve_master(H[:200], y[:200], nu)
    for bad in (-0.1, 1.0):
        with pytest.raises(ValueError, match="tol must lie in"):
            active_set(res, tol=bad)


# ------------------------------------------------------------------ MasterProblem (warm start)


def _column_by_column(H, y, nu, **kwargs):
    """MasterProblem fed one learner at a time, as DDA does; yields (k, solution)."""
    master = MasterProblem(y, nu, **kwargs)
    for k in range(1, H.shape[1] + 1):
        master.add_column(H[:, k - 1])
        yield k, master.solve()


@pytest.mark.parametrize("working_set", [True, False])
def test_master_problem_equals_cold_solve_and_linprog(working_set):
    """Every warm re-solve: the cold solve's optimum (1e-9) and active set, and linprog's."""
    H, y = _instance(1500, 12, seed=3)
    nu = 0.2
    for k, warm in _column_by_column(H, y, nu, working_set=working_set):
        assert warm.warm_start == (k > 1)
        cold = solve_master(H[:, :k], y, nu)
        assert warm.objective == pytest.approx(cold.objective, abs=1e-9)
        np.testing.assert_array_equal(active_set(warm), active_set(cold))
        np.testing.assert_allclose(warm.alpha, cold.alpha, atol=1e-9)
        np.testing.assert_allclose(warm.u, cold.u, atol=1e-9 * warm.lam)
        if k % 3 and k > 1:
            continue
        # a second solver on the other formulation: scipy's linprog on (6.5)
        reference, u_reference = _linprog_primal_solution(H[:, :k], y, nu)
        assert warm.objective == pytest.approx(reference, abs=1e-9)
        # a vertex short of the optimum within HiGHS's tolerances would show as a gap
        assert warm.duality_gap < 1e-11
        np.testing.assert_array_equal(active_set(warm), np.flatnonzero(u_reference > 1e-3 * warm.lam))
    assert warm.working_set_size < (1500 if working_set else 1501)
    ipm = solve_master(H, y, nu, "clarabel")
    assert warm.objective == pytest.approx(ipm.objective, abs=1e-6)


def test_master_problem_restarts_from_its_basis():
    H, y = _instance(1500, 12, seed=3)
    warm_pivots = fresh_pivots = 0
    master = MasterProblem(y, 0.2)
    for k in range(1, 13):
        master.add_column(H[:, k - 1])
        warm = master.solve()
        fresh = MasterProblem(y, 0.2)
        for i in range(k):
            fresh.add_column(H[:, i])
        cold = fresh.solve()
        assert not cold.warm_start and cold.objective == pytest.approx(warm.objective, abs=1e-12)
        warm_pivots += warm.simplex_iterations
        fresh_pivots += cold.simplex_iterations
    assert warm_pivots < 0.9 * fresh_pivots
    # nothing changed: the previous basis is optimal as it stands
    again = master.solve()
    assert again.warm_start and again.simplex_iterations == 0
    np.testing.assert_allclose(again.u, warm.u, rtol=0, atol=1e-15)  # refactorised: round-off only
    np.testing.assert_array_equal(master.duals(), again.u)


def test_master_problem_working_set_repairs_a_bad_start():
    """An anti-correlated first learner ranks the wrong points; violators must be added."""
    H, y = _instance(1500, 12, seed=1)
    H[:, 0] = -H[:, 0]
    sizes, rounds = [], []
    for k, warm in _column_by_column(H, y, 0.2, working_set_factor=1.0):
        sizes.append(warm.working_set_size)
        rounds.append(warm.n_rounds)
        cold = solve_master(H[:, :k], y, 0.2, working_set=False)
        assert warm.objective == pytest.approx(cold.objective, abs=1e-9)
        np.testing.assert_array_equal(active_set(warm), active_set(cold))
    assert warm.objective == pytest.approx(_linprog_primal(H, y, 0.2), abs=1e-9)
    assert max(rounds) > 1 and max(sizes) < 1500


def test_master_problem_degenerate_ties_same_optimum():
    """Saturated learners tie margins at rho: the vertex may differ from the cold one, the
    optimum may not, and the active sets differ on tied points only."""
    H, y = _instance(2000, 10, seed=5, kind="sign")
    nu = 0.2
    for k, warm in _column_by_column(H, y, nu):
        cold = solve_master(H[:, :k], y, nu)
        assert warm.objective == pytest.approx(cold.objective, abs=1e-9)
        assert warm.duality_gap < 1e-9
        assert warm.u.sum() == pytest.approx(1.0, abs=1e-12)
        assert np.all(warm.u >= -1e-12) and np.all(warm.u <= warm.lam * (1 + 1e-9))
        below = warm.margins < warm.rho - 1e-9
        above = warm.margins > warm.rho + 1e-9
        np.testing.assert_allclose(warm.u[below], warm.lam, rtol=1e-9)
        assert np.all(warm.u[above] == 0.0)
        tied = np.flatnonzero(~below & ~above)
        assert np.isin(np.setxor1d(active_set(warm), active_set(cold)), tied).all()


def test_master_problem_is_deterministic():
    H, y = _instance(800, 6, seed=2)
    first = [s for _, s in _column_by_column(H, y, 0.3)]
    second = [s for _, s in _column_by_column(H, y, 0.3)]
    for a, b in zip(first, second):
        np.testing.assert_array_equal(a.u, b.u)
        np.testing.assert_array_equal(a.alpha, b.alpha)
        assert a.objective == b.objective and a.simplex_iterations == b.simplex_iterations


def test_master_problem_recovers_from_a_failed_hot_start(monkeypatch):
    import agents.ensembles.master.warm as master_module

    H, y = _instance(600, 5, seed=4)
    master = MasterProblem(y, 0.2)
    for i in range(4):
        master.add_column(H[:, i])
    master.solve()
    master.add_column(H[:, 4])
    real = master_module.highs_optimal
    calls = []

    def fail_once(h):
        calls.append(1)
        return "Unknown" if len(calls) == 1 else real(h)

    monkeypatch.setattr(master_module, "highs_optimal", fail_once)
    warm = master.solve()
    assert len(calls) >= 2  # the hot start was reported failed, then solved again
    assert warm.objective == pytest.approx(_linprog_primal(H, y, 0.2), abs=1e-9)
    np.testing.assert_array_equal(active_set(warm), active_set(solve_master(H, y, 0.2)))
    monkeypatch.setattr(master_module, "highs_optimal", lambda h: "Infeasible")
    master.add_column(H[:, 0])
    with pytest.raises(master_module.MasterSolveError, match="status 'Infeasible'.*warm start=True"):
        master.solve()


def test_master_problem_bad_inputs():
    y = np.array([1, -1, 1, -1])
    master = MasterProblem(y, 0.5)
    with pytest.raises(ValueError, match="needs at least one learner column"):
        master.solve()
    with pytest.raises(ValueError, match="needs a solve"):
        master.duals()
    with pytest.raises(ValueError, match=r"one output per training point, shape \(4,\); got shape \(3,\)"):
        master.add_column(np.zeros(3))
    with pytest.raises(ValueError, match=r"h must be finite; h\[2\] = nan"):
        master.add_column(np.array([0.1, 0.2, np.nan, 0.0]))
    with pytest.raises(ValueError, match=r"must lie in \[-1, 1\]; got values in \[0, 2\]"):
        master.add_column(np.array([0.0, 2.0, 1.0, 0.0]))
    assert master.n_learners == 0  # rejected columns leave nothing behind
    with pytest.raises(ValueError, match=r"nu must lie in \(0, 1\]"):
        MasterProblem(y, 0.0)
    with pytest.raises(ValueError, match=r"labels y must be -1 or \+1; got other values \[0.0\]"):
        MasterProblem(np.array([1, 0, -1]), 0.5)
    with pytest.raises(ValueError, match="working_set_factor must be >= 1"):
        MasterProblem(y, 0.5, working_set_factor=0.5)
