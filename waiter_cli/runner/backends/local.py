"""The ``local`` backend: a crash-tolerant pool of worker processes on this machine (pebble).

Spawned processes (fresh interpreter, fresh PyBullet), one trial per process when the kind
asks for it (``fresh_process``: OMPL's global RNG), a per-trial timeout, and a worker that
dies (segfault, SIGKILL) costs only its own trial, which becomes an ``error`` row.

Interrupts: the workers are born with SIGINT blocked and then ignore it (only the driver
decides); ``run`` waits in short polls, so the driver's signal handler runs at once; and
``close`` stops the pool (``pool.stop()``: running trials are terminated, queued ones never
start) instead of waiting for the queue, then joins every worker.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Sequence
from concurrent.futures import TimeoutError as FutureTimeout
from concurrent.futures import as_completed

from waiter_cli.config.resolved import Resolved
from waiter_cli.runner.interrupts import sigint_blocked
from waiter_cli.runner.worker import error_row, init_worker, run_one

POLL_S = 0.2  # the longest the main thread waits without returning to Python


class LocalBackend:
    def __init__(self, workers: int | None = None, log_path: str | None = None, fresh_process: bool = False,
                 **_ignored):
        self.workers = workers or os.cpu_count() or 1
        self.log_path = log_path
        self.fresh_process = fresh_process
        self.pool = None

    def run(self, resolved: Resolved, trials: Sequence[int]) -> Iterator[tuple[int, dict, dict]]:
        from waiter_cli.runner.backends import one_campaign

        return one_campaign(self, resolved, trials)

    def run_jobs(self, jobs: Sequence[tuple[Resolved, int]]) -> Iterator[tuple[int, dict, dict]]:
        import multiprocessing

        from pebble import ProcessExpired, ProcessPool

        if not jobs:
            return
        n = max(1, min(self.workers, len(jobs)))
        if os.name == "posix":  # started now: starting it later would unblock SIGINT again
            from multiprocessing import resource_tracker

            resource_tracker.ensure_running()
        with sigint_blocked():  # the pool's threads and every worker they start inherit it
            self.pool = ProcessPool(max_workers=n, max_tasks=1 if self.fresh_process else 0,
                                    context=multiprocessing.get_context("spawn"),
                                    initializer=init_worker, initargs=(self.log_path,))
            futures = {self.pool.schedule(run_one, args=(resolved, i), timeout=resolved.campaign.trial_timeout_s): j
                       for j, (resolved, i) in enumerate(jobs)}
        pending = set(futures)
        while pending:
            try:
                finished = next(as_completed(pending, timeout=POLL_S))
            except FutureTimeout:
                continue  # nothing finished yet: back in Python, where a signal handler can run
            pending.discard(finished)
            j = futures[finished]
            resolved, i = jobs[j]
            seed, timeout = resolved.campaign.seed, resolved.campaign.trial_timeout_s
            artifacts = {}
            try:
                row, artifacts = finished.result()
            except FutureTimeout:
                row = error_row(i, seed, "timeout", f"trial exceeded {timeout:g} s")
            except ProcessExpired as exc:
                row = error_row(i, seed, "worker", f"worker process died (exit code {exc.exitcode})")
            except Exception as exc:  # e.g. an unpicklable result
                row = error_row(i, seed, "worker", f"{type(exc).__name__}: {exc}")
            yield j, row, artifacts

    def close(self) -> None:
        """Stop the pool now: after ``run`` is exhausted nothing is left to wait for, and
        after an interrupt or an error the running trials are terminated (SIGTERM, which
        kills a worker at once, see ``init_worker``), not awaited. Safe to call again."""
        if self.pool is not None:
            self.pool.stop()
            self.pool.join()
            self.pool = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
