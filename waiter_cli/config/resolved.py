"""A resolved campaign: everything a trial reads, validated, picklable, fingerprinted.

``waiter_cli.campaigns.loading.load_campaign`` builds it (it needs the campaign kinds);
this module only holds the data and the fingerprint, so the config layer stays a leaf.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pydantic import BaseModel

from waiter_cli.config.campaign import Campaign
from waiter_cli.config.scenario import Scenario
from waiter_cli.config.trays import tray_catalogue
from waiter_cli.config.world import World
from waiter_cli.version import __version__

# campaign fields that do not change a trial's row (more trials add rows; they change none)
NOT_FINGERPRINTED = ("trials", "trial_timeout_s", "keep_artifacts", "description")


def file_digest(path: Path) -> str:
    """sha256 of a file's bytes (first 16 hex digits)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


def scenario_key(ref: str | dict) -> str:
    return ref if isinstance(ref, str) else json.dumps(ref, sort_keys=True)


@dataclass
class Resolved:
    """Everything a trial needs, validated; picklable so workers receive it whole.

    ``inputs`` maps each file a trial reads besides the YAML (robot model, tray URDFs, the
    navigation map) to the digest of its contents, so editing one refuses a resume. A sweep's
    variant (``variant``) has the campaign name ``<sweep>/<variant>`` (its results folder)."""

    source: Path
    campaign: Campaign
    scenario: Scenario
    world: World
    params: BaseModel
    scenarios: dict[str, tuple[Scenario, World]] = field(default_factory=dict)
    inputs: dict[str, str] = field(default_factory=dict)
    # a variant of a sweep: {"sweep": its name, "variant": the folder name, "values": {key: value}}
    variant: dict[str, Any] | None = None
    # the trials the campaign file itself asks for, when --trials (or a suite) ran another count:
    # the report calls a run with fewer "partial" (not fingerprinted: more trials change no row)
    file_trials: int | None = None

    def all_scenarios(self) -> list[Scenario]:
        return [self.scenario] + [s for s, _ in self.scenarios.values()]

    def trays(self) -> dict[str, dict]:
        """The catalogue entries of every tray the campaign's scenarios use."""
        cat = tray_catalogue()
        names = sorted({s.tray.model for s in self.all_scenarios() if s.tray is not None})
        return {n: cat[n].model_dump(mode="json") for n in names if n in cat}

    def as_dict(self) -> dict[str, Any]:
        d = {
            "waiter_version": __version__,
            "campaign": self.campaign.model_dump(mode="json"),
            "params": self.params.model_dump(mode="json"),
            "scenario": self.scenario.model_dump(mode="json"),
            "world": self.world.model_dump(mode="json"),
        }
        if self.scenarios:
            d["scenarios"] = {k: {"scenario": s.model_dump(mode="json"), "world": w.model_dump(mode="json")}
                              for k, (s, w) in sorted(self.scenarios.items())}
        d["trays"] = self.trays()
        d["inputs"] = dict(sorted(self.inputs.items()))
        if self.variant is not None:
            d["sweep"] = self.variant
        if self.file_trials is not None and self.file_trials != self.campaign.trials:
            d["file_trials"] = self.file_trials
        return d

    def scenario_for(self, ref: str | dict) -> tuple[Scenario, World]:
        """A scenario the kind asked for at load time (see load_campaign's ``load``)."""
        try:
            return self.scenarios[scenario_key(ref)]
        except KeyError:
            raise KeyError(f"scenario {ref!r} was not resolved when the campaign was loaded") from None

    def fingerprint(self) -> str:
        """Hash of everything that decides the trials' rows: the resolved campaign, its
        scenarios and worlds, the tray catalogue entries and the contents of the robot model,
        tray and map files (trials count, timeout and description excluded)."""
        return fingerprint_of(self.as_dict())


def fingerprint_of(resolved: dict) -> str:
    """The fingerprint of a resolved campaign as :meth:`Resolved.as_dict` gives it (or as a
    results folder's campaign.yaml holds it): everything but the waiter version, the campaign
    file's own trial count and the campaign fields in ``NOT_FINGERPRINTED``."""
    d = {k: v for k, v in resolved.items() if k not in ("waiter_version", "file_trials")}
    d["campaign"] = {k: v for k, v in d["campaign"].items() if k not in NOT_FINGERPRINTED}
    return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]
