"""Errors the user can act on. The CLI turns each into one line on stderr and exit status 2."""

from __future__ import annotations

import signal
from collections.abc import Iterable


class HarnessError(Exception):
    """Bad input: an unknown name, a malformed config, an unwritable directory, ..."""

    exit_code = 2


class ConfigError(HarnessError):
    """A chapter config or a command-line choice that the harness cannot accept."""


def unknown(kind: str, value: object, accepted: Iterable[object]) -> ConfigError:
    """``unknown profile 'fast' (accepted: smoke, quick, medium, full)``."""
    names = ", ".join(str(a) for a in accepted)
    return ConfigError(f"unknown {kind} {value!r} (accepted: {names})")


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM during a sweep.

    Raised bare by the signal handler (``signum`` only); the executor that stops the sweep raises it
    again with what became of the jobs: the results of those that finished, the labels of those it
    interrupted (each with where a rerun resumes it) and of those it never started. The CLI prints
    the counts and the interrupted jobs, and exits 128 + signum.
    """

    def __init__(self, signum: int = signal.SIGINT, finished: list[dict] | None = None,
                 interrupted: list[str] | None = None, not_started: list[str] | None = None):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum
        self.finished = finished or []
        self.interrupted = interrupted or []
        self.not_started = not_started or []

    def __reduce__(self):  # pickled by its arguments, not by its message, like every exception that crosses processes
        return type(self), (self.signum, self.finished, self.interrupted, self.not_started)
