"""Faults of the runner, not of trials (issue 24): a pool that cannot start its workers, a
damaged trials.db, two runs into one folder, processes outliving an interrupt, a smaller
--trials, an interrupted suite. Real runner, real subprocesses, real files and signals."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
import uuid
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from helpers import cli, rows_without_timing, run, selftest_yaml
from test_interrupt import _executions, _marked, _rows

from waiter_cli.errors import RunnerError
from waiter_cli.runner.store import ResultsStore, read_rows

WAITER = [sys.executable, "-m", "waiter_cli.cli"]
SCRIPT = """\
from waiter_cli import run_campaign

{indent}res = run_campaign("perception", out={out!r}, trials=2, workers=2)
{indent}print(" ".join(res.rows.status))
"""


def _script(tmp_path: Path, guarded: bool) -> subprocess.CompletedProcess:
    body = SCRIPT.format(out=str(tmp_path / "res"), indent="    " if guarded else "")
    if guarded:
        body = body.replace("\n    res =", '\nif __name__ == "__main__":\n    res =', 1)
    path = tmp_path / ("guarded.py" if guarded else "unguarded.py")
    path.write_text(body)
    return subprocess.run([sys.executable, str(path)], capture_output=True, text=True, timeout=300, cwd=tmp_path)


def test_a_script_without_a_main_guard_stops_in_one_line_and_stores_no_rows(tmp_path):
    res = _script(tmp_path, guarded=False)
    assert res.returncode != 0
    last = res.stderr.strip().splitlines()[-1]
    assert last.startswith("waiter_cli.errors.RunnerError: ") and 'if __name__ == "__main__":' in last, res.stderr
    assert "unguarded.py" in last
    assert res.stderr.count("Traceback") == 1, res.stderr  # the workers stop quietly; only the script's own
    assert _rows(tmp_path / "res" / "perception" / "trials.db") == []

    res = _script(tmp_path, guarded=True)  # the same folder: nothing to skip, both trials run
    assert res.returncode == 0, res.stderr
    assert len(res.stdout.split()) == 2 and set(res.stdout.split()) <= {"pass", "fail"}, res.stdout
    assert [r["trial"] for r in read_rows(tmp_path / "res" / "perception" / "trials.db")] == [0, 1]


def test_workers_that_cannot_start_are_a_runner_error_not_error_rows(tmp_path):
    from waiter_cli.campaigns.loading import load_campaign
    from waiter_cli.runner.backends.local import LocalBackend

    f = tmp_path / "c.yaml"
    f.write_text(selftest_yaml(2))
    backend = LocalBackend(workers=1, log_path=str(tmp_path / "missing" / "worker.log"))  # init_worker fails
    try:
        with pytest.raises(RunnerError, match="worker processes could not start .*BrokenProcessPool"):
            list(backend.run(load_campaign(str(f)), range(2)))
    finally:
        backend.close()


def test_rows_of_a_broken_pool_stored_by_earlier_versions_run_again(tmp_path):
    log = tmp_path / "log.txt"
    f = tmp_path / "c.yaml"
    f.write_text(selftest_yaml(3, f"{{log_file: '{log}'}}"))
    out = tmp_path / "out"
    assert run(f, "--out", out, "--workers", "1").exit_code == 0
    assert sorted(_executions(log)) == [0, 1, 2]
    db = out / "st" / "trials.db"
    good = read_rows(db)[1]
    with ResultsStore(db) as store:  # what waiter stored before: the pool's failure as trial 1's row
        store.add({**good, "status": "error", "failure_stage": "worker",
                   "failure_reason": "BrokenProcessPool: All workers expired"})
    res = run(f, "--out", out, "--workers", "1")
    assert res.exit_code == 0, res.output
    assert "(2 resumed)" in res.stdout
    assert sorted(_executions(log)) == [0, 1, 1, 2]  # trial 1 ran again, alone
    assert read_rows(db)[1]["status"] == good["status"] != "error"


def _damage(db: Path, how: str) -> None:
    for extra in (Path(f"{db}-wal"), Path(f"{db}-shm")):
        extra.unlink(missing_ok=True)
    if how == "truncated":
        os.truncate(db, db.stat().st_size // 2)
    else:
        with open(db, "r+b") as fh:
            fh.write(b"this is not sqlite at all")


@pytest.mark.parametrize("how", ["truncated", "garbage header"])
def test_a_damaged_trials_db_is_rebuilt_from_trials_csv(tmp_path, how):
    f = tmp_path / "c.yaml"
    f.write_text(selftest_yaml(3, name="st"))
    out = tmp_path / "out"
    assert run(f, "--out", out, "--trials", "2", "--workers", "1").exit_code == 0
    folder = out / "st"
    before = rows_without_timing(folder / "trials.csv")
    _damage(folder / "trials.db", how)
    res = subprocess.run([*WAITER, "run", "campaign", str(f), "--out", str(out), "--workers", "1"],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    warning = [line for line in res.stderr.splitlines() if line.startswith("warning:")]
    assert len(warning) == 1 and "trials.db: damaged" in warning[0] and "rebuilt from trials.csv (2 trials)" in \
        warning[0], res.stderr
    assert "Traceback" not in res.stderr
    assert "(2 resumed)" in res.stdout  # the rebuilt rows count as done; trial 2 runs
    assert rows_without_timing(folder / "trials.csv")[:2] == before
    assert [r["trial"] for r in read_rows(folder / "trials.db")] == [0, 1, 2]
    assert (folder / "trials.db.damaged").exists()
    rep = cli("report", out)
    assert rep.exit_code == 0, rep.output


def test_a_damaged_trials_db_without_its_csv_is_one_line_and_exit_2(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text(selftest_yaml(2))
    out = tmp_path / "out"
    assert run(f, "--out", out, "--workers", "1").exit_code == 0
    _damage(out / "st" / "trials.db", "garbage header")
    (out / "st" / "trials.csv").unlink()
    res = subprocess.run([*WAITER, "run", "campaign", str(f), "--out", str(out)], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 2
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith(f"error: {out / 'st' / 'trials.db'}: damaged (file is not a "
                                                   "database)") and "--fresh" in lines[0], res.stderr
    with pytest.raises(Exception, match="damaged"):  # readers name the file too
        read_rows(out / "st" / "trials.db")
    assert cli("report", out).exit_code == 0
    assert subprocess.run([*WAITER, "run", "campaign", str(f), "--out", str(out), "--fresh"], capture_output=True,
                          timeout=120).returncode == 0


def test_a_second_run_into_a_busy_folder_is_refused_naming_the_holder(tmp_path):
    cmd = [*WAITER, "run", "campaign", "perception", "--trials", "2", "--workers", "1", "--out", str(tmp_path)]
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    results = [(p.pid, *p.communicate(timeout=300), p.returncode) for p in procs]
    codes = sorted(r[3] for r in results)
    assert codes == [0, 2], results
    winner = next(r for r in results if r[3] == 0)
    loser = next(r for r in results if r[3] == 2)
    line = [x for x in loser[2].splitlines() if x.strip()]
    assert line == [f"error: {tmp_path / 'perception'}: another waiter run (pid {winner[0]}) is writing here; "
                    "wait for it or choose another --out"], loser[2]
    assert "(0 resumed)" in winner[1] and len(read_rows(tmp_path / "perception" / "trials.db")) == 2


def test_a_killed_run_leaves_no_stale_lock(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text(selftest_yaml(4, "{sleep_s: 1.0}"))
    out = tmp_path / "out"
    cmd = [*WAITER, "run", "campaign", str(f), "--out", str(out), "--workers", "1"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 60
    while not _rows(out / "st" / "trials.db") and time.time() < deadline:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)  # no cleanup at all
    proc.wait()
    assert (out / "st" / ".lock").exists()
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert [r["trial"] for r in read_rows(out / "st" / "trials.db")] == [0, 1, 2, 3]


def _state(pid: str) -> str:
    """The /proc state of ``pid`` (R, S, Z, ...), '' once it is gone."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return ""


