"""Ctrl-C and SIGTERM stop a campaign at once, keep every committed row, leave no process
behind, and running the same command again resumes (real subprocesses, real signals)."""

from __future__ import annotations

import csv
import os
import re
import signal
import sqlite3
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

from helpers import selftest_yaml

from waiter_cli.runner.store import read_rows

TRIALS = 8
MESSAGE = re.compile(r"interrupted: (\d+) of (\d+) trials saved; run the same command to resume")


def _rows(db: Path) -> list[dict]:
    try:
        return read_rows(db)
    except sqlite3.OperationalError:  # not created yet
        return []


def _marked(mark: str) -> list[str]:
    """Processes (pid: command line) whose environment carries ``mark``: the driver and
    everything it started, wherever they were reparented."""
    found = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit() or int(d.name) == os.getpid():
            continue
        try:
            if f"WAITER_TEST_MARK={mark}".encode() in (d / "environ").read_bytes().split(b"\0"):
                cmdline = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
                found.append(f"{d.name}: {cmdline}")
        except OSError:  # gone, or a zombie
            pass
    return found


def _no_process_left(mark: str, grace_s: float = 2.0) -> list[str]:
    deadline = time.time() + grace_s
    while (left := _marked(mark)) and time.time() < deadline:
        time.sleep(0.05)
    return left


def _executions(log: Path) -> list[int]:
    return [int(line.split()[1]) for line in log.read_text().splitlines()] if log.exists() else []


@pytest.mark.skipif(not Path("/proc/self/environ").exists(), reason="needs /proc")
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_stops_the_campaign_at_once_keeping_every_row_then_it_resumes(tmp_path, signum):
    log = tmp_path / "log.txt"
    f = tmp_path / "c.yaml"
    f.write_text(selftest_yaml(TRIALS, f"{{sleep_s: 1.5, log_file: '{log}'}}"))
    db = tmp_path / "out" / "st" / "trials.db"
    cmd = [sys.executable, "-m", "waiter_cli.cli", "run", "campaign", str(f), "--out", str(tmp_path / "out"),
           "--workers", "2"]
    mark = uuid.uuid4().hex
    env = {**os.environ, "WAITER_TEST_MARK": mark}
    err_path = tmp_path / "stderr.txt"
    with open(err_path, "w") as err:
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err, env=env, start_new_session=True)
        try:
            deadline = time.time() + 90
            while len(_rows(db)) < 2 and time.time() < deadline and proc.poll() is None:
                time.sleep(0.05)
            assert proc.poll() is None and len(_rows(db)) >= 2, err_path.read_text()
            t0 = time.time()
            if signum == signal.SIGINT:
                os.killpg(proc.pid, signum)  # as Ctrl-C does: the whole foreground group, workers too
            else:
                os.kill(proc.pid, signum)  # as kill(1) does: the driver alone
            code = proc.wait(timeout=10)
            took = time.time() - t0
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
    stderr = err_path.read_text()
    assert code == 128 + signum, stderr
    assert took < 3.0, f"took {took:.2f} s to stop"
    msg = MESSAGE.search(stderr)
    assert msg, stderr
    assert "leaked semaphore" not in stderr and "Traceback" not in stderr, stderr
    saved = read_rows(db)
    assert int(msg.group(1)) == len(saved) and int(msg.group(2)) == TRIALS
    assert 2 <= len(saved) < TRIALS
    assert _no_process_left(mark) == []
    with open(tmp_path / "out" / "st" / "trials.csv") as fh:  # the folder shows the rows so far
        assert sorted(int(r["trial"]) for r in csv.DictReader(fh)) == [r["trial"] for r in saved]

    before = len(_executions(log))
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert f"resuming: {len(saved)} of {TRIALS} trials already done" in res.stderr
    assert [r["trial"] for r in read_rows(db)] == list(range(TRIALS))
    again = _executions(log)[before:]  # only the missing trials ran, each once
    assert sorted(again) == sorted(set(range(TRIALS)) - {r["trial"] for r in saved})


POOL_UNDER_FIRE = """\
import os, signal, sys, threading, time
from waiter_cli.campaigns.loading import load_campaign
from waiter_cli.runner.backends.local import LocalBackend


def main():
    signal.signal(signal.SIGINT, lambda *_: None)  # this driver shrugs Ctrl-C off
    stop = threading.Event()

    def fire():  # Ctrl-C after Ctrl-C at the whole process group, workers included
        while not stop.is_set():
            os.killpg(0, signal.SIGINT)
            time.sleep(0.01)

    backend = LocalBackend(workers=2, fresh_process=True)  # a new worker per trial: many start-ups
    threading.Thread(target=fire, daemon=True).start()
    try:
        rows = [row for _, row, _ in backend.run(load_campaign(sys.argv[1]), range(6))]
    finally:
        stop.set()
        backend.close()
    print(" ".join(r["status"] for r in rows))


if __name__ == "__main__":
    main()
"""


def test_workers_never_see_the_terminals_ctrl_c_not_even_while_starting(tmp_path):
    """Ctrl-C goes to the whole foreground group; a worker still importing its modules must
    not die of it (a KeyboardInterrupt traceback, an error row): only the driver decides."""
    f = tmp_path / "c.yaml"
    f.write_text(selftest_yaml(6, f"{{sleep_s: 0, log_file: '{tmp_path / 'log.txt'}'}}"))
    script = tmp_path / "under_fire.py"
    script.write_text(POOL_UNDER_FIRE)
    res = subprocess.run([sys.executable, str(script), str(f)], capture_output=True, text=True, timeout=120,
                         start_new_session=True)
    assert res.returncode == 0, res.stderr
    assert "Traceback" not in res.stderr and "KeyboardInterrupt" not in res.stderr, res.stderr
    statuses = res.stdout.split()
    assert len(statuses) == 6 and set(statuses) <= {"pass", "fail"}, res.stdout
    assert sorted(_executions(tmp_path / "log.txt")) == list(range(6))


def test_the_first_signal_raises_only_where_armed_never_inside_a_commit():
    from waiter_cli.runner.interrupts import Stop, StopOnSignal

    before = signal.getsignal(signal.SIGINT)
    with StopOnSignal() as stop:  # not armed (opening the store, writing outputs): only recorded
        signal.raise_signal(signal.SIGINT)
        assert stop.signum == signal.SIGINT
        with pytest.raises(Stop):
            stop.arm()  # arming after the signal stops at once
    assert signal.getsignal(signal.SIGINT) is before

    committed = []
    with StopOnSignal() as stop:
        with pytest.raises(Stop):
            stop.arm()
            with stop.held():  # a commit: the signal waits for its end
                signal.raise_signal(signal.SIGINT)
                committed.append(1)
            committed.append(2)  # never reached
        signal.raise_signal(signal.SIGINT)  # still armed, but later signals are ignored
        stop.disarm()
    assert committed == [1] and stop.signum == signal.SIGINT

    with StopOnSignal() as stop:
        with pytest.raises(Stop):
            stop.arm()
            signal.raise_signal(signal.SIGINT)  # armed, not held: at once
            time.sleep(5)  # never reached
    assert signal.getsignal(signal.SIGINT) is before
