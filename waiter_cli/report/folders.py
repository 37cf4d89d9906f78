"""The campaign folders under a results folder, read for ``waiter report``: each is found by its
``campaign.yaml``; its summary.json, provenance.json and trials.csv are read when present."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import yaml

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
