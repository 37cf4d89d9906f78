"""The wall time of ``waiter report DIR`` (a fresh process each time, as a user runs it) over a
thesis suite's results, e.g. the perception, navigation and navigation_scenarios campaigns
under both profiles plus manipulation; the target is <= 3 s.

    python benchmarks/report.py [DIR] [--repeat 5]

Without DIR it reports on ``results/``. The folder is copied first, so its report.md and
report.html are left as they were.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TARGET_S = 3.0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("dir", nargs="?", default="results", type=Path)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    folders = sorted(p.parent.name for p in args.dir.glob("**/campaign.yaml"))
    if not folders:
        sys.exit(f"{args.dir}: no campaign folders (run some campaigns first)")
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "results"
        shutil.copytree(args.dir, root, ignore=shutil.ignore_patterns("report.md", "report.html", "artifacts"))
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "waiter_cli", "report", str(root)], check=True, capture_output=True)
            times.append(time.perf_counter() - t0)
        size = (root / "report.html").stat().st_size / 1e6
    times.sort()
    median = times[len(times) // 2]
    print(f"waiter report over {len(folders)} campaign folders ({', '.join(folders)}):")
    print(f"  median {median:.2f} s, min {times[0]:.2f} s, max {times[-1]:.2f} s over {args.repeat} runs; "
          f"report.html {size:.1f} MB (images embedded)")
    print(f"  target <= {TARGET_S:.0f} s: {'met' if median <= TARGET_S else 'NOT met'}")


if __name__ == "__main__":
    main()
