"""The backends behind one seam give the same rows: ``local`` with 1 and 2 workers, ``dask``
on a LocalCluster and on a real ``dask scheduler`` + ``dask worker`` pair (started here on
127.0.0.1, the worker in another folder than the driver); crashes and timeouts are error
rows; the driver's map reaches remote workers; interrupts and kills leave no process behind."""

from __future__ import annotations

import csv
import os
import shutil
import signal
import socket
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import yaml
import pytest

from helpers import rows_without_timing as rows, run, selftest_yaml

from waiter_cli.paths import REPO_ROOT



def selftest(write_yaml, trials=8, params="{crash_on: [3], raise_on: [5]}", timeout=60, name="st.yaml"):
    return write_yaml(name, selftest_yaml(trials, params, extra=f"trial_timeout_s: {timeout}\n"))


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def descendants(pid: int) -> list[int]:
    import psutil

    try:
        return [p.pid for p in psutil.Process(pid).children(recursive=True)]
    except psutil.NoSuchProcess:
        return []


def wait_gone(pids, timeout=10.0) -> list[int]:
    import psutil

    deadline = time.time() + timeout
    alive = list(pids)
    while alive and time.time() < deadline:
        alive = [p for p in alive if psutil.pid_exists(p) and psutil.Process(p).status() != psutil.STATUS_ZOMBIE]
        time.sleep(0.1)
    return alive


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory):
    """``dask scheduler`` + one ``dask worker`` (1 thread) on 127.0.0.1, the worker's cwd a
    folder of its own; yields the scheduler address and the folder of their logs; stops both."""
    from distributed import Client

    d = tmp_path_factory.mktemp("dask")
    (d / "worker_cwd").mkdir()
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = [shutil.which("dask")] if shutil.which("dask") else [sys.executable, "-m", "dask"]
    procs = []
    try:
        procs.append(subprocess.Popen([*dask, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                       "--no-dashboard"], stdout=subprocess.DEVNULL,
                                      stderr=open(d / "scheduler.log", "w"), start_new_session=True))
        procs.append(subprocess.Popen([*dask, "worker", address, "--nthreads", "1", "--nworkers", "1",
                                       "--no-dashboard", "--host", "127.0.0.1"], cwd=d / "worker_cwd",
                                      stdout=subprocess.DEVNULL, stderr=open(d / "worker.log", "w"),
                                      start_new_session=True))
        deadline = time.time() + 60
        while True:  # the scheduler takes a moment to listen
            try:
                client = Client(address, timeout=5, set_as_default=False)
                break
            except OSError:
                assert time.time() < deadline, (d / "scheduler.log").read_text()
                time.sleep(0.3)
        client.wait_for_workers(1, timeout=60)
        client.close()
        yield address, d
    finally:
        for p in reversed(procs):
            tree = descendants(p.pid)
            p.terminate()
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
            for pid in wait_gone(tree, timeout=5):
                os.kill(pid, signal.SIGKILL)


def test_same_rows_on_every_backend_with_crash_and_raise(tmp_path, write_yaml, scheduler):
    scheduler, _ = scheduler
    f = selftest(write_yaml)
    runs = {"local1": ["--workers", "1"], "local2": ["--workers", "2"],
            "cluster": ["--backend", "dask", "--workers", "2"],
            "external": ["--backend", "dask", "--scheduler", scheduler]}
    for out, args in runs.items():
        res = run(str(f), "--out", str(tmp_path / out), *args)
        assert res.exit_code == 3, (out, res.output)  # 3: trials ended in error (the crash and the raise)
    got = {out: rows(tmp_path / out / "st" / "trials.csv") for out in runs}
    assert got["local1"] == got["local2"] == got["cluster"] == got["external"]
    by_trial = {int(r["trial"]): r for r in got["external"]}
    assert by_trial[3]["status"] == "error" and by_trial[3]["failure_stage"] == "worker"
    assert by_trial[3]["failure_reason"] == "worker process died (exit code -9)"
    assert by_trial[5]["failure_stage"] == "exception" and "raised on purpose" in by_trial[5]["failure_reason"]
    assert {r["status"] for r in got["external"]} == {"pass", "fail", "error"}


