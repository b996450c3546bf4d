"""The record store: one folder per job, written so that a crash never leaves a half-written file.

A record is *complete* when its ``summary.json`` exists and says ``done``; it is written last,
through a temporary file and a rename. ``job.json`` (the resolved config) is written when the job
starts, so a folder with ``job.json`` and no summary is an *incomplete* record: a crash or a kill.

A record is checked when it is read: ``summary.json`` must parse to a mapping with a known status,
``curve.csv`` must parse (UTF-8, one field per column, ending in a newline as every atomic write
does) and, in a complete record, hold as many rows as the summary says. A record that fails is
*corrupt* (a copy cut short, a disk error, a hand edit); :meth:`Record.check` says why.

A record's folder name ends in its config hash (``<algorithm>__<env>__seed<N>__<hash>``, see
:attr:`harness.config.Job.name`), and its ``summary.json`` and ``job.json`` carry the hash too
(``config_hash``; the hash of their ``config`` where a file lacks the field). A file whose hash is not
its folder's is another config's, copied or moved in: the record is corrupt, never complete. Records of
another config in their own folders are *stale*: :func:`harness.aggregate.stale_record_dirs` lists them
and no reader counts, plots or judges them.
"""

from __future__ import annotations

import csv
import fcntl
import io
import json
import os
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from harness.errors import HarnessError
from harness.identity import config_hash

SUMMARY = "summary.json"
JOB = "job.json"
CURVE = "curve.csv"
PROGRESS = "progress.json"
CHECKPOINTS = "checkpoint"
BEST_MODEL = "best_model.zip"
# Held (flock) by the process running the job, which writes its pid into it; the kernel drops the lock
# when that process dies, so a killed job never leaves its record looking busy.
LOCK = ".lock"
# What a job's summary may say: ``done`` (complete) or ``failed`` (recorded with its traceback).
SUMMARY_STATUSES = ("done", "failed")


def folder_hash(path: Path) -> str | None:
    """The config hash a record folder's name ends in (``<algorithm>__<env>__seed<N>__<hash>``), or
    ``None`` for a folder not named like a job's."""
    parts = Path(path).name.split("__")
    if len(parts) == 4 and parts[2].startswith("seed") and parts[2][4:].isdigit() and parts[3]:
        return parts[3]
    return None


def recorded_hash(meta: dict[str, Any]) -> str | None:
    """The config hash a summary or job file says it is of: its ``config_hash``, else the hash of its
    ``config``, else ``None``."""
    h = meta.get("config_hash")
    if isinstance(h, str) and h:
        return h
    if isinstance(meta.get("config"), dict):
        return config_hash(meta["config"])
    return None


def fsync_tree(path: Path) -> None:
    """fsync every file under ``path`` and every folder from the deepest up, so that a rename of
    ``path`` that follows publishes files whose bytes are on disk."""
    path = Path(path)
    for dirpath, _dirs, files in os.walk(path, topdown=False):
        for name in files:
            with open(os.path.join(dirpath, name), "rb") as fh:
                os.fsync(fh.fileno())
        fsync_dir(Path(dirpath))


def fsync_dir(path: Path) -> None:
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


