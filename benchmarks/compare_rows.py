"""Compare two results folders' trials.csv on every non-timing column (timings end in ``_s``).

    python benchmarks/compare_rows.py BEFORE_DIR AFTER_DIR [campaign ...]

Prints, per campaign, "identical" or the columns and trials that differ; exits 1 on a difference.
Used to check that a refactoring changed no row (seed 2026, the shipped campaigns).
"""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd


def compare(before: Path, after: Path) -> list[str]:
    a, b = pd.read_csv(before, keep_default_na=False), pd.read_csv(after, keep_default_na=False)
    problems = []
    cols_a = [c for c in a.columns if not c.endswith("_s")]
    cols_b = [c for c in b.columns if not c.endswith("_s")]
    if set(cols_a) != set(cols_b):
        problems.append(f"columns differ: only before {sorted(set(cols_a) - set(cols_b))}, "
                        f"only after {sorted(set(cols_b) - set(cols_a))}")
    if len(a) != len(b):
        problems.append(f"{len(a)} rows before, {len(b)} after")
    for c in cols_a:
        if c not in b.columns:
            continue
        diff = [int(t) for t, x, y in zip(a["trial"], a[c].astype(str), b[c].astype(str)) if x != y]
        if diff:
            problems.append(f"{c}: trials {diff[:10]}{' ...' if len(diff) > 10 else ''}")
    return problems


def main(argv: list[str]) -> int:
    before, after = Path(argv[0]), Path(argv[1])
    names = argv[2:] or sorted(p.parent.name for p in after.glob("*/trials.csv"))
    bad = 0
    for name in names:
        problems = compare(before / name / "trials.csv", after / name / "trials.csv")
        print(f"{name}: " + ("identical non-timing columns" if not problems else "; ".join(problems)))
        bad += bool(problems)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