@pytest.mark.skipif(not Path("/proc/self/environ").exists(), reason="needs /proc")
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_no_process_of_an_interrupted_campaign_outlives_it(tmp_path, signum):
    """Checked the moment the driver has exited, with no grace period: the pool's workers and
    multiprocessing's resource tracker are gone too."""
    mark = uuid.uuid4().hex
    env = {**os.environ, "WAITER_TEST_MARK": mark}
    cmd = [*WAITER, "run", "campaign", "perception", "--trials", "6", "--workers", "2", "--out", str(tmp_path)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env, start_new_session=True)
    try:
        deadline = time.time() + 240
        while not _rows(tmp_path / "perception" / "trials.db") and time.time() < deadline and proc.poll() is None:
            time.sleep(0.05)
        assert proc.poll() is None, proc.stderr.read().decode()
        children = _marked(mark)
        assert any("resource_tracker" in c for c in children) and any("spawn_main" in c for c in children), children
        pids = [c.split(":")[0] for c in children if not c.startswith(f"{proc.pid}:")]
        os.killpg(proc.pid, signum) if signum == signal.SIGINT else os.kill(proc.pid, signum)
        _, err = proc.communicate(timeout=60)
        left = _marked(mark) + [f"{p} {_state(p)}" for p in pids if _state(p)]  # a zombie counts too
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 128 + signum, err.decode()
    assert left == [], left
    assert "leaked semaphore" not in err.decode() and "Traceback" not in err.decode(), err.decode()


