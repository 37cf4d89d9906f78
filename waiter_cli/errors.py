"""Errors that reach the user as one line and exit code 2 (never a traceback)."""

from __future__ import annotations


class UserError(Exception):
    """A mistake in the user's input: a file, a field, a command-line option."""

    exit_code = 2
