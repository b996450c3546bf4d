"""Figure 3.3: offscreen renders of the five MuJoCo tasks (MuJoCo's OSMesa software renderer).

Rendering runs in a subprocess because MuJoCo picks its GL backend (``MUJOCO_GL=osmesa``) at import.
Each task is shown after ``STEPS`` random actions from a seeded reset, so the bodies are in motion.
Needs Debian's ``libosmesa6`` (``make setup`` installs it when run as root).
"""

from __future__ import annotations

import ctypes.util
import json
import os
import subprocess
import sys
import textwrap

from harness import plotting
from harness.report import Artefact, ReportContext
from reproductions.ch3 import common

STEPS = 20
SIZE = (320, 240)

_RENDER = textwrap.dedent("""
    import json, sys, warnings
    warnings.simplefilter("ignore")
    import numpy as np, gymnasium as gym
    out, envs, steps, w, h = sys.argv[1], json.loads(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
    for env_id, kwargs in envs.items():
        env = gym.make(env_id, render_mode="rgb_array", width=w, height=h, **kwargs)
        env.reset(seed=0)
        env.action_space.seed(0)
        for _ in range(steps):
            env.step(env.action_space.sample())
        np.save(f"{out}/{env_id}.npy", env.render())
        env.close()
""")


def osmesa_available() -> bool:
    return ctypes.util.find_library("OSMesa") is not None


def build(ctx: ReportContext) -> Artefact:
    title = "The five MuJoCo tasks (offscreen renders)"
    if not osmesa_available():
        return Artefact("Fig 3.3", title, "missing",
                        markdown="MuJoCo's OSMesa renderer needs `libOSMesa`: `apt-get install libosmesa6` (or `make setup` as root).")
    import matplotlib.pyplot as plt
    import numpy as np

    envs = {e: (ctx.cfg["envs"][e] or {}).get("kwargs") or {} for e in common.env_order(ctx)}
    tmp = ctx.figures_dir / ".renders"
    tmp.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, "MUJOCO_GL": "osmesa", "PYOPENGL_PLATFORM": "osmesa"}
    p = subprocess.run([sys.executable, "-c", _RENDER, str(tmp), json.dumps(envs), str(STEPS), str(SIZE[0]), str(SIZE[1])],
                       env=env, capture_output=True, text=True, timeout=300)
    if p.returncode != 0:
        last = (p.stderr.strip().splitlines() or ["?"])[-1]
        return Artefact("Fig 3.3", title, "failed", markdown=f"Rendering failed: `{last}`")
    plotting.style()
    fig, axes = plt.subplots(1, len(envs), figsize=(3.0 * len(envs), 2.5))
    for ax, env_id in zip(axes, envs):
        ax.imshow(np.load(tmp / f"{env_id}.npy"))
        ax.set_title(env_id)
        ax.axis("off")
    files = plotting.save(fig, ctx.figures_dir / "fig_3_3")
    for f in tmp.glob("*.npy"):
        f.unlink()
    tmp.rmdir()
    return Artefact("Fig 3.3", title, "generated", files=files, thesis="renders of the five tasks",
                    ours=f"{len(envs)} renders", budget="no training",
                    markdown=f"MuJoCo OSMesa renders after {STEPS} random actions from a seeded reset. "
                             "Ant-v4 is built with contact forces in its observation, as the thesis's 111-dimensional state implies.")
