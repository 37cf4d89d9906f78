"""trials.db: SQLite in WAL mode, one row per finished trial, one transaction per row.

The driver process alone writes it; it is the source of truth for resuming.
"""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS trials (
    trial INTEGER PRIMARY KEY,
    status TEXT NOT NULL,
    row TEXT NOT NULL
);
"""


class ResultsStore:
    def __init__(self, path: Path):
        self.path = Path(path)
        self.db = sqlite3.connect(self.path, isolation_level=None)
        self.db.execute("PRAGMA journal_mode=WAL")
        self.db.execute("PRAGMA synchronous=NORMAL")
        self.db.executescript(SCHEMA)

    def close(self) -> None:
        self.db.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def get_meta(self, key: str) -> str | None:
        r = self.db.execute("SELECT value FROM meta WHERE key=?", (key,)).fetchone()
        return r[0] if r else None

    def set_meta(self, key: str, value: str) -> None:
        with self.db:
            self.db.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", (key, value))

    def done(self) -> set[int]:
        return {r[0] for r in self.db.execute("SELECT trial FROM trials")}

    def add(self, row: dict) -> None:
        """Commit one finished trial (its own transaction)."""
        blob = json.dumps(row, allow_nan=True)
        self.db.execute("BEGIN")
        self.db.execute("INSERT OR REPLACE INTO trials VALUES (?, ?, ?)", (row["trial"], row["status"], blob))
        self.db.execute("COMMIT")

    def rows(self) -> list[dict]:
        return [json.loads(r[0]) for r in self.db.execute("SELECT row FROM trials ORDER BY trial")]


def read_rows(path: Path) -> list[dict]:
    """Rows of a trials.db without touching its journal mode (for report and readers)."""
    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        return [json.loads(r[0]) for r in db.execute("SELECT row FROM trials ORDER BY trial")]
    finally:
        db.close()
