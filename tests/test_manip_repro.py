"""Same seed -> identical manipulation rows, each trial in its own fresh process
(OMPL's RNG is seeded per process), as the campaign runs them."""

from __future__ import annotations

import json
import subprocess
import sys

CAMPAIGN = """\
name: mr
kind: manipulation
scenario: cafe_manipulation
trials: 1
seed: 31
params:
  configurations:
    - name: Tray1
      scenario: {extends: cafe_manipulation, sensors: {camera: {width: 320, height: 240}}}
      trials: 1
"""


def test_same_seed_same_row_in_fresh_processes(write_yaml):
    f = write_yaml("mr.yaml", CAMPAIGN)
    rows = []
    for _ in range(2):
        res = subprocess.run([sys.executable, "-m", "waiter_cli", "run", "trial", str(f), "--trial", "0"],
                             capture_output=True, text=True, timeout=300)
        assert res.returncode == 0, res.stderr
        rows.append({k: v for k, v in json.loads(res.stdout).items() if not k.endswith("_s")})
    assert rows[0] == rows[1]
    assert rows[0]["status"] in ("pass", "fail")
    assert rows[0]["configuration"] == "Tray1"
