"""Where trials run: one small interface, one module per backend.

A backend takes a resolved campaign and the trial indices still to run and yields
``(trial, row, artifacts)`` as trials finish, in any order; a trial that raised, timed out
or lost its process comes back as an ``error`` row (never an exception). The driver keeps
the store, resume, fingerprint, progress and outputs for every backend. New backend: a
module here with a class implementing :class:`Backend`, and a line in :data:`BACKENDS`.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Sequence
from typing import Protocol

from waiter_cli.config.resolved import Resolved
from waiter_cli.errors import UserError

Finished = tuple[int, dict, dict]  # (trial index, row, artifacts)


class Backend(Protocol):
    def run(self, resolved: Resolved, trials: Sequence[int]) -> Iterator[Finished]:
        """Run ``trials``; yield each as it finishes."""

    def close(self) -> None:
        """Stop everything still running (also after an interrupt) and free the workers."""


BACKENDS: dict[str, str] = {  # name -> "module:class"
    "local": "waiter_cli.runner.backends.local:LocalBackend",
}


def make_backend(name: str, **options) -> Backend:
    """The backend called ``name`` (options: ``workers``, ``log_path``, ``fresh_process``, ...)."""
    if name not in BACKENDS:
        raise UserError(f"--backend: unknown backend {name!r} (known: {', '.join(sorted(BACKENDS))})")
    module, cls = BACKENDS[name].split(":")
    return getattr(importlib.import_module(module), cls)(**options)
