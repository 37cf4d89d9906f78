"""Helpers several test files share: a selftest campaign, the CLI in-process, rows without timings."""

from __future__ import annotations

import csv
from pathlib import Path

from typer.testing import CliRunner

from waiter_cli.cli import app


def cli(*args):
    """``waiter ARGS...`` in-process (Typer's runner); paths may be Path objects."""
    return CliRunner().invoke(app, [str(a) for a in args])


def run(*args):
    """``waiter run campaign ARGS...`` in-process."""
    return cli("run", "campaign", *args)


def rows_without_timing(path: Path) -> list[dict]:
    """A trials.csv's rows without the timing columns (they end in ``_s``), as strings."""
    with open(path) as fh:
        return [{k: v for k, v in r.items() if not k.endswith("_s")} for r in csv.DictReader(fh)]


def selftest_yaml(trials: int, params: str = "{}", name: str = "st", extra: str = "") -> str:
    """A robot-free ``selftest`` campaign (seed 11) with ``params`` (YAML flow mapping text);
    ``extra``: more top-level lines, e.g. ``trial_timeout_s: 5`` or a ``sweep:``."""
    return (f"name: {name}\nkind: selftest\nscenario: {{world: cafe, tray: null}}\ntrials: {trials}\nseed: 11\n"
            f"params: {params}\n{extra}")
