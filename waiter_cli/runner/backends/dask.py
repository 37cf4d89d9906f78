"""The ``dask`` backend: trials as Dask tasks, on a ``LocalCluster`` started here or on a
running scheduler (``--scheduler tcp://HOST:PORT`` or ``DASK_SCHEDULER_ADDRESS``), e.g. one
whose workers are Slurm jobs (docs/cluster.md).

- One task per trial (of every variant of a sweep, all submitted at once), key
  ``waiter-<campaign fingerprint>-<trial:05d>``, ``pure=False``. Each
  task carries the campaign (resolved, with the contents of the kind's input files, pickled
  and compressed: a few kB, ~10 kB with a navigation map); a shared dependency task would be
  smaller but makes the scheduler keep every trial on the worker holding it.
- A task runs its trial in a child interpreter of the Dask worker (one per worker thread,
  :class:`~waiter_cli.runner.backends.subproc.TrialProcess`; on a LocalCluster started with
  the worker): a segfault, SIGKILL or timeout
  (``trial_timeout_s``) kills only the child and is an ``error`` row worded as ``local``
  words it; a kind with ``fresh_process`` gets a new child per trial; the child's fd 1/2 go
  to the campaign's worker.log. A Dask worker that dies mid-trial has its task retried
  elsewhere by the scheduler, and past ``allowed-failures`` the ``KilledWorker`` is an
  ``error`` row.
- Rows come back as tasks finish (``distributed.as_completed``): the driver commits each at
  once, so a lost worker or a killed driver loses no committed row, and resume is the
  driver's as with ``local``.
- ``close()`` (also on an interrupt) cancels the pending tasks, closes the client, and closes
  the LocalCluster if this backend started it (never an external scheduler).
"""

from __future__ import annotations

import asyncio
import logging
import os
import re
import threading
from collections.abc import Iterator, Sequence
from concurrent.futures import CancelledError

from waiter_cli.config.resolved import Resolved
from waiter_cli.errors import RunnerError, UserError

CONNECT_TIMEOUT_S = 5
CLOSE_TIMEOUT_S = 2
ADDRESS = re.compile(r"(?:(tcp|tls)://)?(\[[0-9A-Fa-f:]+\]|[A-Za-z0-9_.-]+):(\d{1,5})")

# on a worker: child processes not running a trial, and those running one by (run tag, trial, thread)
_lock = threading.Lock()
_idle: list = []
_running: dict[tuple[str, int], object] = {}


def check_address(address: str, source: str = "--scheduler") -> str:
    """``tcp://HOST:PORT`` (a bare ``HOST:PORT`` means tcp), or a UserError naming ``source``."""
    m = ADDRESS.fullmatch(address.strip())
    if m is None or not 0 < int(m.group(3)) < 65536:
        raise UserError(f"{source} {address!r}: expected a Dask scheduler address tcp://HOST:PORT")
    return address.strip() if m.group(1) else f"tcp://{address.strip()}"


def _take_child():
    from waiter_cli.runner.backends.subproc import TrialProcess

    with _lock:
        return _idle.pop() if _idle else TrialProcess()


def run_trial(payload: bytes, trial: int, seed: int, timeout: float, log_path: str | None,
              one_shot: bool, tag: str) -> tuple[dict, dict]:
    """The trial task: ``trial`` in a child process of this worker; (row, artifacts)."""
    proc = _take_child()
    key = (tag, trial, threading.get_ident())  # a sweep runs trial i of several variants at once
    _running[key] = proc
    try:
        result = proc.run(payload, trial, seed, timeout, log_path, one_shot)
    finally:
        _running.pop(key, None)
        with _lock:
            _idle.append(proc)
    if proc.aborted:  # killed by abort_trials, not by the trial: not a row; the scheduler drops the
        from distributed import Reschedule  # cancelled task, or runs it again if another client wants it

        proc.aborted = False
        raise Reschedule()
    return result


