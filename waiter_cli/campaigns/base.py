"""What a campaign kind is: how to run one trial, and how to tabulate and plot its rows.

The runner knows nothing of robots; it calls these hooks. A kind module creates one
``CampaignKind`` instance named ``KIND`` and is listed in ``registry.py``.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel

from waiter_cli.config.resolved import Resolved
from waiter_cli.report.table import Block, Bullets, Paragraph, Table

STATUSES = ("pass", "fail", "error")


@dataclass
class TrialContext:
    """One trial's identity and its random streams; everything random flows from here."""

    trial: int
    seed: int
    resolved: Resolved
    gui: bool = False

    @property
    def params(self) -> BaseModel:
        return self.resolved.params

    def rng(self, stream: str) -> np.random.Generator:
        """An independent generator per named noise source (camera, lidar, placement, ...):
        SeedSequence([campaign seed, trial, crc32(stream)]), so adding a source shifts no other."""
        return np.random.default_rng(np.random.SeedSequence([self.seed, self.trial, zlib.crc32(stream.encode())]))

    def stream_seed(self, stream: str) -> int:
        """A 31-bit integer seed for libraries that take one (e.g. OMPL)."""
        return int(self.rng(stream).integers(1, 2**31 - 1))


@dataclass
class TrialResult:
    status: str
    metrics: dict[str, Any] = field(default_factory=dict)
    failure_stage: str = ""
    failure_reason: str = ""
    artifacts: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self):
        if self.status not in STATUSES:
            raise ValueError(f"status must be one of {STATUSES}, got {self.status!r}")


class ParamError(ValueError):
    """A mistake in a campaign's ``params`` found by a kind (e.g. a table its world lacks):
    ``loc`` is the field's path in the campaign file (``("params", "place", "table")``), so the
    one-line error names its line and the field."""

    def __init__(self, loc: tuple, message: str):
        super().__init__(message)
        self.loc = tuple(loc)


class CampaignKind:
    """Base class of campaign kinds; override the hooks."""

    name: str = ""
    description: str = ""
    profiles: tuple[str, ...] = ("default",)
    default_profile: str = "default"
    fresh_process: bool = False  # True: one process per trial (e.g. OMPL's global RNG)
    params_model: type[BaseModel] | None = None
    # the metrics a sweep's comparison shows (box plots, medians); empty: the numeric
    # non-timing columns whose medians differ between variants
    key_metrics: tuple[str, ...] = ()
    # kinds whose trials run ``params.configurations``: the scenario their default list is
    # for (a campaign without configurations on another scenario runs that scenario alone;
    # see configurations.own_configurations); None: the kind runs the campaign's scenario
    default_scenario: str | None = None
    # parameters validated only together (a name -> dotted keys under ``params``): a sweep that
    # varies some of a group without the rest is warned (config/sweep.py: coupled_warnings)
    coupled: dict[str, tuple[str, ...]] = {}

    def make_params(self, profile: str, overrides: dict[str, Any], scenario=None, load=None) -> BaseModel:
        """The kind's validated parameters: the profile, then the campaign's ``params`` on top.
        ``scenario`` (the resolved Scenario) lets a kind adapt to known object models;
        ``load(ref) -> (Scenario, World)`` resolves further scenarios (e.g. one per
        configuration) so they are validated up front, fingerprinted, and available to trials
        through ``ctx.resolved.scenario_for(ref)``."""
        if self.params_model is None:
            raise NotImplementedError
        return self.params_model.model_validate(overrides)

    def input_files(self, params: BaseModel, resolved: Resolved) -> dict[str, Path]:
        """Files a trial reads besides the YAML and the robot/tray models (label -> path), e.g.
        the navigation map; their contents enter the fingerprint."""
        return {}

    def run_trial(self, ctx: TrialContext) -> TrialResult:
        raise NotImplementedError

    def tables(self, rows: list[dict], resolved: dict) -> list[Block]:
        """The thesis-style table(s): the document of table.md, table.tex and tables.json."""
        return generic_table(rows)

    def terminal_table(self, rows: list[dict], resolved: dict) -> list[Block]:
        """What the CLI prints at the end (one screen); the full document by default."""
        return self.tables(rows, resolved)

    def plots(self, rows: list[dict], out_dir: Path, resolved: dict, artifacts_dir: Path) -> list[Path]:
        return []

    def summary(self, rows: list[dict]) -> dict[str, Any]:
        return {}


def generic_table(rows: list[dict]) -> list[Block]:
    """Trials and their pass / fail / error counts."""
    counts = [sum(r["status"] == s for r in rows) for s in STATUSES]
    return [Table(["trials", *STATUSES], [[len(rows), *counts]])]


def failed_trials(rows: list[dict]) -> list[Block]:
    """A "Failed trials:" paragraph and a bullet per trial that did not pass (nothing if all passed)."""
    fails = [r for r in rows if r["status"] != "pass"]
    if not fails:
        return []
    return [Paragraph("Failed trials:"),
            Bullets([f"trial {r['trial']}: {r['failure_stage']}: {r['failure_reason']}" for r in fails])]
