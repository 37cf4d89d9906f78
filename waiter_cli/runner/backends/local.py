"""The ``local`` backend: a crash-tolerant pool of worker processes on this machine (pebble).

Spawned processes (fresh interpreter, fresh PyBullet), one trial per process when the kind
asks for it (``fresh_process``: OMPL's global RNG), a per-trial timeout, and a worker that
dies (segfault, SIGKILL) costs only its own trial, which becomes an ``error`` row.

Interrupts: the workers are born with SIGINT blocked and then ignore it (only the driver
decides); ``run`` waits in short polls, so the driver's signal handler runs at once; and
``close`` stops the pool (``pool.stop()``: running trials are terminated, queued ones never
start) instead of waiting for the queue, then joins every worker and stops the
multiprocessing resource tracker it started, so no process of the run outlives it.

Runner failures are not trials' rows: a pool that cannot keep its workers alive
(``BrokenProcessPool``: they die before taking a trial) raises
:class:`~waiter_cli.errors.RunnerError`. The usual cause is a script that calls
``run_campaign`` without ``if __name__ == "__main__":`` (each spawned worker re-runs the
script); such a worker stops at once in :class:`LocalBackend` (quietly, leaving a mark the
driver reads) instead of starting a campaign of its own.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from collections.abc import Iterator, Sequence
from concurrent.futures import TimeoutError as FutureTimeout
from concurrent.futures import as_completed

from waiter_cli.config.resolved import Resolved
from waiter_cli.errors import RunnerError
from waiter_cli.runner.interrupts import sigint_blocked
from waiter_cli.runner.worker import error_row, init_worker, run_one

POLL_S = 0.2  # the longest the main thread waits without returning to Python
BOOTSTRAP_MARK = "WAITER_SPAWN_MARK"  # env: a file a worker creates if it was asked to run a campaign
UNGUARDED = ("the local backend's worker processes could not start: {script} calls run_campaign while a "
             "worker imports it; put that call under `if __name__ == \"__main__\":` (workers are spawned, "
             "and each re-imports the script)")


def _in_spawn_bootstrap() -> bool:
    """True while a spawned worker imports the parent's ``__main__`` (multiprocessing's own test)."""
    import multiprocessing

    return bool(getattr(multiprocessing.current_process(), "_inheriting", False))


class LocalBackend:
    def __init__(self, workers: int | None = None, log_path: str | None = None, fresh_process: bool = False,
                 **_ignored):
        self.workers = workers or os.cpu_count() or 1
        self.log_path = log_path
        self.fresh_process = fresh_process
        self.pool = None
        self.mark: str | None = None
        self.tracker_started = False
        if _in_spawn_bootstrap():  # a worker re-running an unguarded script: tell the driver, then stop
            mark = os.environ.get(BOOTSTRAP_MARK)
            if mark:
                with contextlib.suppress(OSError):
                    open(mark, "a").close()
            raise SystemExit(1)

    def run(self, resolved: Resolved, trials: Sequence[int]) -> Iterator[tuple[int, dict, dict]]:
        from waiter_cli.runner.backends import one_campaign

        return one_campaign(self, resolved, trials)

    def run_jobs(self, jobs: Sequence[tuple[Resolved, int]]) -> Iterator[tuple[int, dict, dict]]:
        import multiprocessing

        from concurrent.futures.process import BrokenProcessPool

        from pebble import ProcessExpired, ProcessPool

        if not jobs:
            return
        n = max(1, min(self.workers, len(jobs)))
        if os.name == "posix":  # started now: starting it later would unblock SIGINT again
            from multiprocessing import resource_tracker

            self.tracker_started = resource_tracker._resource_tracker._fd is None
            resource_tracker.ensure_running()
        fd, self.mark = tempfile.mkstemp(prefix="waiter-spawn-", suffix=".mark")
        os.close(fd)
        os.unlink(self.mark)  # created again only by a worker that bootstraps into run_campaign
        os.environ[BOOTSTRAP_MARK] = self.mark  # the spawned workers inherit it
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
            except BrokenProcessPool as exc:  # the pool's failure, not this trial's: no row
                raise RunnerError(self._broken(exc)) from None
            except Exception as exc:  # e.g. an unpicklable result
                row = error_row(i, seed, "worker", f"{type(exc).__name__}: {exc}")
            yield j, row, artifacts

    def _broken(self, exc: BaseException) -> str:
        if self.mark and os.path.exists(self.mark):
            main = sys.modules.get("__main__")
            return UNGUARDED.format(script=getattr(main, "__file__", None) or "the main script")
        log = f"; see {self.log_path}" if self.log_path else ""
        return (f"the local backend's worker processes could not start (BrokenProcessPool: {exc}){log}; "
                "no trial was recorded for it: run the same command to resume")

    def close(self) -> None:
        """Stop the pool now: after ``run`` is exhausted nothing is left to wait for, and
        after an interrupt or an error the running trials are terminated (SIGTERM, which
        kills a worker at once, see ``init_worker``), not awaited. Then stop the resource
        tracker if this backend started it (else it lingers a moment after the driver
        exits, a process of the run outliving it). Safe to call again."""
        if self.pool is not None:
            self.pool.stop()
            self.pool.join()
            self.pool = None
        if self.mark is not None:
            if os.environ.get(BOOTSTRAP_MARK) == self.mark:
                del os.environ[BOOTSTRAP_MARK]
            with contextlib.suppress(OSError):
                os.unlink(self.mark)
            self.mark = None
        if self.tracker_started:
            import gc
            from multiprocessing import resource_tracker

            self.tracker_started = False
            gc.collect()  # the pool's semaphores unregister first (else the tracker warns of leaks)
            with contextlib.suppress(Exception):
                resource_tracker._resource_tracker._stop()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