def abort_trials(tag: str) -> int:
    """Run on every worker by ``close()``: kill the child processes of this campaign's running
    trials (their tasks are cancelled), so the workers are free, or can shut down, at once."""
    n = 0
    for (t, *_), proc in list(_running.items()):
        if t == tag:
            proc.kill()
            n += 1
    return n


def dask_setup(worker) -> None:
    """Preload of the LocalCluster's workers. Ctrl-C reaches every process of the terminal's
    foreground group, and the driver alone handles it (cancels, closes the cluster), so the
    workers ignore SIGINT (no KeyboardInterrupt tracebacks from workers dying on their own).
    And one trial child per worker thread starts now, its imports overlapping the cluster's start."""
    import signal

    from waiter_cli.runner.backends.subproc import TrialProcess

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    for _ in range(getattr(worker.state, "nthreads", 1)):
        proc = TrialProcess()
        proc.start()
        with _lock:
            _idle.append(proc)


async def _handshake(address: str) -> None:
    from distributed.comm import connect

    comm = await connect(address, timeout=CONNECT_TIMEOUT_S)
    await comm.close()


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}".rstrip(": ")


class DaskBackend:
    def __init__(self, workers: int | None = None, log_path: str | None = None, fresh_process: bool = False,
                 scheduler: str | None = None, dashboard: bool = False, **_ignored):
        env = os.environ.get("DASK_SCHEDULER_ADDRESS", "").strip()
        if scheduler:
            self.address: str | None = check_address(scheduler, "--scheduler")
        elif env:
            self.address = check_address(env, "DASK_SCHEDULER_ADDRESS")
        else:
            self.address = None
        if dashboard and self.address:
            raise UserError("--dashboard: only for the LocalCluster waiter starts (an external scheduler "
                            "serves its own dashboard)")
        if dashboard:
            import importlib.util

            if importlib.util.find_spec("bokeh") is None:
                raise UserError("--dashboard: the Dask dashboard needs bokeh (pip install 'bokeh>=3.1')")
        self.workers = workers or os.cpu_count() or 1
        self.log_path = os.path.abspath(log_path) if log_path else None
        self.fresh_process = fresh_process
        self.dashboard = dashboard
        self.client = None
        self.cluster = None
        self.futures: list = []
        self.tag = ""
        if self.address:
            self._connect(self.address)  # an unreachable scheduler is one error line, before any trial

    def _connect(self, address: str) -> None:
        import socket

        from distributed import Client

        host, port = ADDRESS.fullmatch(address.split("://", 1)[1]).group(2, 3)
        problem = None
        try:  # a plain TCP connect first: quick and clear for a wrong host or port
            socket.create_connection((host.strip("[]"), int(port)), timeout=CONNECT_TIMEOUT_S).close()
        except OSError as exc:
            problem = f"cannot reach the Dask scheduler ({exc.strerror or type(exc).__name__})"
        if problem is None:
            try:  # then Dask's handshake, on a throw-away connection (a failed Client hangs in __del__)
                asyncio.run(asyncio.wait_for(_handshake(address), CONNECT_TIMEOUT_S))
                self.client = Client(address, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
            except (OSError, TimeoutError, asyncio.TimeoutError) as exc:
                problem = f"no Dask scheduler answered within {CONNECT_TIMEOUT_S} s ({_one_line(exc)})"
            except Exception as exc:  # something else listens there
                problem = f"what answers there is not a Dask scheduler ({_one_line(exc)[:200]})"
        if problem is not None:
            raise UserError(f"--scheduler {address}: {problem}")

    def start_local_cluster(self, n_workers: int) -> None:
        """A LocalCluster on 127.0.0.1: ``n_workers`` one-thread workers inside this process (a
        trial runs in a child process of its worker anyway, so worker processes would only add
        their start-up: 0.5-0.9 s against ~0.05 s), talking TCP."""
        from distributed import Client, LocalCluster

        from waiter_cli.runner.interrupts import sigint_blocked

        # the scheduler's HTTP server (health, metrics; the dashboard if asked) on a free local port;
        # processes born with SIGINT blocked (a Ctrl-C meanwhile reaches the driver once it is up),
        # then ignoring it (dask_setup)
        with sigint_blocked():
            self.cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=False, protocol="tcp",
                                        host="127.0.0.1",
                                        scheduler_port=0, dashboard_address="127.0.0.1:0",
                                        worker_dashboard_address=None, scheduler_kwargs={"dashboard": self.dashboard},
                                        silence_logs=logging.ERROR, memory_limit=0, preload=[__name__])
        self.client = Client(self.cluster, set_as_default=False)
        if self.dashboard:
            import sys

            print(f"dask dashboard: {self.cluster.dashboard_link}", file=sys.stderr)

    def run(self, resolved: Resolved, trials: Sequence[int]) -> Iterator[tuple[int, dict, dict]]:
        from waiter_cli.runner.backends import one_campaign

        return one_campaign(self, resolved, trials)

    def run_jobs(self, jobs: Sequence[tuple[Resolved, int]]) -> Iterator[tuple[int, dict, dict]]:
        from distributed import KilledWorker, as_completed

        from waiter_cli.runner.backends.subproc import make_payload
        from waiter_cli.runner.worker import error_row

        if not jobs:
            return
        if self.client is None:
            self.start_local_cluster(max(1, min(self.workers, len(jobs))))
        client = self.client
        self.tag = f"waiter-{os.getpid()}-{id(self):x}"  # this run's trials, for abort_trials
        payloads: dict[int, tuple[str, bytes]] = {}  # one per campaign, in every task of it (no shared dependency
        index = {}  # to pin tasks to one worker)
        for j, (resolved, i) in enumerate(jobs):
            if id(resolved) not in payloads:
                payloads[id(resolved)] = resolved.fingerprint(), make_payload(resolved)
            fp, payload = payloads[id(resolved)]
            c = resolved.campaign
            fut = client.submit(run_trial, payload, i, c.seed, c.trial_timeout_s, self.log_path, self.fresh_process,
                                self.tag, key=f"waiter-{fp}-{i:05d}", pure=False)
            index[fut.key] = j
            self.futures.append(fut)
        for fut in as_completed(self.futures, loop=client.loop):
            j = index[fut.key]
            resolved, i = jobs[j]
            seed = resolved.campaign.seed
            artifacts = {}
            try:
                row, artifacts = fut.result()
            except KilledWorker as exc:
                row = error_row(i, seed, "worker", f"dask worker died running the trial ({_one_line(exc)})")
            except CancelledError as exc:  # not by us (we cancel only in close): the scheduler is gone
                raise RunnerError(f"lost the Dask scheduler ({_one_line(exc)}); every finished trial is saved: "
                                  "run the same command to resume") from None
            except Exception as exc:  # e.g. a worker whose waiter cannot run the task
                if client.status != "running":  # the cluster's failure, not the trial's: no row
                    raise RunnerError(f"lost the Dask cluster ({_one_line(exc)}); every finished trial is saved: "
                                      "run the same command to resume") from None
                row = error_row(i, seed, "worker", _one_line(exc))
            fut.release()
            yield j, row, artifacts
        self.close()

    def close(self) -> None:
        """Cancel what is still pending; close the client, and the cluster if started here."""
        futures, self.futures = self.futures, []
        client, self.client = self.client, None
        cluster, self.cluster = self.cluster, None
        if client is not None:
            try:
                pending = [f for f in futures if f.status == "pending"]
                if pending and client.status == "running":
                    client.cancel(pending)  # nothing more starts; then kill the children of running trials
                    client.run(abort_trials, self.tag, on_error="return")
            except Exception:  # a scheduler already gone: nothing left to cancel
                pass
            try:
                client.close(timeout=CLOSE_TIMEOUT_S)
            except Exception:
                pass
        if cluster is not None:
            try:
                cluster.close(timeout=CLOSE_TIMEOUT_S)
            except Exception:
                pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
