"""The record store: one folder per job, written so that a crash never leaves a half-written file.

A record is *complete* when its ``summary.json`` exists; it is written last, through a temporary
file and a rename. ``job.json`` (the resolved config) is written when the job starts, so a folder
with ``job.json`` and no summary is an *incomplete* record: a crash or a kill.
"""

from __future__ import annotations

import csv
import io
import json
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

SUMMARY = "summary.json"
JOB = "job.json"
CURVE = "curve.csv"
PROGRESS = "progress.json"
CHECKPOINTS = "checkpoint"
BEST_MODEL = "best_model.zip"


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_bytes_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` so that readers see either the old file or the whole new one."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    _fsync_dir(path.parent)


def write_json_atomic(path: Path, obj: Any) -> None:
    write_bytes_atomic(path, (json.dumps(obj, indent=2, sort_keys=True, default=_json_default) + "\n").encode())


def write_csv_atomic(path: Path, rows: list[dict[str, Any]], columns: list[str] | None = None) -> None:
    """Rewrite a whole CSV atomically; ``columns`` defaults to the union of keys in first-seen order."""
    if columns is None:
        columns = []
        for row in rows:
            for key in row:
                if key not in columns:
                    columns.append(key)
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=columns, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: _csv_value(row.get(k)) for k in columns})
    write_bytes_atomic(path, buf.getvalue().encode())


def read_csv(path: Path) -> list[dict[str, Any]]:
    """Rows of a CSV written by :func:`write_csv_atomic`, numbers parsed back to float/int."""
    path = Path(path)
    if not path.exists():
        return []
    with open(path, newline="") as fh:
        return [{k: _parse(v) for k, v in row.items()} for row in csv.DictReader(fh)]


def read_json(path: Path) -> Any:
    with open(path) as fh:
        return json.load(fh)


def _csv_value(v: Any) -> Any:
    if v is None:
        return ""
    if isinstance(v, float):  # np.float64 too, whose repr under NumPy 2 is "np.float64(...)"
        return repr(float(v))
    if hasattr(v, "item") and callable(v.item) and getattr(v, "ndim", None) == 0:  # other NumPy scalars
        return v.item()
    return v


def _parse(v: str | None) -> Any:
    if v is None or v == "":
        return None
    try:
        i = int(v)
        return i
    except ValueError:
        pass
    try:
        return float(v)
    except ValueError:
        return v


def _json_default(o: Any) -> Any:
    try:
        import numpy as np

        if isinstance(o, np.generic):
            return o.item()
        if isinstance(o, np.ndarray):
            return o.tolist()
    except ImportError:  # pragma: no cover
        pass
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


@dataclass(frozen=True)
class Record:
    """The folder of one job and the files in it."""

    path: Path

    def __post_init__(self) -> None:
        object.__setattr__(self, "path", Path(self.path))  # a str is accepted too

    @property
    def summary_path(self) -> Path:
        return self.path / SUMMARY

    @property
    def job_path(self) -> Path:
        return self.path / JOB

    @property
    def curve_path(self) -> Path:
        return self.path / CURVE

    @property
    def progress_path(self) -> Path:
        return self.path / PROGRESS

    @property
    def checkpoint_dir(self) -> Path:
        return self.path / CHECKPOINTS

    @property
    def best_model_path(self) -> Path:
        return self.path / BEST_MODEL

    def state(self) -> str:
        """``complete``, ``failed``, ``incomplete`` or ``missing``."""
        if self.summary_path.exists():
            try:
                status = read_json(self.summary_path).get("status")
            except (OSError, ValueError):
                return "incomplete"
            return "complete" if status == "done" else "failed"
        if self.job_path.exists() or self.checkpoint_dir.exists():
            return "incomplete"
        return "missing"

    def summary(self) -> dict[str, Any] | None:
        try:
            return read_json(self.summary_path)
        except (OSError, ValueError):
            return None

    def progress(self) -> dict[str, Any] | None:
        try:
            return read_json(self.progress_path)
        except (OSError, ValueError):
            return None

    def curve(self) -> list[dict[str, Any]]:
        return read_csv(self.curve_path)


def check_writable(root: Path) -> None:
    """Raise :class:`~harness.errors.HarnessError` if records cannot be written under ``root``."""
    from harness.errors import HarnessError

    root = Path(root)
    try:
        root.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".write-test.", dir=root)
        os.close(fd)
        os.unlink(tmp)
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise HarnessError(f"results directory {str(root)!r} is not writable ({reason}); pass a writable --results DIR") from None
