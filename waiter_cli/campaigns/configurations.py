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
