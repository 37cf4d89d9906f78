"""The one place where campaign kinds are registered (imported lazily, so the CLI starts fast)."""

from __future__ import annotations

import importlib

from waiter_cli.campaigns.base import CampaignKind

KINDS: dict[str, str] = {
    "navigation": "waiter_cli.campaigns.navigation", "navigation_scenarios": "waiter_cli.campaigns.navigation_scenarios",
    "manipulation": "waiter_cli.campaigns.manipulation",
    "perception": "waiter_cli.campaigns.perception",
    "selftest": "waiter_cli.campaigns.selftest",
}


def kind_names() -> list[str]:
    return sorted(KINDS)


def get_kind(name: str) -> CampaignKind:
    if name not in KINDS:
        raise KeyError(name)
    return importlib.import_module(KINDS[name]).KIND
