"""trials.db: SQLite in WAL mode, one row per finished trial, one transaction per row.

The driver process alone writes it; it is the source of truth for resuming. A damaged
file (:func:`damage`) is never opened for writing: the driver rebuilds it from the folder's
trials.csv (:func:`rebuild_from_csv`) or refuses the folder in one line.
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

    def discard(self, trials: list[int]) -> None:
        """Forget these trials (rows that are not results, see ``worker.is_runner_failure``)."""
        with self.db:
            self.db.executemany("DELETE FROM trials WHERE trial=?", [(t,) for t in trials])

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
    """Rows of a trials.db without touching its journal mode (for report and readers). A
    damaged file is a UserError naming it (sqlite3.OperationalError if it cannot be opened)."""
    from waiter_cli.errors import UserError

    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        return [json.loads(r[0]) for r in db.execute("SELECT row FROM trials ORDER BY trial")]
    except sqlite3.OperationalError:
        raise
    except sqlite3.DatabaseError as exc:
        raise UserError(f"{path}: damaged ({exc}); run the campaign again to rebuild it from trials.csv, "
                        "or with --fresh") from None
    finally:
        db.close()


def damage(path: Path) -> str | None:
    """Why the trials.db at ``path`` cannot be read (SQLite's own words), or None if it reads
    (or does not exist). Only reads (opened as the store opens it, so that an intact file
    whose WAL must be recovered is not taken for a damaged one); a busy file is not damaged."""
    path = Path(path)
    if not path.exists():
        return None
    try:
        db = sqlite3.connect(path)
        try:
            check = db.execute("PRAGMA quick_check").fetchall()
            if not db.execute("SELECT name FROM sqlite_master").fetchall():
                return None  # an empty file: the store creates its tables
            db.execute("SELECT count(*) FROM meta").fetchone()
            for (blob,) in db.execute("SELECT row FROM trials"):
                json.loads(blob)
        finally:
            db.close()
    except sqlite3.OperationalError as exc:
        if "locked" in str(exc) or "busy" in str(exc):
            return None
        return str(exc) or type(exc).__name__
    except (sqlite3.DatabaseError, ValueError) as exc:
        return str(exc) or type(exc).__name__
    if check != [("ok",)]:
        return "; ".join(str(c[0]) for c in check[:2])
    return None


def _cell(text: str):
    """A trials.csv cell back as the row held it: empty -> None, numbers, booleans, text."""
    import ast

    if text == "":
        return None
    if text in ("True", "False"):
        return text == "True"
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    if text[:1] in "[{(":
        try:
            return ast.literal_eval(text)
        except (ValueError, SyntaxError):
            pass
    return text


def csv_rows(path: Path) -> list[dict]:
    """The rows of a trials.csv (raises OSError, ValueError or KeyError if it is not one)."""
    import csv

    with open(path, newline="") as fh:
        rows = [{k: _cell(v) for k, v in r.items()} for r in csv.DictReader(fh)]
    for r in rows:
        if not isinstance(r["trial"], int) or r["status"] not in ("pass", "fail", "error"):
            raise ValueError(f"row {r['trial']!r}: not a trial row")
    return rows


def rebuild_from_csv(path: Path, csv_path: Path, fingerprint: str) -> int:
    """Move the damaged ``path`` (and its -wal/-shm) aside as ``trials.db.damaged`` and write a
    new trials.db holding the rows of ``csv_path`` under ``fingerprint``; returns the row count."""
    import os

    path = Path(path)
    rows = csv_rows(csv_path)
    for suffix in ("", "-wal", "-shm"):
        old = Path(f"{path}{suffix}")
        if old.exists():
            os.replace(old, Path(f"{path}.damaged{suffix}"))
    with ResultsStore(path) as store:
        store.db.execute("BEGIN")
        for r in rows:
            store.db.execute("INSERT OR REPLACE INTO trials VALUES (?, ?, ?)",
                             (r["trial"], r["status"], json.dumps(r, allow_nan=True)))
        store.db.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", ("fingerprint", fingerprint))
        store.db.execute("COMMIT")
    return len(rows)
