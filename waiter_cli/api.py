"""The Python API, for notebooks and scripts (the CLI is a thin layer over the same calls).

    from waiter_cli import run_campaign, load_results

    info = run_campaign("perception", out="results", trials=5)   # writes results/perception/
    res = load_results("results/perception")
    res.rows                 # pandas DataFrame, one row per trial (trials.csv)
    res.summary["pass_rate"] # summary.json as a dict
    res.campaign["params"]   # the fully resolved campaign (campaign.yaml)
    res.exit_code            # what `waiter run campaign` would exit with (0 all met, 1, 3)
    run_sweep("sweep_nav_speed")  # {variant: Results}, every variant through one pool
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

    @property
    def exit_code(self) -> int | None:
        """0 every expectation met, 1 one not met, 3 trials in error (as the CLI); None if not judged."""
        return self.summary.get("exit_code")


def load_campaign(campaign: str | Path, *, trials: int | None = None, seed: int | None = None,
                  profile: str | None = None, expect: list[str] | None = None):
    """A campaign file (path, or a name in campaigns/) validated and resolved (``Resolved``);
    ``expect`` adds expectations to the file's."""
    from waiter_cli.campaigns.loading import load_campaign as _load

    return _load(str(campaign), trials=trials, seed=seed, profile=profile, expect=expect)


def run_campaign(campaign, out: str | Path = "results", *, trials: int | None = None, seed: int | None = None,
                 profile: str | None = None, expect: list[str] | None = None, workers: int | None = None,
                 fresh: bool = False, backend: str = "local", backend_options: dict | None = None,
                 on_row=None) -> Results:
    """Run (or resume) every trial of ``campaign`` (a name, a path or a ``Resolved``), write the
    complete results folder ``out/<name>/`` and judge its expectations (as the CLI does);
    returns the folder read back with :func:`load_results`. ``backend``: ``local`` or ``dask``
    (``backend_options``: e.g. ``{"scheduler": "tcp://host:8786"}``). ``on_row(row)`` is called
    as each trial finishes. Bad input raises ``waiter_cli.errors.UserError``; an interrupt
    ``waiter_cli.errors.Interrupted`` (finished trials kept)."""
    from waiter_cli.config.resolved import Resolved
    from waiter_cli.runner.driver import run_campaign as _run
    from waiter_cli.runner.suite import conclude

    resolved = campaign if isinstance(campaign, Resolved) else load_campaign(
        campaign, trials=trials, seed=seed, profile=profile, expect=expect)
    info = _run(resolved, Path(out), workers=workers, fresh=fresh, on_row=on_row, backend=backend,
                backend_options=backend_options)
    conclude(resolved, info)
    return load_results(info.out_dir)


def run_sweep(campaign: str | Path, out: str | Path = "results", *, trials: int | None = None,
              seed: int | None = None, profile: str | None = None, expect: list[str] | None = None,
              workers: int | None = None, fresh: bool = False, backend: str = "local",
              backend_options: dict | None = None) -> dict[str, Results]:
    """Run (or resume) every variant of the sweep in ``campaign`` (a file with ``sweep:``)
    through one backend, as ``waiter run campaign`` does; returns each variant's folder read
    back, by variant name (``out/<name>/<variant>/``). A file without a sweep raises UserError."""
    from waiter_cli.campaigns.loading import load_sweep
    from waiter_cli.errors import UserError
    from waiter_cli.runner.sweep import run_sweep as _run

    loaded = load_sweep(str(campaign), trials=trials, seed=seed, profile=profile, expect=expect)
    if loaded is None:
        raise UserError(f"{campaign}: not a sweep (no sweep:); use run_campaign")
    outcomes, _, _ = _run(loaded, Path(out), workers=workers, fresh=fresh, backend=backend,
                          backend_options=backend_options)
    return {o.resolved.variant["variant"]: load_results(o.info.out_dir) for o in outcomes}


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
