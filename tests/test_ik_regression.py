"""Where the IK solvers end, compared with the solver as it was before it was split and sped up.

``tests/data/ik_end_poses.json`` holds, for fixed random cases, the end configuration of 40 moves
of the RL-IK env (``ik_iterates`` with the env's options, from a start to a target some way off) and
of 30 multi-start ``solve_ik`` solves. The moves are as computed by the code of commit 4d10d77; the
solves were regenerated once, when the multi-start seeds changed on purpose (a larger seed table, and
``q0`` no longer replacing the nearest seed), which changes where a solve ends. The rewrites since
(fewer array operations per iteration, the same arithmetic) are meant to leave every iterate as it
was: on the machine that made the file they agree to the last bit. The tolerances allow for another
platform's last-bit rounding. The arm is redundant, so a tiny early change slides the solution along
its self-motion, at the same pose: on an AMD EPYC whose OpenBLAS picks other kernels than the
reference machine's, env moves of up to 151 iterates end up to 4.8e-5 rad from where they did
(perturbing the pose Jacobian by 1e-16 relative had suggested 2e-8), at poses within 5e-8 m and
1e-7 of the reference's; multi-start solves within 1e-4 rad. So a move is checked by its iterate
count, whether it converged and its end pose, tightly, and by its end configuration within the
1e-3 rad that issue 13 allows a faster move. A change of the algorithm (another step, another
start, another branch of the solution) fails.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from envs.panda import kinematics as K

REFERENCE = json.loads((Path(__file__).parent / "data" / "ik_end_poses.json").read_text())


@pytest.mark.parametrize("case", range(len(REFERENCE["moves"])))
def test_env_move_ends_where_it_ended_before(case):
    ref = REFERENCE["moves"][case]
    iterates = list(K.ik_iterates(np.array(ref["target"]), np.array(ref["q0"]), **REFERENCE["env_ik_options"]))
    assert len(iterates) == ref["n_iterates"]
    assert iterates[-1].converged == ref["converged"]
    end, before = K.forward_kinematics(iterates[-1].q), K.forward_kinematics(np.array(ref["end_q"]))
    np.testing.assert_allclose(end[:3, 3], before[:3, 3], rtol=0, atol=1e-6)  # metres
    np.testing.assert_allclose(end[:3, :3], before[:3, :3], rtol=0, atol=1e-6)
    np.testing.assert_allclose(iterates[-1].q, ref["end_q"], rtol=0, atol=1e-3)  # rad, along the self-motion


@pytest.mark.parametrize("case", range(len(REFERENCE["solves"])))
def test_multi_start_solve_ends_where_it_ended_before(case):
    ref = REFERENCE["solves"][case]
    res = K.solve_ik(np.array(ref["target"]), np.array(ref["q0"]), seed=ref["seed"])
    assert res.success == ref["success"] and res.iterations == ref["iterations"]
    assert res.position_error <= 1e-6 and res.orientation_error <= 1e-5
    np.testing.assert_allclose(res.q, ref["q"], rtol=0, atol=1e-3)
