"""Parameters of the ``serving`` kind: the integration kind's (profiles ``default`` and
``thesis``, the same tree and skills) with the drinks and the shift.

* ``drinks.limits`` -- the carry respects the load (default profile): the base's linear
  acceleration (the navigator's ``acc_x``, the straight drives' ramps) capped at
  :func:`waiter_cli.integration.spill.load_acceleration_limit` (``drinks.safety``) and its
  angular acceleration at that over ``drinks.lever_m`` (the cups' distance ahead of the base
  centre when held). The ``thesis`` profile keeps its own move_base accelerations (the thesis
  carried no drinks): its method under the same load, beside the default.
* ``drinks.fail_on_spill`` -- a delivery with a spill or a tipped cup fails (stage ``spill``).
* a configuration's ``orders`` -- the guest tables of a shift, in order (empty: one delivery
  to ``place.table``, Table 9's tree); ``shift.retries`` extra tries of a failed step.
"""

from __future__ import annotations

import copy
from typing import Any, Literal

from pydantic import Field

from waiter_cli.campaigns.configurations import check_worlds, with_overrides
from waiter_cli.campaigns.integration.params import MANIPULATION_OVERRIDES
from waiter_cli.campaigns.integration.params import PROFILES as INTEGRATION_PROFILES
from waiter_cli.campaigns.integration.params import IntegrationConfiguration, IntegrationParams
from waiter_cli.campaigns.perception.params import configuration_pipelines
from waiter_cli.config.base import Strict
from waiter_cli.config.loader import deep_merge
from waiter_cli.manipulation.params import profile_dict as manipulation_profile


class ServingConfiguration(IntegrationConfiguration):
    orders: list[str] = Field(default_factory=list, description="a shift: the guest tables served in order "
                              "(empty: one delivery to params.place.table)")


class DrinkParams(Strict):
    limits: bool = Field(True, description="cap the carry's accelerations by what the load allows")
    safety: float = Field(0.4, gt=0, le=1.0, description="share of the quasi-static spill acceleration allowed")
    lever_m: float = Field(0.6, gt=0, description="the cups' distance from the base centre (angular limit)")
    zeta: float | None = Field(None, gt=0, lt=1, description="slosh damping ratio (None: Miles's viscous estimate)")
    shaper: Literal["zvd", "off"] = Field("zvd", description="the carry's base commands shaped against the "
                                          "cups' slosh mode (integration/shaper.py)")
    fail_on_spill: bool = Field(True, description="a spill or a tipped cup fails the delivery")
    sample_s: float = Field(0.05, gt=0, description="slosh samples for the artifacts (simulated s)")


class ShiftParams(Strict):
    retries: int = Field(1, ge=0, le=3, description="extra tries of a failed pick or drive (after a re-look)")


class ServingParams(IntegrationParams):
    configurations: list[ServingConfiguration]
    drinks: DrinkParams = DrinkParams()
    shift: ShiftParams = ShiftParams()


DEFAULT_CONFIGURATIONS = [
    {"name": "cafe", "scenario": "serving", "trials": 20},
    {"name": "shift", "scenario": "serving_shift", "trials": 10,
     "orders": ["serving_table", "guest_table_1", "guest_table_2"]},
]

PROFILES: dict[str, dict[str, Any]] = {
    "default": copy.deepcopy(INTEGRATION_PROFILES["default"]),
    "thesis": deep_merge(copy.deepcopy(INTEGRATION_PROFILES["thesis"]), {"drinks": {"limits": False, "shaper": "off"}}),
}


def make_params(profile: str, overrides: dict[str, Any], load) -> ServingParams:
    """As ``integration``'s: the profile, its manipulation profile, what integration's tree changes
    in it (``MANIPULATION_OVERRIDES``: the thesis's hard-coded handles, a Pick that answers success,
    the fixed GoToTable goal in front of the serving table), the campaign's ``params``."""
    base = deep_merge(copy.deepcopy(PROFILES[profile]), {"manipulation": manipulation_profile(profile),
                                                         "configurations": DEFAULT_CONFIGURATIONS})
    base = deep_merge(base, copy.deepcopy(MANIPULATION_OVERRIDES.get(profile, {})))
    params = ServingParams.model_validate(with_overrides(base, overrides))
    check_worlds(params.configurations, load, "serving", params.place.table)
    for c in params.configurations:
        if c.orders:
            scen, world = load(c.scenario)  # its world is checked above, with every configuration's
            tables = set(world.tables()) | {o.name for o in scen.extra_objects}
            for table in c.orders:
                if table not in tables:
                    from waiter_cli.campaigns.base import ParamError

                    raise ParamError(("params", "configurations", params.configurations.index(c), "orders"),
                                     f"no table {table!r} in the world of configuration {c.name!r}")
    pipelines = configuration_pipelines(params.configurations, profile, load,
                                        deep_merge({"readings": {"k": 3}}, params.perception_overrides))
    return params.model_copy(update={"pipelines": pipelines})
