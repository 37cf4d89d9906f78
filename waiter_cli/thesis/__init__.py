"""The thesis's published result tables (numbers only), for side-by-side comparison.

The ``tableN_*.csv`` files are package data of this package (shipped in the wheel)."""

from __future__ import annotations

import csv
from importlib import resources
from pathlib import Path

HERE = Path(__file__).parent


def table(name: str) -> list[dict]:
    """Rows of ``tableN_*.csv`` by its stem, e.g. ``table5_perception``."""
    with resources.files(__name__).joinpath(f"{name}.csv").open(newline="") as fh:
        return list(csv.DictReader(fh))


def configurations(name: str) -> dict[str, dict]:
    """A thesis table with one row per failure kind (Tables 6, 8, 9), by configuration in the CSV's
    order: ``{"tests", "pass", "fail", "failures": [(count, failure stage/reason), ...]}``. A row
    without ``failure_count`` (Table 8) counts its configuration's ``fail``; an empty reason is none."""
    out: dict[str, dict] = {}
    for r in table(name):
        c = out.setdefault(r["configuration"], {"tests": int(r["tests"]), "pass": int(r["pass"]),
                                                "fail": int(r["fail"]), "failures": []})
        reason = (r.get("failure_stage_reason") or "").strip()
        if reason:
            count = r.get("failure_count")
            c["failures"].append((int(count) if count not in (None, "") else c["fail"], reason))
    return out
