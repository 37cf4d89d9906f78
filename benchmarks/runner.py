"""Runner overhead per trial (pool, pickling, SQLite commit) with the robot-free selftest kind,
and the wall time of ``waiter --help``.

    python benchmarks/runner.py [--trials 400]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from waiter_cli.campaigns.loading import load_campaign
from waiter_cli.runner.driver import run_campaign

CAMPAIGN = "name: bench\nkind: selftest\nscenario: {{world: cafe, tray: null}}\ntrials: {n}\nseed: 1\n"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=400)
    args = ap.parse_args()
    t = []
    for _ in range(5):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "waiter_cli", "--help"], capture_output=True, check=True)
        t.append(time.perf_counter() - t0)
    print(f"waiter --help: median {sorted(t)[2] * 1000:.0f} ms over 5 runs")
    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "bench.yaml"
        f.write_text(CAMPAIGN.format(n=args.trials))
        resolved = load_campaign(str(f))
        for workers in (1, 2):
            t0 = time.perf_counter()
            run_campaign(resolved, Path(tmp) / f"out{workers}", workers=workers)
            wall = time.perf_counter() - t0
            print(f"workers={workers}: {args.trials} trials in {wall:.2f} s -> "
                  f"{wall / args.trials * 1000:.2f} ms per trial (pool start included)")


if __name__ == "__main__":
    main()