def _umask() -> int:
    """The process's umask (read by setting it and setting it back: there is no other way to read it)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def write_bytes_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` so that readers see either the old file or the whole new one."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        # mkstemp makes the file 0600; a record is read by others on a shared results folder, so it
        # gets the mode open() would give it (0666 less the umask).
        os.fchmod(fd, 0o666 & ~_umask())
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
    fsync_dir(path.parent)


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


class CorruptFile(ValueError):
    """A record file that exists but cannot be what the harness wrote."""


def read_csv(path: Path) -> list[dict[str, Any]]:
    """Rows of a CSV written by :func:`write_csv_atomic`, numbers parsed back to float/int.

    Raises :class:`CorruptFile` for a file that is not what :func:`write_csv_atomic` writes: not
    UTF-8, a row with more or fewer fields than the header, or no final newline (a cut-off copy).
    """
    path = Path(path)
    if not path.exists():
        return []
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise CorruptFile(f"{path.name} is not UTF-8 (byte {exc.start})") from None
    if not text:
        raise CorruptFile(f"{path.name} is empty (not even a header)")
    if not text.endswith("\n"):
        raise CorruptFile(f"{path.name} does not end with a newline (cut off)")
    rows = []
    try:
        reader = csv.DictReader(io.StringIO(text, newline=""))
        for row in reader:
            # DictReader files surplus fields under None and fills missing ones with None.
            if None in row or any(v is None for v in row.values()):
                n_fields = len(reader.fieldnames) + len(row[None]) if None in row else sum(v is not None for v in row.values())
                raise CorruptFile(f"{path.name} line {reader.line_num} has {n_fields} fields where the header has "
                                  f"{len(reader.fieldnames)}")
            rows.append({k: _parse(v) for k, v in row.items()})
    except csv.Error as exc:
        raise CorruptFile(f"{path.name}: {exc}") from None
    return rows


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
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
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
        """``complete``, ``failed``, ``incomplete``, ``corrupt`` or ``missing``."""
        if self.check() is not None:
            return "corrupt"
        if self.summary_path.exists():
            return "complete" if self.summary()["status"] == "done" else "failed"
        if self.job_path.exists() or self.checkpoint_dir.exists():
            return "incomplete"
        return "missing"

    def check(self) -> str | None:
        """Why the record's files cannot be trusted, or ``None`` when they can (or do not exist yet)."""
        summary = None
        if self.summary_path.exists():
            try:
                summary = read_json(self.summary_path)
            except (OSError, ValueError) as exc:  # UnicodeDecodeError and JSONDecodeError are ValueErrors
                return f"{SUMMARY} does not parse ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''})"
            if not isinstance(summary, dict):
                return f"{SUMMARY} holds {type(summary).__name__}, not a mapping"
            if summary.get("status") not in SUMMARY_STATUSES:
                return f"{SUMMARY} has status {summary.get('status')!r} (expected one of: {', '.join(SUMMARY_STATUSES)})"
            if summary["status"] == "done" and not isinstance(summary.get("metrics"), dict):
                return f"{SUMMARY} says done but holds no metrics mapping"
            if summary["status"] == "done":
                bad_metric = _bad_metric(summary["metrics"])
                if bad_metric is not None:
                    return f"{SUMMARY} {bad_metric}"
            foreign = self._foreign(summary, SUMMARY)
            if foreign is not None:
                return foreign
        if summary is None:  # an unfinished job: its job.json names it
            job_problem = self._job_problem()
            if job_problem is not None:
                return job_problem
            if self.job_path.exists():
                foreign = self._foreign(read_json(self.job_path), JOB)
                if foreign is not None:
                    return foreign
        try:
            rows = read_csv(self.curve_path)
        except (OSError, CorruptFile) as exc:
            return str(exc)
        if summary is not None and summary["status"] == "done":
            # RL jobs count their evaluations, task jobs their logged rows.
            metrics = summary["metrics"]
            expected = metrics.get("n_eval_points", metrics.get("n_rows"))
            if expected is not None and len(rows) != expected:
                return f"{CURVE} holds {len(rows)} rows where {SUMMARY} says {expected}"
        return None

    @property
    def config_hash(self) -> str | None:
        """The config hash of this record's folder name (``None`` for a folder not named like a job's)."""
        return folder_hash(self.path)

    def _foreign(self, meta: dict[str, Any], name: str) -> str | None:
        """Why ``meta`` (the summary or job file) is another config's than the folder's, or ``None``."""
        mine, theirs = self.config_hash, recorded_hash(meta)
        if mine is None or theirs is None or mine == theirs:
            return None
        return f"{name} is of config {theirs}, not of this folder's {mine} (copied or moved in from another record)"

    def summary(self) -> dict[str, Any] | None:
        """The parsed ``summary.json`` when it is a mapping, else ``None`` (missing or corrupt)."""
        try:
            summary = read_json(self.summary_path)
        except (OSError, ValueError):
            return None
        return summary if isinstance(summary, dict) else None

    def running(self) -> int | None:
        """The pid of the process running this record's job now (it holds the lock), ``0`` when the
        holder wrote no pid, ``None`` when no process runs it. Reads only: never creates the lock file."""
        try:
            with open(self.path / LOCK) as fh:
                try:  # shared, and for a moment: a job starting now waits it out (runner.acquire_lock)
                    fcntl.flock(fh, fcntl.LOCK_SH | fcntl.LOCK_NB)
                except BlockingIOError:
                    holder = fh.read().strip()
                    return int(holder) if holder.isdigit() else 0
                fcntl.flock(fh, fcntl.LOCK_UN)
                return None
        except OSError:
            return None

    def progress(self) -> dict[str, Any] | None:
        try:
            progress = read_json(self.progress_path)
        except (OSError, ValueError):
            return None
        return progress if isinstance(progress, dict) else None

    def curve(self) -> list[dict[str, Any]]:
        return read_csv(self.curve_path)

    def _job_problem(self) -> str | None:
        """Why ``job.json`` cannot be read as a mapping (None when it can, or does not exist)."""
        if not self.job_path.exists():
            return None
        try:
            job = read_json(self.job_path)
        except (OSError, ValueError) as exc:
            return f"{self.job_path.name} does not parse ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''})"
        if not isinstance(job, dict):
            return f"{self.job_path.name} holds {type(job).__name__}, not a mapping"
        return None

    def set_aside(self) -> list[Path]:
        """Move a corrupt record's summary, curve and job file aside (``summary.corrupt-<time>.json``,
        ``curve.corrupt-<time>.csv``, ``job.corrupt-<time>.json``) so that the job runs again, from the
        start: a curve that cannot be read cannot be continued, so any checkpoint goes too. Returns the
        new paths."""
        stamp = int(time.time())
        moved = []
        job_bad = self.summary() is None and self._job_problem() is not None
        for path in (self.summary_path, self.curve_path) + ((self.job_path,) if job_bad else ()):
            if path.exists():
                target = path.with_name(f"{path.stem}.corrupt-{stamp}{path.suffix}")
                os.replace(path, target)
                moved.append(target)
        shutil.rmtree(self.checkpoint_dir, ignore_errors=True)
        return moved


