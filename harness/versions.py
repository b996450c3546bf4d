"""What a record says about the software and machine that produced it."""

from __future__ import annotations

import functools
import importlib.metadata
import os
import platform
import socket
import subprocess
import sys
import time
from pathlib import Path

PACKAGES = (
    "torch",
    "stable-baselines3",
    "sb3-contrib",
    "gymnasium",
    "mujoco",
    "pybullet",
    "numpy",
    "scipy",
    "pandas",
    "rliable",
    "cvxpy",
    "highspy",
    "clarabel",
    "scikit-learn",
    "ray",
)

REPO_ROOT = Path(__file__).resolve().parents[1]


@functools.lru_cache(maxsize=1)
def versions() -> dict[str, str | None]:
    out: dict[str, str | None] = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = None
    return out


@functools.lru_cache(maxsize=1)
def git_commit() -> str | None:
    """The checkout's commit, with ``+dirty`` when tracked files differ from it."""
    try:
        sha = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=REPO_ROOT, capture_output=True, text=True, timeout=10, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=REPO_ROOT, capture_output=True, text=True, timeout=10,
        ).stdout.strip()
        return sha + ("+dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return None


def _cpuinfo() -> dict[str, str]:
    """The first processor's ``model name`` and ``cpu MHz`` from /proc/cpuinfo ({} where there is none)."""
    out: dict[str, str] = {}
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                key, _, value = line.partition(":")
                key = key.strip()
                if key in ("model name", "cpu MHz") and key not in out:
                    out[key] = value.strip()
                if len(out) == 2:
                    break
    except OSError:
        pass
    return out


def speed_probe(repeats: int = 5) -> float:
    """CPU seconds for a fixed single-threaded Python workload, the best of ``repeats``; lower is faster.

    Wall-clock comparisons (chapter 4's figures are over wall-clock hours) are only fair between records
    made on machines of the same speed; the CPU model does not say that (the same model name has run
    Hopper SAC at 56 and at 15 steps/s here). The probe is taken once when a job starts. It counts the
    process's CPU time, not wall time, so other processes sharing the cores do not inflate it: it
    measures the core, not how busy the machine was. (Records of 2026-12-21 made before this was
    so hold a wall-time version as ``host.speed_probe_s``, read by nothing: it rose with the load.)
    """
    best = float("inf")
    for _ in range(repeats):
        t0 = time.process_time()
        sum(i * i for i in range(200_000))
        best = min(best, time.process_time() - t0)
    return best


def recorded_probe(summary: dict | None) -> float | None:
    """The ``host.cpu_probe_s`` a record's summary holds, or None (no summary, an older record, a bad value)."""
    host = (summary or {}).get("host")
    probe = host.get("cpu_probe_s") if isinstance(host, dict) else None
    if isinstance(probe, bool) or not isinstance(probe, (int, float)) or not probe > 0:
        return None
    return float(probe)


def host() -> dict[str, object]:
    cpu = _cpuinfo()
    return {
        "hostname": socket.gethostname(),
        "platform": platform.platform(),
        "machine": platform.machine(),
        "python_executable": sys.executable,
        "cpu_model": cpu.get("model name") or platform.processor() or None,
        "cpu_mhz": float(cpu["cpu MHz"]) if cpu.get("cpu MHz", "").replace(".", "", 1).isdigit() else None,
        "logical_cpus": os.cpu_count(),
        "cpu_probe_s": round(speed_probe(), 5),
    }
