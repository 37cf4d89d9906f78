"""The runner's promises: reproducible rows, errors as rows, crash-safe resume."""

from __future__ import annotations

import csv
import os
import signal
import sqlite3
import subprocess
import sys
import time

from helpers import rows_without_timing, run, selftest_yaml



def campaign(write_yaml, trials=6, params="{}", name="c.yaml"):
    return write_yaml(name, selftest_yaml(trials, params))


def test_same_seed_same_rows_any_worker_count(tmp_path, write_yaml):
    f = campaign(write_yaml, trials=6)
    for out, workers in (("a", "1"), ("b", "2"), ("c", "2")):
        res = run(str(f), "--out", str(tmp_path / out), "--workers", workers)
        assert res.exit_code == 0, res.output
    a, b, c = (rows_without_timing(tmp_path / o / "st" / "trials.csv") for o in "abc")
    assert a == b == c
    assert [r["trial"] for r in a] == [str(i) for i in range(6)]
    assert {"wall_s", "compute_s"} <= set(csv.DictReader(open(tmp_path / "a/st/trials.csv")).fieldnames)


def test_seed_changes_rows(tmp_path, write_yaml):
    f = campaign(write_yaml, trials=3)
    run(str(f), "--out", str(tmp_path / "a"))
    run(str(f), "--out", str(tmp_path / "b"), "--seed", "12")
    a, b = (rows_without_timing(tmp_path / o / "st" / "trials.csv") for o in "ab")
    assert [r["draw_a"] for r in a] != [r["draw_a"] for r in b]


def test_raise_and_worker_death_become_error_rows(tmp_path, write_yaml):
    f = campaign(write_yaml, trials=5, params="{raise_on: [1], crash_on: [3]}")
    res = run(str(f), "--out", str(tmp_path), "--workers", "2")
    assert res.exit_code == 3, res.output  # every trial finished, two of them in error
    rows = {int(r["trial"]): r for r in csv.DictReader(open(tmp_path / "st" / "trials.csv"))}
    assert sorted(rows) == [0, 1, 2, 3, 4]
    assert rows[1]["status"] == "error" and "raised on purpose" in rows[1]["failure_reason"]
    assert rows[3]["status"] == "error" and rows[3]["failure_stage"] == "worker"
    assert "died" in rows[3]["failure_reason"]
    assert all(rows[i]["status"] in ("pass", "fail") for i in (0, 2, 4))


def test_resume_skips_finished_trials(tmp_path, write_yaml):
    log = tmp_path / "log.txt"
    f = campaign(write_yaml, trials=3, params=f"{{log_file: '{log}'}}")
    assert run(str(f), "--out", str(tmp_path)).exit_code == 0
    res = run(str(f), "--out", str(tmp_path), "--trials", "5")
    assert res.exit_code == 0, res.output
    assert "3 resumed" in res.output
    executed = [int(line.split()[1]) for line in log.read_text().split("\n") if line]
    assert sorted(executed) == [0, 1, 2, 3, 4]
    assert len(list(csv.DictReader(open(tmp_path / "st" / "trials.csv")))) == 5


def test_changed_campaign_is_refused_unless_fresh(tmp_path, write_yaml):
    f = campaign(write_yaml, trials=2)
    assert run(str(f), "--out", str(tmp_path)).exit_code == 0
    f.write_text(selftest_yaml(2, "{fail_above: 0.1}"))
    res = run(str(f), "--out", str(tmp_path))
    assert res.exit_code == 2 and "--fresh" in res.output
    res = run(str(f), "--out", str(tmp_path), "--fresh")
    assert res.exit_code == 0, res.output
    assert "0 resumed" in res.output


def test_sigkill_mid_campaign_then_resume(tmp_path, write_yaml):
    log = tmp_path / "log.txt"
    f = campaign(write_yaml, trials=12, params=f"{{log_file: '{log}', sleep_s: 0.25}}")
    db = tmp_path / "st" / "trials.db"
    cmd = [sys.executable, "-m", "waiter_cli", "run", "campaign", str(f), "--out", str(tmp_path), "--workers", "2"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 60
    done_at_kill: set[int] = set()
    while time.time() < deadline:
        if db.exists():
            try:
                con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
                done_at_kill = {r[0] for r in con.execute("SELECT trial FROM trials")}
                con.close()
            except sqlite3.OperationalError:
                pass
        if len(done_at_kill) >= 3:
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    con = sqlite3.connect(db)
    committed = {r[0] for r in con.execute("SELECT trial FROM trials")}
    con.close()
    assert 3 <= len(committed) < 12
    assert done_at_kill <= committed
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    rows = list(csv.DictReader(open(tmp_path / "st" / "trials.csv")))
    assert sorted(int(r["trial"]) for r in rows) == list(range(12))
    # every trial ran, and none committed before the kill ran again after it
    all_runs = [int(line.split()[1]) for line in log.read_text().splitlines()]
    assert set(all_runs) == set(range(12))
    for t in committed:
        assert all_runs.count(t) == 1, (t, all_runs)
