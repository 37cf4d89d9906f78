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


# The thesis's failure kinds (free text in table6/table9) as waiter's ``failure_kind`` words
# (waiter_cli.campaigns.failure_kinds.KINDS), by a phrase each contains.
_KIND_PHRASES = (
    ("collision with tray handles", "handle_collision"), ("collision of the manipulator with tray handles",
                                                          "handle_collision"),
    ("cartesian path", "cartesian_path"), ("unequal movement", "unequal_arms"),
    ("place stage: tray collided", "place_collision"), ("approach) motion planning", "approach_planning"),
    ("place operation failed", "place_failed"),
)


def failure_kind(text: str) -> str:
    """The thesis's free-text failure kind as one word (``other`` if none matches)."""
    t = (text or "").lower()
    return next((kind for words, kind in _KIND_PHRASES if words in t), "other")
