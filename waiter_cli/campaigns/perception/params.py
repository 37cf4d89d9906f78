"""Parameters of the ``perception`` kind: the pipeline (a perception profile, adapted to the
tray's handle style), where the PTU looks, and the error that fails a trial."""

from __future__ import annotations

from typing import Any

from pydantic import Field

from waiter_cli.config.base import Strict
from waiter_cli.config.trays import tray_catalogue
from waiter_cli.perception.params import PROFILES, PerceptionParams, pipeline_dict

GRIPPER_OPENING = 0.035
HANDLE_WIDTH = 0.012


class LookAt(Strict):
    """LookAtTheTray: the PTU target (rad)."""

    pan: float = 0.0
    tilt: float = -0.7


class PerceptionCampaignParams(Strict):
    pipeline: PerceptionParams
    ptu: LookAt = LookAt()
    tolerance_m: float = Field((GRIPPER_OPENING - HANDLE_WIDTH) / 2, gt=0,
                               description="3D error above which a handle estimate fails (gripper slack)")
    ptu_settle_s: float = Field(0.6, ge=0, description="simulated time for the PTU to reach its target")
    errors: bool = Field(True, description="apply the scenario's calibration errors (the profile's: off in ideal, thesis)")


def handle_style(scenario) -> str | None:
    """The handle style of the scenario's tray model (a known object, not its pose)."""
    if scenario is None or scenario.tray is None:
        return None
    model = tray_catalogue().get(scenario.tray.model)
    return model.handle_style if model else None


def make_params(profile: str, overrides: dict[str, Any], scenario) -> PerceptionCampaignParams:
    """Profile -> the tray model's handle shape -> the campaign's ``params``."""
    pipeline = overrides.get("pipeline") or {}
    if not isinstance(pipeline, dict):
        raise ValueError("pipeline: expected a mapping of perception parameters")
    merged = pipeline_dict(profile, handle_style(scenario), pipeline)
    return PerceptionCampaignParams.model_validate({**overrides, "pipeline": merged})


__all__ = ["PROFILES", "LookAt", "PerceptionCampaignParams", "handle_style", "make_params"]


def configuration_pipelines(configurations, profile: str, load, overrides: dict[str, Any]) -> dict[str, dict]:
    """The perception pipeline of every configuration (by name) of a campaign that perceives
    a tray (manipulation, integration): the profile's pipeline for the handle style of the
    tray in the configuration's scenario (resolved with ``load``), ``overrides`` on top."""
    out = {}
    for c in configurations:
        scen, _ = load(c.scenario)
        pipe = pipeline_dict(profile, handle_style(scen), overrides)
        out[c.name] = PerceptionParams.model_validate(pipe).model_dump(mode="json")
    return out
