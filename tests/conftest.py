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


def harness_cmd(*args: str) -> list[str]:
    return [sys.executable, "-m", "harness", *args]
