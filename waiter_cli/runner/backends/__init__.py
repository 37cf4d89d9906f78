"""Where trials run: one small interface, one module per backend.

A backend takes a resolved campaign and the trial indices still to run and yields
``(trial, row, artifacts)`` as trials finish, in any order; a trial that raised, timed out
or lost its process comes back as an ``error`` row (never an exception). The driver keeps
the store, resume, fingerprint, progress and outputs for every backend. New backend: a
module here with a class implementing :class:`Backend`, and a line in :data:`BACKENDS`.

Interrupts (SIGINT/Ctrl-C, SIGTERM) are the driver's: its handler raises
``runner.interrupts.Stop`` (a BaseException, like KeyboardInterrupt) in the main thread
while that thread is inside ``run``, then calls ``close()``. For that to take well under
2 s, a backend

- waits in ``run`` only in short polls (at most ~0.2 s, e.g. ``as_completed(fs, timeout=0.2)``
  or ``wait(fs, timeout=0.2, return_when=FIRST_COMPLETED)`` in a loop), never in one long
  blocking call that the exception could not cut short;
- catches only ``Exception`` there (never ``BaseException`` or a bare ``except``), so the
  Stop passes through, and leaves all stopping and cleaning up to ``close()``;
- makes ``close()`` safe to call whatever state ``run`` is in (exhausted, raised, suspended
  mid-iteration, never started) and more than once; the driver calls it once, always, with
  no signal raised during it. It must not wait for running trials: cancel the queued ones,
  terminate the running ones, and leave no process of its own behind, within a second;
- keeps its worker processes deaf to Ctrl-C, which the terminal sends to the whole
  process group (``worker.init_worker`` ignores SIGINT; see also
  ``interrupts.sigint_blocked`` for processes still starting up).

Rows of trials killed by the stop are never committed: the driver stops reading ``run``.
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
        """Stop everything still running, at once, without waiting for it, and free the
        workers; called once after ``run`` in every case (done, error, interrupt)."""


BACKENDS: dict[str, str] = {  # name -> "module:class"
    "local": "waiter_cli.runner.backends.local:LocalBackend",
    "dask": "waiter_cli.runner.backends.dask:DaskBackend",
}


def make_backend(name: str, **options) -> Backend:
    """The backend called ``name`` (options: ``workers``, ``log_path``, ``fresh_process``, ...)."""
    if name not in BACKENDS:
        raise UserError(f"--backend: unknown backend {name!r} (known: {', '.join(sorted(BACKENDS))})")
    module, cls = BACKENDS[name].split(":")
    return getattr(importlib.import_module(module), cls)(**options)
