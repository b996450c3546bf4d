import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# The harness's own test chapter (tests/chapters/tch) is found through AZIZ_CHAPTERS; set it in the
# environment so that worker processes and CLI subprocesses see it too.
os.environ["AZIZ_CHAPTERS"] = str(ROOT / "tests" / "chapters")
os.environ.setdefault("OMP_NUM_THREADS", "1")
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


@pytest.fixture(autouse=True)
def _one_torch_thread():
    import torch

    torch.set_num_threads(1)
    yield


# Subprocess timeouts only guard against a hang. They are written for the 2-core reference machine and
# multiplied by this factor, because machines of the same kind have run this project's jobs at a quarter
# of that speed (chapter 3's Hopper SAC at 15 steps/s against 56); AZIZ_TEST_TIMEOUT_SCALE overrides it.
TIMEOUT_SCALE = float(os.environ.get("AZIZ_TEST_TIMEOUT_SCALE", "4"))


def slack(seconds: float) -> float:
    """A subprocess timeout of ``seconds`` on the reference machine, scaled by :data:`TIMEOUT_SCALE`."""
    return seconds * TIMEOUT_SCALE


def harness_cmd(*args: str) -> list[str]:
    return [sys.executable, "-m", "harness", *args]
