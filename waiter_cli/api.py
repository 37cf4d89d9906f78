"""The Python API, for notebooks and scripts (the CLI is a thin layer over the same calls).

    from waiter_cli import run_campaign, load_results

    info = run_campaign("perception", out="results", trials=5)   # writes results/perception/
    res = load_results("results/perception")
    res.rows                 # pandas DataFrame, one row per trial (trials.csv)
    res.summary["pass_rate"] # summary.json as a dict
    res.campaign["params"]   # the fully resolved campaign (campaign.yaml)
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any


@dataclass
class Results:
    """A results folder read back: the rows, the summary and the resolved campaign."""

    folder: Path
    rows: Any  # pandas.DataFrame
    summary: dict
    campaign: dict


def load_campaign(campaign: str | Path, *, trials: int | None = None, seed: int | None = None,
                  profile: str | None = None):
    """A campaign file (path, or a name in campaigns/) validated and resolved (``Resolved``)."""
    from waiter_cli.campaigns.loading import load_campaign as _load

    return _load(str(campaign), trials=trials, seed=seed, profile=profile)


def run_campaign(campaign, out: str | Path = "results", *, trials: int | None = None, seed: int | None = None,
                 profile: str | None = None, workers: int | None = None, fresh: bool = False,
                 on_row=None) -> Results:
    """Run (or resume) every trial of ``campaign`` (a name, a path or a ``Resolved``) and write
    the complete results folder ``out/<name>/``; returns it read back with :func:`load_results`.
    ``on_row(row)`` is called as each trial finishes. Bad input raises ``waiter_cli.errors.UserError``."""
    from waiter_cli.config.resolved import Resolved
    from waiter_cli.runner.driver import run_campaign as _run

    resolved = campaign if isinstance(campaign, Resolved) else load_campaign(
        campaign, trials=trials, seed=seed, profile=profile)
    info = _run(resolved, Path(out), workers=workers, fresh=fresh, on_row=on_row)
    return load_results(info.out_dir)


def load_results(folder: str | Path) -> Results:
    """Read a results folder written by a campaign (``trials.csv``, ``summary.json``, ``campaign.yaml``)."""
    import json

    import pandas as pd
    import yaml

    from waiter_cli.errors import UserError

    folder = Path(folder)
    missing = [n for n in ("trials.csv", "summary.json", "campaign.yaml") if not (folder / n).is_file()]
    if missing:
        raise UserError(f"{folder}: not a campaign results folder (missing {', '.join(missing)})")
    rows = pd.read_csv(folder / "trials.csv", keep_default_na=False, na_values=[""])
    summary = json.loads((folder / "summary.json").read_text())
    campaign = yaml.safe_load((folder / "campaign.yaml").read_text())
    return Results(folder, rows, summary, campaign)
