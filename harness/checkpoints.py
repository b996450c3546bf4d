"""Checkpoints of RL jobs: which one a resume uses, and why the others cannot be.

:meth:`harness.rl.RLRun.checkpoint` writes ``checkpoint/step_N/`` (model, replay buffer, VecNormalize
statistics, the best model so far, and ``meta.json`` with every file's size) durably and keeps the
newest :data:`KEEP_CHECKPOINTS`. Before a resume :func:`resume_plan` checks them newest first
(:func:`checkpoint_problem`); the job sets a damaged one aside (:func:`set_aside_checkpoint`, with its
reason) and resumes from the previous good one, or starts again. ``status`` reads the same plan.
"""

from __future__ import annotations

import os
import time
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from harness.records import CURVE, CorruptFile, Record, read_csv, read_json

MODEL_FILE = "model.zip"
REPLAY_FILE = "replay_buffer.pkl"
NORMALIZE_FILE = "vecnormalize.pkl"
LATEST = "latest.json"
DAMAGED = "damaged"  # checkpoint/damaged/: checkpoints set aside, each with its reason.txt
KEEP_CHECKPOINTS = 2


def step_of(d: Path) -> int | None:
    name = d.name
    return int(name[5:]) if name.startswith("step_") and name[5:].isdigit() else None


META_KEYS = ("step", "wall_time_s", "best_mean", "best_step", "n_rows", "next_eval", "next_checkpoint")


def checkpoint_problem(d: Path, curve_steps: list[int] | None) -> str | None:
    """Why checkpoint folder ``d`` cannot be resumed from, or ``None`` when it can: its ``meta.json``
    parses with every key, each file has the size the meta says (checkpoints from before the sizes
    were kept: the files are there), the model archive opens and holds SB3's ``data``, a pickle ends
    in pickle's STOP opcode, and the curve (``curve_steps``: its rows' steps) holds exactly the rows
    up to the checkpoint's step that the checkpoint had: no evaluation lost, none extra."""
    meta_path = d / "meta.json"
    try:
        meta = read_json(meta_path)
    except FileNotFoundError:
        return "meta.json is missing"
    except (OSError, ValueError) as exc:
        return f"meta.json does not parse ({type(exc).__name__})"
    if not isinstance(meta, dict) or any(k not in meta for k in META_KEYS):
        missing = [k for k in META_KEYS if not isinstance(meta, dict) or k not in meta]
        return f"meta.json lacks {', '.join(missing)}"
    files = meta.get("files") if isinstance(meta.get("files"), dict) else {MODEL_FILE: None}
    for name, size in files.items():
        p = d / name
        if not p.is_file():
            return f"{name} is missing"
        if size is not None and p.stat().st_size != size:
            return f"{name} holds {p.stat().st_size} bytes where {size} were written (cut short)"
    try:
        with zipfile.ZipFile(d / MODEL_FILE) as zf:
            if "data" not in zf.namelist():
                return f"{MODEL_FILE} holds no SB3 'data' entry"
            bad = zf.testzip()
            if bad is not None:
                return f"{MODEL_FILE}: entry {bad!r} fails its CRC"
    except (OSError, zipfile.BadZipFile, EOFError, ValueError) as exc:
        return f"{MODEL_FILE} does not open ({type(exc).__name__}: {exc})"
    for name in (REPLAY_FILE, NORMALIZE_FILE):
        p = d / name
        if p.is_file():
            with open(p, "rb") as fh:
                size = fh.seek(0, os.SEEK_END)
                fh.seek(max(0, size - 1))
                if size == 0 or fh.read(1) != b".":
                    return f"{name} is cut short (no pickle STOP at its end)"
    if curve_steps is not None:
        have = sum(1 for s in curve_steps if s <= meta["step"])
        if have != meta["n_rows"]:
            return (f"{CURVE} holds {have} rows up to step {meta['step']} where the checkpoint had {meta['n_rows']} "
                    f"(resuming from it would leave a gap)")
    return None


@dataclass
class ResumePlan:
    """What the next run of an RL job does: resume from ``checkpoint`` (its folder and meta) or, when
    that is ``None``, start again; ``damaged`` lists the checkpoints (and a bad ``latest.json``) it
    passes over, each with the reason, newest first."""

    checkpoint: tuple[Path, dict[str, Any]] | None
    damaged: list[tuple[Path, str]]

    def describe(self, it: str = "") -> str:
        """``resumes[ it] from its checkpoint at step N`` or ``starts[ it] again (no checkpoint)``, and
        the damaged checkpoints it passes over."""
        it = f" {it}" if it else ""
        if self.checkpoint is not None:
            head = f"resumes{it} from its checkpoint at step {self.checkpoint[1]['step']}"
        else:
            head = f"starts{it} again (" + ("no usable checkpoint" if self.damaged else "no checkpoint") + ")"
        if not self.damaged:
            return head
        return head + "; damaged, set aside then: " + "; ".join(f"{p.name}: {why}" for p, why in self.damaged)


def resume_plan(rec: Record) -> ResumePlan:
    """The newest checkpoint of ``rec`` that passes :func:`checkpoint_problem` (reads only; the job
    sets the damaged ones aside when it starts)."""
    root = rec.checkpoint_dir
    damaged: list[tuple[Path, str]] = []
    latest = root / LATEST
    if latest.exists():
        try:
            info = read_json(latest)
            if not isinstance(info, dict) or not isinstance(info.get("dir"), str):
                raise ValueError("not a mapping with 'dir'")
        except (OSError, ValueError) as exc:
            damaged.append((latest, f"does not parse ({type(exc).__name__}); the step folders are searched instead"))
    candidates = sorted((d for d in root.glob("step_*") if d.is_dir() and step_of(d) is not None), key=step_of, reverse=True)
    if not candidates:
        return ResumePlan(None, damaged)
    try:
        steps = [r["step"] for r in read_csv(rec.curve_path) if isinstance(r.get("step"), int)]
    except (OSError, CorruptFile):
        steps = None  # a corrupt curve makes the record corrupt: the runner sets it all aside first
    for d in candidates:
        why = checkpoint_problem(d, steps)
        if why is None:
            return ResumePlan((d, read_json(d / "meta.json")), damaged)
        damaged.append((d, why))
    return ResumePlan(None, damaged)


def set_aside_checkpoint(rec: Record, path: Path, reason: str) -> Path:
    """Move a damaged checkpoint folder (or ``latest.json``) to ``checkpoint/damaged/<name>-<time>``
    with a ``reason.txt`` beside its files; returns the new path."""
    target_dir = rec.checkpoint_dir / DAMAGED / f"{path.name}-{time.time_ns()}"
    target_dir.mkdir(parents=True, exist_ok=True)
    os.replace(path, target_dir / path.name)
    (target_dir / "reason.txt").write_text(reason + "\n")
    return target_dir


def latest_checkpoint(rec: Record) -> tuple[Path, dict[str, Any]] | None:
    """The newest checkpoint of a record that a resume would use (its folder and meta.json), or None."""
    return resume_plan(rec).checkpoint