def test_a_smaller_trials_keeps_every_finished_trial_in_the_outputs(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text(selftest_yaml(6))
    out = tmp_path / "out"
    assert run(f, "--out", out, "--workers", "2").exit_code == 0
    before = rows_without_timing(out / "st" / "trials.csv")
    res = run(f, "--out", out, "--trials", "3", "--workers", "2")
    assert res.exit_code == 0, res.output
    assert "of 6 trials (3 resumed)" in res.stdout
    assert rows_without_timing(out / "st" / "trials.csv") == before
    summary = json.loads((out / "st" / "summary.json").read_text())
    assert (summary["trials"], summary["finished"], summary["requested"]) == (6, 6, 3)
    assert summary["pass"] + summary["fail"] == 6
    res = run(f, "--out", out, "--trials", "8", "--workers", "2")  # a larger one still adds trials
    assert "of 8 trials (6 resumed)" in res.stdout
    summary = json.loads((out / "st" / "summary.json").read_text())
    assert (summary["trials"], summary["finished"], "requested" in summary) == (8, 8, False)


def test_an_interrupted_suite_writes_suite_json_and_junit_with_the_finished_trials(tmp_path):
    d = tmp_path / "suites"
    d.mkdir()
    for name in ("a", "b"):
        (d / f"{name}.yaml").write_text(selftest_yaml(6, "{sleep_s: 0.6}", name=name))
    (d / "tiny.yaml").write_text("name: tiny\ncampaigns:\n  - a.yaml\n  - b.yaml\n")
    out, junit = tmp_path / "res", tmp_path / "j.xml"
    cmd = [*WAITER, "run", "suite", str(d / "tiny.yaml"), "--out", str(out), "--workers", "1", "--junit", str(junit)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    try:
        deadline = time.time() + 90
        while len(_rows(out / "a" / "trials.db")) < 2 and time.time() < deadline and proc.poll() is None:
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 130, err.decode()
    saved = read_rows(out / "a" / "trials.db")
    assert 2 <= len(saved) < 6
    doc = json.loads((out / "suite.json").read_text())
    assert doc["interrupted"] is True and doc["exit_code"] == 130
    a, b = doc["campaigns"]
    assert (a["campaign"], a["pass"] + a["fail"], a["exit_code"]) == ("a", len(saved), 130)
    assert a["problem"].startswith("interrupted:") and b["problem"] == "not run: the suite was interrupted"
    suites = ET.parse(junit).getroot().findall("testsuite")
    assert [s.get("name") for s in suites] == ["a", "b"]
    trials = [c.get("name") for c in suites[0].findall("testcase") if c.get("name").startswith("trial_")]
    assert trials == [f"trial_{r['trial']:04d}" for r in saved]
    assert [e.get("type") for s in suites for e in s.iter("error")] == ["interrupted", "interrupted"]
