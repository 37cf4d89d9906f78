"""The one rule for campaigns made of several configurations (Table 6's trays, Table 8's cases).

A campaign lists its configurations in order, each with a scenario and a trial count;
trial i runs the configuration whose range contains i (the first ``trials`` trials the
first configuration, and so on); trials past the last range start again from the first.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from pydantic import Field

from waiter_cli.config.base import Strict


class Configuration(Strict):
    name: str = Field(description="row label, e.g. Tray1 or 'Goal too close to the wall'")
    scenario: str | dict[str, Any] = Field(description="scenario name/path or inline mapping")
    trials: int = Field(ge=1, description="trials of this configuration")


def configuration_for(configurations: Sequence[Configuration], trial: int) -> tuple[Configuration, int]:
    """(configuration, index within it) of campaign trial ``trial``."""
    total = sum(c.trials for c in configurations)
    i = trial % total
    for c in configurations:
        if i < c.trials:
            return c, i
        i -= c.trials
    raise AssertionError("unreachable: i < total")


def total_trials(configurations: Sequence[Configuration]) -> int:
    return sum(c.trials for c in configurations)


def with_overrides(base: dict[str, Any], overrides: dict[str, Any]) -> dict[str, Any]:
    """A kind's profile ``base`` with a campaign's ``params`` on top: mappings merge key by key,
    but a campaign's ``configurations`` replace the default list, and ``pipelines`` (filled
    in from the configurations) is not the user's to give."""
    from waiter_cli.config.loader import deep_merge

    merged = deep_merge(base, {k: v for k, v in overrides.items() if k != "pipelines"})
    if "configurations" in overrides:
        merged["configurations"] = overrides["configurations"]
    return merged
