"""The one rule for campaigns made of several configurations (Table 6's trays, Table 8's cases).

A campaign lists its configurations in order, each with a scenario and a trial count;
trial i runs the configuration whose range contains i (the first ``trials`` trials the
first configuration, and so on); trials past the last range start again from the first.

Which configurations a campaign runs (:func:`own_configurations`): the ones it lists; if it
lists none, the kind's default list when the campaign's scenario is the kind's default
scenario (or it names none), else one configuration, named after the campaign's scenario,
running every trial on it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from pydantic import Field

from waiter_cli.config.base import Strict
from waiter_cli.config.campaign import EVERY_TRIAL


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


def own_configurations(params: dict[str, Any], scenario_ref: str | dict[str, Any] | None, scenario_name: str,
                       is_default: bool) -> dict[str, Any]:
    """``params`` with the configurations the campaign runs when it gives none: unchanged if
    it lists ``configurations`` or ``is_default`` (its scenario is the kind's default one, or it
    names none: the kind's default list applies), else one configuration ``scenario_name`` on
    ``scenario_ref`` (the campaign's scenario as written, resolved like it)."""
    if "configurations" in params or is_default or scenario_ref is None:
        return params
    return {**params, "configurations": [{"name": scenario_name, "scenario": scenario_ref, "trials": EVERY_TRIAL}]}


def check_worlds(configurations: Sequence[Configuration], load, kind: str, place_table: str | None = None) -> None:
    """What a kind's trials need of every configuration's scenario (resolved with ``load``),
    checked when the campaign is loaded: a tray (``kind`` picks it) and, if given, the table
    ``place_table`` (integration's ``params.place.table``) in its world. A ParamError names
    the field: the configuration's scenario (the campaign's for its own configuration)."""
    from waiter_cli.campaigns.base import ParamError

    own = len(configurations) == 1 and configurations[0].trials == EVERY_TRIAL
    for i, c in enumerate(configurations):
        scen, world = load(c.scenario)
        where = ("scenario",) if own else ("params", "configurations", i, "scenario")
        if scen.tray is None:
            raise ParamError(where, f"scenario {scen.name!r} has no tray (a {kind} trial picks one up)")
        table = getattr(c, "place_table", "") or place_table  # a configuration's own, else the campaign's
        if table is not None and table not in world.tables():
            field = ("params", "configurations", i, "place_table") if getattr(c, "place_table", "") else \
                ("params", "place", "table")
            raise ParamError(field, f"no table {table!r} in world {world.name!r} of configuration {c.name!r} "
                             f"(its tables: {', '.join(world.tables()) or 'none'})")
