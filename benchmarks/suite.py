"""Wall time of a whole suite (default: ``waiter run suite thesis`` with 2 workers), per
campaign and in total, with each campaign's trials, pass/fail/error and exit code.

    python benchmarks/suite.py [--suite thesis] [--workers 2] [--trials N] [--out DIR]

Runs fresh into a temporary folder unless ``--out`` is given (then it resumes what is there).
Several minutes for ``thesis`` on two cores.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from waiter_cli.runner.suite import load_suite, run_suite, suite_code


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--suite", default="thesis")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--trials", type=int, default=None)
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    loaded = load_suite(args.suite, trials=args.trials)
    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp)
        t0 = time.perf_counter()
        outcomes, report = run_suite(loaded, out, workers=args.workers)
        total = time.perf_counter() - t0
        print(f"suite {loaded.suite.name}, {args.workers} workers, {loaded.total_trials} trials:")
        for o in outcomes:
            s = o.info.summary if o.info is not None else {}
            n = o.resolved.campaign.trials
            print(f"  {o.name:<28s} {n:3d} trials {o.wall_s:7.1f} s ({o.wall_s / n:5.2f} s/trial)  "
                  f"{s.get('pass')} pass {s.get('fail')} fail {s.get('error')} error  "
                  f"expectations {sum(c.met for c in o.checks)}/{len(o.checks)} met  exit {o.code}")
            for c in o.checks:
                if not c.met:
                    print(f"      not met: {c.expectation.text}: {c.note} (measured {c.measured})")
        print(f"  {'total (with the report)':<28s} {loaded.total_trials:3d} trials {total:7.1f} s; "
              f"suite exit code {suite_code(outcomes)}")


if __name__ == "__main__":
    main()
