"""Errors that reach the user as one line and exit code 2 (never a traceback)."""

from __future__ import annotations


class UserError(Exception):
    """A mistake in the user's input: a file, a field, a command-line option."""

    exit_code = 2


class Interrupted(Exception):
    """A campaign stopped by SIGINT (Ctrl-C) or SIGTERM; every finished trial is kept.

    ``exit_code`` is 128 + the signal number (130 for SIGINT, 143 for SIGTERM)."""

    def __init__(self, signum: int, saved: int, total: int):
        super().__init__(f"interrupted: {saved} of {total} trials saved; run the same command to resume")
        self.signum, self.saved, self.total = signum, saved, total
        self.exit_code = 128 + signum
