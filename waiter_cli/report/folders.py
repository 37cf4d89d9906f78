"""The campaign folders under a results folder, read for ``waiter report``: each is found by its
``campaign.yaml``; its summary.json, provenance.json and trials.csv are read when present."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import yaml

from waiter_cli.config.campaign import EVERY_TRIAL

_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


@dataclass
class Campaign:
    path: Path  # the folder
    rel: Path  # the folder relative to the report's root
    resolved: dict = field(repr=False)

    @property
    def campaign(self) -> dict:
        return self.resolved.get("campaign") or {}

    @property
    def name(self) -> str:
        return str(self.campaign.get("name") or self.path.name)

    @property
    def kind(self) -> str:
        return str(self.campaign.get("kind") or "")

    @property
    def profile(self) -> str:
        return str(self.campaign.get("profile") or "")

    def _json(self, name: str) -> dict | None:
        p = self.path / name
        try:
            return json.loads(p.read_text()) if p.exists() else None
        except (OSError, ValueError):
            return None

    @cached_property
    def summary(self) -> dict | None:
        return self._json("summary.json")

    @cached_property
    def provenance(self) -> dict | None:
        return self._json("provenance.json")

    @cached_property
    def tables(self) -> dict | None:
        return self._json("tables.json")

    @cached_property
    def rows(self) -> list[dict]:
        """trials.csv as dicts of strings (empty when there is none)."""
        p = self.path / "trials.csv"
        if not p.exists():
            return []
        with open(p, newline="") as fh:
            return list(csv.DictReader(fh))

    def column(self, key: str, where=None) -> list[str]:
        return [r.get(key, "") for r in self.rows if where is None or where(r)]

    @property
    def configurations(self) -> dict[str, int]:
        """The campaign's configurations and their trial counts (campaign.yaml's resolved
        ``params.configurations``), in order; {} for a kind without configurations."""
        confs = (self.resolved.get("params") or {}).get("configurations") or []
        return {str(c["name"]): int(c.get("trials") or 0) for c in confs if isinstance(c, dict) and "name" in c}

    @property
    def configurations_run(self) -> list[str]:
        """The configurations with at least one trial in trials.csv, in the campaign's order."""
        seen = {r.get("configuration") for r in self.rows}
        return [name for name in self.configurations if name in seen] + \
            sorted(str(n) for n in seen - set(self.configurations) - {None, ""})

    @property
    def full_trials(self) -> int | None:
        """The campaign's full trial count: the sum of its configurations' trials, else (no
        configurations, or its own one running every trial) the trials the campaign file asks for
        (``file_trials`` in campaign.yaml, written when --trials or a suite ran another count),
        else those planned (summary.json, else campaign.yaml)."""
        if self.configurations and max(self.configurations.values()) < EVERY_TRIAL:
            return sum(self.configurations.values())
        planned = self.resolved.get("file_trials") or (self.summary or {}).get("trials", self.campaign.get("trials"))
        return int(planned) if isinstance(planned, (int, float)) else None

    @property
    def partial(self) -> str | None:
        """``"partial (k of n trials)"`` when fewer trials finished than the campaign's full count, else None."""
        k = (self.summary or {}).get("finished", len(self.rows))
        n = self.full_trials
        return f"partial ({k} of {n} trials)" if isinstance(k, int) and n is not None and k < n else None


def load_campaign(d: Path, root: Path) -> Campaign | None:
    try:
        resolved = yaml.load((d / "campaign.yaml").read_text(), Loader=_LOADER)
    except (OSError, yaml.YAMLError):
        return None
    if not isinstance(resolved, dict) or not isinstance(resolved.get("campaign"), dict):
        return None
    return Campaign(d, d.relative_to(root), resolved)


def find_campaigns(root: Path) -> list[Campaign]:
    """Every folder under ``root`` with a campaign.yaml holding a ``campaign`` mapping, by path."""
    root = Path(root)
    found = (load_campaign(p.parent, root) for p in sorted(root.glob("**/campaign.yaml")))
    return [c for c in found if c is not None]
