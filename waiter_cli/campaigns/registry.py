"""The one place where campaign kinds are registered (imported lazily, so the CLI starts fast)."""

from __future__ import annotations

import importlib

from waiter_cli.campaigns.base import CampaignKind

KINDS: dict[str, str] = {  # kind name -> the module holding its KIND (one line per kind)
    "integration": "waiter_cli.campaigns.integration.kind",
    "manipulation": "waiter_cli.campaigns.manipulation.kind",
    "navigation": "waiter_cli.campaigns.navigation.kind",
    "navigation_scenarios": "waiter_cli.campaigns.navigation.scenarios",
    "navigation_guests": "waiter_cli.campaigns.navigation.guests",
    "perception": "waiter_cli.campaigns.perception.kind",
    "selftest": "waiter_cli.campaigns.selftest.kind",
    "serving": "waiter_cli.campaigns.serving.kind",
}


def kind_names() -> list[str]:
    return sorted(KINDS)


def get_kind(name: str) -> CampaignKind:
    if name not in KINDS:
        raise KeyError(name)
    return importlib.import_module(KINDS[name]).KIND
