"""The thesis's published result tables (numbers only), for side-by-side comparison."""

from __future__ import annotations

import csv
from pathlib import Path

HERE = Path(__file__).parent


def table(name: str) -> list[dict]:
    """Rows of ``tableN_*.csv`` by its stem, e.g. ``table5_perception``."""
    with open(HERE / f"{name}.csv", newline="") as fh:
        return list(csv.DictReader(fh))