# Metrics that a reader formats or compares as numbers: when a complete summary holds one, it is a
# number (NaN included: a diverged run's return), never a string, a boolean or null.
NUMERIC_METRICS = ("final_eval_return", "best_eval_return", "best_model_eval_mean", "total_timesteps")
COUNT_METRICS = ("n_eval_points", "n_rows")


def _bad_metric(metrics: dict[str, Any]) -> str | None:
    for key in NUMERIC_METRICS + COUNT_METRICS:
        if key not in metrics:
            continue
        v = metrics[key]
        ok = isinstance(v, int) if key in COUNT_METRICS else isinstance(v, (int, float))
        if isinstance(v, bool) or not ok:
            what = "an integer" if key in COUNT_METRICS else "a number"
            return f"has metric {key} = {v!r}, not {what}"
    return None


def record_folders(base: Path, pattern: str = "*/*") -> list[Path]:
    """The record folders under ``base`` (``results/<profile>/<chapter>``) matching ``pattern``
    (``<experiment>/<job>``): those that hold a ``job.json`` or a ``summary.json``."""
    base = Path(base)
    return sorted(p for p in base.glob(pattern) if p.is_dir() and ((p / JOB).exists() or (p / SUMMARY).exists()))


def stale_folders(results_root: Path, profile: str, chapter: str, current: set[Path], experiment: str | None = None) -> list[Path]:
    """Record folders of ``profile``/``chapter`` (one experiment's, or every one's) that are not in
    ``current`` (the folders of the profile's jobs as the config defines them now): records of an
    earlier config, or of an experiment, algorithm, env or seed the profile no longer has."""
    base = Path(results_root) / profile / chapter
    current = {Path(p) for p in current}
    return [p for p in record_folders(base, f"{experiment}/*" if experiment else "*/*") if p not in current]


def stale_line(stale: list[Path]) -> str:
    """The one line that status, run and report print about stale records."""
    hashes = sorted({folder_hash(p) or "?" for p in stale})
    return (f"{len(stale)} stale record(s) of other configs (config {', '.join(hashes)}; not the profile's current jobs): "
            "never counted, plotted or judged; keep them (nothing reads them for a number) or remove their folders "
            "(`rm -r` each one listed) to tidy up")


def check_writable(root: Path) -> None:
    """Raise :class:`~harness.errors.HarnessError` if records cannot be written under ``root``."""
    root = Path(root)
    try:
        root.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".write-test.", dir=root)
        os.close(fd)
        os.unlink(tmp)
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise HarnessError(f"results directory {str(root)!r} is not writable ({reason}); pass a writable --results DIR") from None


def check_readable(root: Path) -> None:
    """Raise :class:`~harness.errors.HarnessError` if ``root`` exists but is not a readable folder
    (a missing one is fine: it holds no records yet)."""
    root = Path(root)
    if not root.exists():
        return
    if not root.is_dir():
        raise HarnessError(f"results directory {str(root)!r} is not a directory; pass a folder as --results DIR")
    try:
        with os.scandir(root) as entries:
            next(entries, None)
    except OSError as exc:
        raise HarnessError(f"results directory {str(root)!r} is not readable ({exc.strerror}); pass a readable --results DIR") from None
