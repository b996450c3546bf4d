"""Stopping a running job so that it resumes where it stood, not at its last periodic checkpoint.

A job that can checkpoint (an RL job) runs inside :func:`checkpoint_on_sigterm`. SIGTERM then only
records the request; the job saves a checkpoint at its next safe point (the next rollout boundary,
where its periodic checkpoints are taken too) and raises :class:`JobStopped`. The worker that ran it
exits, and the next ``harness run`` resumes the job from that checkpoint. Outside such a job SIGTERM
keeps its default action (the process ends at once), so a supervised task job is stopped as before.

The local executor sends SIGTERM to the workers of a sweep that is stopped and gives them
``CHECKPOINT_GRACE_S`` (see :mod:`harness.executors`) before it kills them; a PPO job whose rollout
does not end within it is killed and resumes from its last periodic checkpoint.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator

_requested: list[int] = []  # the signals received while a job ran (the first one is what counts)


class JobStopped(BaseException):
    """Raised by a job that checkpointed and stopped on request. A ``BaseException``, like
    ``KeyboardInterrupt``, so that the runner's ``except Exception`` does not record it as the
    job's failure: the record stays incomplete, with its checkpoint, for a resume."""

    def __init__(self, signum: int, step: int):
        super().__init__(f"stopped by {signal.Signals(signum).name} at step {step} (checkpoint kept)")
        self.signum = signum
        self.step = step

    def __reduce__(self):  # pickled by what its arguments are, not by its message (Ray ships it across processes)
        return type(self), (self.signum, self.step)


def requested() -> int | None:
    """The signal that asked the running job to stop, or ``None``."""
    return _requested[0] if _requested else None


def _record(signum: int, _frame) -> None:
    _requested.append(signum)


@contextlib.contextmanager
def checkpoint_on_sigterm() -> Iterator[None]:
    """Within the block, SIGTERM sets :func:`requested` instead of ending the process. The request
    outlives the block, so that the worker that ran the job exits instead of taking the next one.
    Signal handlers can only be set in the main thread; elsewhere (e.g. a thread pool) the block
    changes nothing and SIGTERM keeps its action."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _record)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
