"""The ``local`` backend: a crash-tolerant pool of worker processes on this machine (pebble).

Spawned processes (fresh interpreter, fresh PyBullet), one trial per process when the kind
asks for it (``fresh_process``: OMPL's global RNG), a per-trial timeout, and a worker that
dies (segfault, SIGKILL) costs only its own trial, which becomes an ``error`` row.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Sequence
from concurrent.futures import TimeoutError as FutureTimeout
from concurrent.futures import as_completed

from waiter_cli.config.resolved import Resolved
from waiter_cli.runner.worker import error_row, init_worker, run_one


class LocalBackend:
    def __init__(self, workers: int | None = None, log_path: str | None = None, fresh_process: bool = False,
                 **_ignored):
        self.workers = workers or os.cpu_count() or 1
        self.log_path = log_path
        self.fresh_process = fresh_process
        self.pool = None

    def run(self, resolved: Resolved, trials: Sequence[int]) -> Iterator[tuple[int, dict, dict]]:
        import multiprocessing

        from pebble import ProcessExpired, ProcessPool

        if not trials:
            return
        n = max(1, min(self.workers, len(trials)))
        timeout = resolved.campaign.trial_timeout_s
        seed = resolved.campaign.seed
        self.pool = ProcessPool(max_workers=n, max_tasks=1 if self.fresh_process else 0,
                                context=multiprocessing.get_context("spawn"),
                                initializer=init_worker, initargs=(self.log_path,))
        futures = {self.pool.schedule(run_one, args=(resolved, i), timeout=timeout): i for i in trials}
        for fut in as_completed(futures):
            i = futures[fut]
            artifacts = {}
            try:
                row, artifacts = fut.result()
            except FutureTimeout:
                row = error_row(i, seed, "timeout", f"trial exceeded {timeout:g} s")
            except ProcessExpired as exc:
                row = error_row(i, seed, "worker", f"worker process died (exit code {exc.exitcode})")
            except Exception as exc:  # e.g. an unpicklable result
                row = error_row(i, seed, "worker", f"{type(exc).__name__}: {exc}")
            yield i, row, artifacts
        self.close()

    def close(self) -> None:
        if self.pool is not None:
            pool, self.pool = self.pool, None
            pool.close()
            pool.join()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.pool is not None and exc[0] is not None:
            self.pool.stop()  # an interrupt or an error in the driver: terminate the running trials
        self.close()
