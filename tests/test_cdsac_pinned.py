"""C-DSAC's numbers are pinned: the same seed gives bit-identical parameters, optimiser states, logged
values and Ψ samples to the implementation that produced the committed chapter 3 records.

A sweep resumed from a checkpoint continues with whatever code is checked out, so a change to
``CDSAC.train()`` that moves a single bit (a different reduction order, a fused kernel, a compiled
loss) would splice two implementations into one curve. Such changes must be opt-in flags, or come
with their own value of ``CDSAC(implementation=...)``: a model saved without that attribute (every
checkpoint of the committed records) loads as ``"eager"``, the kernels pinned here, and new models
default to ``"onednn"``, which ``test_cdsac_fast`` holds to this step within float32 rounding.

The reference is commit 4d10d77's ``agents/`` (the code of the chapter 3 medium sweep), taken from
the repository's history with ``git archive`` and run in a subprocess beside the checked-out code on
the same machine: a CPU or torch build that rounds differently (another SIMD path in the matrix
products) rounds both alike, so the check holds on any machine (digests pinned on one machine's
CPU stopped matching on another whose 64 x 64 matrix products rounded the same). Without git or that
commit (an export of the tree without history) the test is skipped and says why.
``python -m tests.test_cdsac_pinned [case ...]`` prints the digests of the code on ``sys.path``.
"""

from __future__ import annotations

import hashlib
import inspect
import io
import os
import struct
import subprocess
import sys
import tarfile
from pathlib import Path

import pytest
import torch as th
from stable_baselines3.common.logger import Logger

from agents.cdsac import CDSAC

REFERENCE_COMMIT = "4d10d77"
ROOT = Path(__file__).resolve().parents[1]

#: case -> constructor options
CASES: dict[str, dict] = {
    "closed": {},
    "grid": {"cramer": "grid"},
    "auto_alpha": {"ent_coef": "auto"},
    "sac_mode": {"distributional": False},
}
#: SAC mode's parameters and optimiser states are 4d10d77's; its logged critic loss is SB3's sum of the
#: per-critic mean squared errors since commit "CDSAC.train() as SB3's SAC.train()", which rounds in the
#: last bit unlike 4d10d77's mean over both critics x 2, so its logs are left out of the comparison.
WITHOUT_LOGS = {"sac_mode"}

STEPS = 300
LEARNING_STARTS = 100


class RecordingLogger(Logger):
    """SB3's logger, keeping every recorded (key, value) in order but the wall-clock ones (``time/``)."""

    def __init__(self):
        super().__init__(folder=None, output_formats=[])
        self.records: list[tuple[str, float]] = []

    def record(self, key, value, exclude=None):
        if not key.startswith("time/"):
            self.records.append((key, float(value)))
        super().record(key, value, exclude)


def run_digest(env_id: str = "Pendulum-v1", steps: int = STEPS, learning_starts: int = LEARNING_STARTS, logs: bool = True,
               **options) -> str:
    """Train C-DSAC (thesis networks, batch 256) for ``steps`` steps and hash what it leaves (the logged
    values only with ``logs``)."""
    th.set_num_threads(1)
    if "implementation" in inspect.signature(CDSAC).parameters:  # the reference commit predates the choice
        options = {"implementation": "eager", **options}
    model = CDSAC("MlpPolicy", env_id, learning_starts=learning_starts, seed=0, device="cpu", **options)
    logger = RecordingLogger()
    model.set_logger(logger)
    model.learn(steps)
    digest = hashlib.sha256()
    for name, tensor in model.policy.state_dict().items():
        digest.update(name.encode() + tensor.numpy().tobytes())
    optimizers = [model.actor.optimizer, model.critic.optimizer]
    if model.ent_coef_optimizer is not None:
        optimizers.append(model.ent_coef_optimizer)
    for optimizer in optimizers:
        for state in optimizer.state_dict()["state"].values():
            for key in sorted(state):
                digest.update(key.encode() + state[key].numpy().tobytes())
    for key, value in logger.records if logs else []:
        digest.update(key.encode() + struct.pack("<d", value))
    digest.update(model.psi_samples.tobytes())
    return digest.hexdigest()


def case_digest(case: str) -> str:
    return run_digest(logs=case not in WITHOUT_LOGS, **CASES[case])


@pytest.fixture(scope="module")
def reference_digests(tmp_path_factory) -> dict[str, str]:
    """The digest of every case, computed by the reference commit's ``agents/`` on this machine."""
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", REFERENCE_COMMIT, "agents"], capture_output=True)
    if archive.returncode != 0:
        pytest.skip(f"the reference implementation needs git history with commit {REFERENCE_COMMIT}: "
                    f"{archive.stderr.decode(errors='replace').strip()}")
    tree = tmp_path_factory.mktemp(f"cdsac_{REFERENCE_COMMIT}")
    with tarfile.open(fileobj=io.BytesIO(archive.stdout)) as tar:
        tar.extractall(tree, filter="data")
    # the reference's ``agents`` first on the path, this checkout (for this module) after it; the working
    # directory is the extracted tree, so nothing of the checked-out ``agents`` comes before it
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tree), str(ROOT)])}
    from tests.conftest import slack  # here, not at the top: the reference tree runs this module as a script

    out = subprocess.run([sys.executable, "-m", "tests.test_cdsac_pinned", *CASES], cwd=tree, env=env,
                         capture_output=True, text=True, timeout=slack(600))
    assert out.returncode == 0, out.stderr
    lines = [line.split() for line in out.stdout.splitlines() if line.strip()]
    assert lines[0] == ["agents", str(tree / "agents" / "__init__.py")], lines[0]  # really the reference's code
    return {case: digest for case, digest in lines[1:]}


@pytest.mark.slow
@pytest.mark.parametrize("case", list(CASES))
def test_same_seed_gives_the_reference_parameters_and_logs(case, reference_digests):
    assert case_digest(case) == reference_digests[case]


def test_a_changed_bit_changes_the_digest():
    """The digest sees what it pins: one more step changes it, the logs are part of it."""
    short = dict(steps=LEARNING_STARTS + 3)
    assert run_digest(**short) == run_digest(**short)
    assert run_digest(**short) != run_digest(steps=LEARNING_STARTS + 4)
    assert run_digest(**short) != run_digest(logs=False, **short)


if __name__ == "__main__":
    import agents

    print("agents", agents.__file__)
    for case in sys.argv[1:] or CASES:
        print(case, case_digest(case), flush=True)
    sys.exit(0)
