"""Parameters of the ``manipulation`` kind: the pick/place parameters (a manipulation
profile), the configurations (Tray1, Tray2) and each configuration's perception pipeline."""

from __future__ import annotations

from typing import Any

from pydantic import Field

from waiter_cli.campaigns.configurations import Configuration, check_worlds, with_overrides
from waiter_cli.campaigns.manipulation.workspace import WorkspaceSampling
from waiter_cli.campaigns.perception.params import LookAt, configuration_pipelines
from waiter_cli.config.errors import ErrorBudget
from waiter_cli.config.loader import deep_merge
from waiter_cli.manipulation.params import PROFILES, ManipulationParams, profile_dict

DEFAULT_CONFIGURATIONS = [
    {"name": "Tray1", "scenario": "cafe_manipulation", "trials": 30},
    {"name": "Tray2", "scenario": "cafe_manipulation_tray2", "trials": 30},
]


class ManipulationCampaignParams(ManipulationParams):
    configurations: list[Configuration]
    pipelines: dict[str, dict[str, Any]] = Field(default_factory=dict,
                                                 description="perception parameters per configuration (filled in)")
    perception_overrides: dict[str, Any] = Field(default_factory=dict)
    ptu: LookAt = LookAt()
    ptu_settle_s: float = 0.6
    workspace: WorkspaceSampling | None = Field(None, description=(
        "the workspace study: per trial a tray placement, table height and robot start (see workspace.py)"))
    errors: bool = Field(True, description="apply the scenario's calibration errors (the profile's: off in ideal, thesis)")
    error_budget: ErrorBudget | None = Field(None, description=(
        "an errors: block used instead of every configuration scenario's (sweep_error_budget)"))


def make_params(profile: str, overrides: dict[str, Any], load) -> ManipulationCampaignParams:
    """The manipulation profile with the campaign's ``params`` on top; every configuration's
    scenario resolved with ``load`` and given the perception pipeline for its tray."""
    base = deep_merge(profile_dict(profile), {"configurations": DEFAULT_CONFIGURATIONS})
    params = ManipulationCampaignParams.model_validate(with_overrides(base, overrides))
    check_worlds(params.configurations, load, "manipulation")
    pipelines = configuration_pipelines(params.configurations, profile, load, params.perception_overrides)
    return params.model_copy(update={"pipelines": pipelines})


__all__ = ["PROFILES", "ManipulationCampaignParams", "make_params"]
