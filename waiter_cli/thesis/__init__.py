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