def test_same_perception_rows_local_and_dask(tmp_path, scheduler):
    scheduler, logs = scheduler
    for out, args in (("local", ["--workers", "2"]), ("dask", ["--backend", "dask", "--scheduler", scheduler])):
        res = run("perception", "--trials", "2", "--out", str(tmp_path / out), *args)
        assert res.exit_code == 0, res.output
    a, b = (rows(tmp_path / o / "perception" / "trials.csv") for o in ("local", "dask"))
    assert a == b and [r["status"] for r in a] == ["pass", "pass"]
    assert (tmp_path / "dask" / "perception" / "artifacts" / "trial_0000.npz").is_file()
    # PyBullet's C-level prints went to the campaign's worker.log, not into the Dask worker's log
    assert "pybullet build time" in (tmp_path / "dask" / "perception" / "worker.log").read_text()
    assert "pybullet" not in (logs / "worker.log").read_text()


def test_remote_worker_drives_on_the_drivers_own_map(tmp_path, scheduler, monkeypatch):
    """A map in the driver's folder (goal blocked) is shipped with the campaign: the worker,
    in another folder, must not fall back to the shipped map (where the goal is free)."""
    scheduler, _ = scheduler
    maps = tmp_path / "scenarios" / "maps"
    maps.mkdir(parents=True)
    shutil.copy(REPO_ROOT / "scenarios/maps/cafe.yaml", maps)
    shutil.copy(REPO_ROOT / "scenarios/maps/cafe.json", maps)
    shutil.copy(REPO_ROOT / "scenarios/maps/cafe.points.npy", maps)  # shipped to the worker with the map
    head, body = (REPO_ROOT / "scenarios/maps/cafe.pgm").read_bytes().split(b"\n255\n", 1)
    w, h = map(int, head.split(b"\n")[-1].split())
    img = np.frombuffer(body, np.uint8).reshape(h, w).copy()
    ox, oy = yaml.safe_load((maps / "cafe.yaml").read_text())["origin"][:2]
    col, row = int((-0.13 - ox) / 0.05), h - 1 - int((0.0 - oy) / 0.05)  # the goal's cell (map frame)
    img[row - 8:row + 9, col - 9:col + 9] = 0  # occupied around the goal
    (maps / "cafe.pgm").write_bytes(head + b"\n255\n" + img.tobytes())
    monkeypatch.chdir(tmp_path)
    for out, args in (("local", ["--workers", "1"]), ("dask", ["--backend", "dask", "--scheduler", scheduler])):
        res = run("navigation", "--trials", "1", "--out", str(tmp_path / out), *args)
        assert res.exit_code in (0, 1), res.output
    a, b = (rows(tmp_path / o / "navigation" / "trials.csv") for o in ("local", "dask"))
    assert a == b
    assert (a[0]["status"], a[0]["failure_stage"]) == ("fail", "global_planner"), a[0]


def test_timeout_and_fresh_process_in_the_trial_child(write_yaml):
    from waiter_cli.campaigns.loading import load_campaign
    from waiter_cli.runner.backends.subproc import TrialProcess, make_payload

    payload = make_payload(load_campaign(str(selftest(write_yaml, params="{sleep_s: 0.0}"))))
    tp = TrialProcess()
    try:
        row, _ = tp.run(payload, 0, 11, 30.0, None)
        pid = tp.proc.pid
        assert row["status"] == "pass" and tp.run(payload, 1, 11, 30.0, None)[0]["trial"] == 1
        assert tp.proc.pid == pid  # kept for the next trial of the campaign
        tp.run(payload, 2, 11, 30.0, None, one_shot=True)
        assert tp.proc.pid != pid  # fresh_process kinds: a new child per trial (started at once)
        pid = tp.proc.pid
        assert tp.run(payload, 3, 11, 30.0, None, one_shot=True)[0]["trial"] == 3 and tp.proc.pid != pid
        tp.run(payload, 4, 11, 30.0, None)
        pid = tp.proc.pid
        other = make_payload(load_campaign(str(selftest(write_yaml, params="{fail_above: 0.01}", name="o.yaml"))))
        assert tp.run(other, 0, 11, 30.0, None)[0]["status"] == "fail"
        assert tp.proc.pid != pid  # another campaign: a new child, no state carried over
        slow = make_payload(load_campaign(str(selftest(write_yaml, params="{sleep_s: 30}", name="slow.yaml"))))
        t0 = time.monotonic()
        row, _ = tp.run(slow, 0, 11, 1.0, None)
        assert (row["status"], row["failure_stage"], row["failure_reason"]) == \
            ("error", "timeout", "trial exceeded 1 s")
        assert time.monotonic() - t0 < 10 and tp.proc is None
    finally:
        tp.stop()


