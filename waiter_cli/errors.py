"""Errors that reach the user as one line and exit code 2 (never a traceback)."""

from __future__ import annotations


class UserError(Exception):
    """A mistake in the user's input: a file, a field, a command-line option."""

    exit_code = 2


class RunnerError(UserError):
    """The runner itself failed, not a trial: the worker pool could not start its processes,
    the Dask cluster went away. Nothing of it is stored as a trial's row (rows committed
    before it are kept); one line on stderr, exit code 2, and the same command resumes."""


class Interrupted(Exception):
    """A campaign stopped by SIGINT (Ctrl-C) or SIGTERM; every finished trial is kept.

    ``exit_code`` is 128 + the signal number (130 for SIGINT, 143 for SIGTERM)."""

    def __init__(self, signum: int, saved: int, total: int, infos: list | None = None):
        super().__init__(f"interrupted: {saved} of {total} trials saved; run the same command to resume")
        self.signum, self.saved, self.total = signum, saved, total
        self.infos = infos or []  # driver.RunInfo of each campaign, its folder written for the rows so far
        self.exit_code = 128 + signum
