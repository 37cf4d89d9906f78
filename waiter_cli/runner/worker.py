"""Running one trial: in a pool worker or in-process. Returns a plain row dict."""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import time
import traceback

from waiter_cli.campaigns.base import TrialContext, TrialResult

BASE_COLUMNS = ("trial", "seed", "status", "failure_stage", "failure_reason", "wall_s")


def init_worker(log_path: str | None) -> None:
    """Pool initializer: send the C libraries' prints (PyBullet, OMPL) to a log file, at the
    file-descriptor level, so they never tear the driver's progress bar.

    Signals: the terminal's Ctrl-C reaches every process of the foreground group, but only
    the driver decides to stop, so a worker ignores SIGINT. SIGTERM (how the pool stops a
    worker: an interrupt, a trial timeout) kills at once, even inside a long C call (OMPL,
    PyBullet); a worker holds nothing that needs cleaning up (the driver owns the pool's
    semaphores and commits the rows)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if hasattr(signal, "pthread_sigmask"):  # born with SIGINT blocked (interrupts.sigint_blocked)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    target = log_path or os.devnull
    fd = os.open(target, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
    sys.stdout.flush()
    sys.stderr.flush()
    os.dup2(fd, 1)
    os.dup2(fd, 2)
    os.close(fd)


@contextlib.contextmanager
def quiet_fds(enabled: bool = True):
    """Silence fd 1 and 2 for the duration (for in-process trials)."""
    if not enabled:
        yield
        return
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        os.dup2(null, 2)
        yield
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for f in (*saved, null):
            os.close(f)


def make_row(trial: int, seed: int, result: TrialResult, wall_s: float) -> dict:
    row = {"trial": trial, "seed": seed, "status": result.status, "failure_stage": result.failure_stage,
           "failure_reason": result.failure_reason, "wall_s": round(wall_s, 4)}
    for key, value in result.metrics.items():
        if key in row:
            raise ValueError(f"metric {key!r} clashes with a base column")
        row[key] = value
    return row


def error_row(trial: int, seed: int, stage: str, reason: str, wall_s: float = 0.0) -> dict:
    return make_row(trial, seed, TrialResult("error", {}, stage, reason), wall_s)


RUNNER_FAILURES = ("BrokenProcessPool",)  # reasons that name the runner's failure, not the trial's


def is_runner_failure(row: dict) -> bool:
    """An ``error`` row that earlier waiter versions stored when the *pool* broke (its workers
    could not start): not a measurement of the trial, so a resume runs the trial again."""
    reason = str(row.get("failure_reason") or "")
    return (row.get("status") == "error" and row.get("failure_stage") == "worker"
            and any(reason.startswith(f) for f in RUNNER_FAILURES))


def run_one(resolved, trial: int, gui: bool = False, record: bool | None = None) -> tuple[dict, dict]:
    """Run trial ``trial``; never raises for the trial's own exceptions (they become an error row).
    ``record``: its motion in the artifacts (``sim.recorder``); default: every trial is recorded
    (it only reads the simulator, under 1 % of the CPU), and the recording is returned for the
    kept trials (``keep_artifacts``) and for every trial that did not pass, so a failure can be
    watched (``waiter replay``)."""
    from waiter_cli.campaigns.registry import get_kind
    from waiter_cli.sim.recorder import recording

    seed = resolved.campaign.seed
    kind = get_kind(resolved.campaign.kind)
    from waiter_cli.sim.world import SIMULATED

    t0, c0 = time.perf_counter(), time.process_time()
    SIMULATED[0] = 0.0
    try:
        with recording(True if record is None else record) as rec:
            result = kind.run_trial(TrialContext(trial, seed, resolved, gui=gui))
        if record or trial < resolved.campaign.keep_artifacts or result.status != "pass":
            result.artifacts = {**result.artifacts, **rec.arrays()}
        # every kind's rows: simulated seconds (the kind's own figure if it has one, else every
        # SimWorld's physics steps) and the trial process's CPU seconds (timing columns, ``_s``)
        result.metrics.setdefault("sim_time_s", round(SIMULATED[0], 3))
        result.metrics.setdefault("trial_cpu_s", round(time.process_time() - c0, 3))
    except Exception as exc:  # a trial's failure to run is data, not a crash of the campaign
        tb = traceback.extract_tb(exc.__traceback__)
        where = f" at {os.path.basename(tb[-1].filename)}:{tb[-1].lineno}" if tb else ""
        msg = f"{type(exc).__name__}: {exc}{where}".replace("\n", " ")
        return error_row(trial, seed, "exception", msg, time.perf_counter() - t0), {}
    return make_row(trial, seed, result, time.perf_counter() - t0), result.artifacts
