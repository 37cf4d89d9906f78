"""Where trials run: one small interface, one module per backend.

A backend takes *jobs*, (resolved campaign, trial index) pairs, possibly of several
campaigns (a sweep's variants share one pool or cluster), and yields ``(job index, row,
artifacts)`` as trials finish, in any order (``run_jobs``; ``run(resolved, trials)`` is the
one-campaign form, yielding trial indices); a trial that raised, timed out or lost its
process comes back as an ``error`` row (never an exception). The driver keeps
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

Finished = tuple[int, dict, dict]  # (trial index, or job index for run_jobs; row; artifacts)
Job = tuple[Resolved, int]  # (campaign, trial index)


class Backend(Protocol):
    def run_jobs(self, jobs: Sequence[Job]) -> Iterator[Finished]:
        """Run ``jobs`` (in this order as far as workers allow); yield each by its index in
        ``jobs`` as it finishes."""

    def run(self, resolved: Resolved, trials: Sequence[int]) -> Iterator[Finished]:
        """Run ``trials`` of one campaign; yield each by its trial index as it finishes
        (:func:`one_campaign`)."""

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


def one_campaign(backend: Backend, resolved: Resolved, trials: Sequence[int]) -> Iterator[Finished]:
    """``backend.run_jobs`` for the trials of one campaign, yielding trial indices."""
    trials = list(trials)
    for j, row, artifacts in backend.run_jobs([(resolved, i) for i in trials]):
        yield trials[j], row, artifacts