def test_bad_backend_input_is_one_line_exit_2(write_yaml, tmp_path):
    f = str(selftest(write_yaml, trials=1))
    port = free_port()  # nothing listens there
    cases = {"unknown backend 'nope'": ["--backend", "nope"],
             "expected a Dask scheduler address tcp://HOST:PORT": ["--backend", "dask", "--scheduler", "localhost"],
             "cannot reach the Dask scheduler": ["--backend", "dask", "--scheduler", f"tcp://127.0.0.1:{port}"]}
    for message, args in cases.items():
        t0 = time.monotonic()
        res = run(f, "--out", str(tmp_path / "r"), *args)
        errors = [line for line in res.output.splitlines() if line.startswith("error:")]
        assert res.exit_code == 2 and len(errors) == 1 and message in errors[0], (args, res.output)
        assert time.monotonic() - t0 < 8, args


def _start(cmd, log: Path, n: int, timeout=90.0) -> subprocess.Popen:
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    deadline = time.time() + timeout
    while not (log.exists() and len(log.read_text().splitlines()) >= n):
        assert time.time() < deadline and proc.poll() is None, proc.stderr.read().decode() if proc.poll() else ""
        time.sleep(0.05)
    return proc


def test_interrupt_and_kill_leave_no_process_and_resume(tmp_path, write_yaml):
    """SIGINT: the LocalCluster and the trial children are gone within seconds (exit 130);
    SIGKILL of the whole group: the children notice and exit; a resume finishes the rest."""
    log = tmp_path / "log.txt"
    f = selftest(write_yaml, trials=6, params=f"{{log_file: '{log}', sleep_s: 30}}")
    cmd = [sys.executable, "-m", "waiter_cli", "run", "campaign", str(f), "--out", str(tmp_path), "--backend", "dask",
           "--workers", "2"]
    proc = _start(cmd, log, 2)  # two trials running (sleeping) in their children
    assert len({line.split()[2] for line in log.read_text().splitlines()}) == 2  # two trial children at once
    tree = descendants(proc.pid)
    t0 = time.monotonic()
    os.kill(proc.pid, signal.SIGINT)
    assert proc.wait(timeout=15) == 130
    assert time.monotonic() - t0 < 6, "interrupt took too long"
    assert not wait_gone(tree, timeout=5)

    log.unlink()
    f = selftest(write_yaml, trials=6, params=f"{{log_file: '{log}', sleep_s: 0.5}}")
    cmd[cmd.index("--out") + 1] = str(tmp_path / "k")
    proc = _start(cmd, log, 3)
    tree = descendants(proc.pid)
    db = tmp_path / "k" / "st" / "trials.db"
    time.sleep(0.6)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not wait_gone(tree, timeout=5)  # children in their own sessions: they saw their parent go
    con = sqlite3.connect(db)
    committed = {r[0] for r in con.execute("SELECT trial FROM trials")}
    con.close()
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert sorted(int(r["trial"]) for r in csv.DictReader(open(tmp_path / "k" / "st" / "trials.csv"))) == \
        list(range(6))
    runs = [int(line.split()[1]) for line in log.read_text().splitlines()]
    for t in committed:
        assert runs.count(t) == 1, (t, runs)
