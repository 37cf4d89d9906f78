"""Parameters of the navigation kinds: the navigation stack's (one pydantic source,
:class:`waiter_cli.navigation.navparams.NavParams`, whose defaults are the ``safe``
profile), the goal, the map, and Table 8's configurations."""

from __future__ import annotations

import sys
from typing import Any

from pydantic import Field

from waiter_cli.campaigns.configurations import Configuration
from waiter_cli.config.base import Strict
from waiter_cli.config.loader import deep_merge
from waiter_cli.config.scenario import Pose2D
from waiter_cli.navigation.navparams import NavParams

Goal = Pose2D

PROFILES: dict[str, dict] = {
    "safe": {},
    # the thesis's Table 7/8 runs: 1.85 m/s and 2.5 rad/s with its move_base settings
    # (inflation 0.35, occdist 0.55, DWA acc 2.0 / 4.0, tolerance 0.05 / 0.05) and the
    # camera level (the behaviour tree's LookUp before GoToTable)
    "fast": {"max_vel_x": 1.85, "max_rot": 2.5, "acc_x": 2.0, "acc_theta": 4.0, "inflation_radius": 0.35,
             "occdist_bias": 0.55, "xy_goal_tolerance": 0.05, "yaw_goal_tolerance": 0.05, "ptu_tilt": 0.0,
             "global_inflation_radius": 0.35, "global_cost_scaling": 5.0,
             # the speed settings of the safe profile are not validated at 1.85 m/s: keep the
             # fine physics step throughout, the 2 Hz camera and 180 filter beams
             "drive_timestep": 0.0, "camera_hz": 2.0, "pf_beams": 180},
}


# parameters validated only as a set (dotted, under ``params``): the fast profile raises the
# top speed together with the rotation speed and accelerations, the costmaps' inflation, the
# goal tolerances, the camera, the physics step, the camera rate and the filter's beams (with
# the safe profile's others, 1.5 and 1.85 m/s lose the localisation). A sweep that varies one
# of them without the others gets a warning (config/sweep.py: coupled_warnings).
COUPLED: dict[str, tuple[str, ...]] = {"the fast profile's set": tuple(f"nav.{k}" for k in PROFILES["fast"])}


class NavConfiguration(Configuration):
    """A Table 8 case: a scenario (start pose, added objects), a goal, what must happen."""

    goal: Goal
    outcome: str = Field("reach", pattern="^(reach|refuse)$",
                         description="reach: drive to the goal; refuse: the planner must refuse the goal")


def _old_spelling(conf: Any, i: int) -> Any:
    """``expect: reach|refuse``, the old name of ``outcome:`` (``expect:`` now means a
    campaign's expectations), still read, with a one-line deprecation message on stderr."""
    if not isinstance(conf, dict) or "expect" not in conf:
        return conf
    if "outcome" in conf:
        raise ValueError(f"configurations[{i}]: give outcome: only (expect: is its deprecated old name)")
    conf = {k: v for k, v in conf.items() if k != "expect"} | {"outcome": conf["expect"]}
    print(f"warning: params.configurations[{i}]: 'expect: {conf['outcome']}' is deprecated, "
          f"write 'outcome: {conf['outcome']}'", file=sys.stderr)
    return conf


class NavigationParams(Strict):
    goal: Goal = Field(Goal(x=-0.13, y=0.0, yaw=0.0), description="map frame (the shipped cafe map's: world "
                       "(2.0, 5.25, pi/2), in front of the tray table)")
    map: str = Field("", description="map YAML (ROS map_server); default scenarios/maps/WORLD.yaml")
    nav: NavParams = NavParams()
    artifacts: bool = True
    errors: bool = Field(True, description="apply the scenario's calibration errors (the profile's: off in ideal, thesis)")


class ScenariosParams(Strict):
    configurations: list[NavConfiguration]
    runs_per_configuration: int = Field(5, ge=1, description="trials of a configuration that gives none")
    map: str = ""
    nav: NavParams = NavParams()
    artifacts: bool = True
    errors: bool = Field(True, description="apply the scenario's calibration errors (the profile's: off in ideal, thesis)")


def make_params(model: type[Strict], profile: str, overrides: dict[str, Any]) -> Strict:
    """The profile's navigation settings with the campaign's ``nav:`` on top; configurations
    without ``trials`` get ``runs_per_configuration``."""
    nav = deep_merge(PROFILES[profile], overrides.get("nav") or {})
    data = {**overrides, "nav": nav}
    confs = overrides.get("configurations")
    field = model.model_fields.get("configurations")
    if confs is None and field is not None and field.is_required():
        from waiter_cli.campaigns.base import ParamError

        raise ParamError(("params", "configurations"), "required: the cases to drive, each with a name, a scenario "
                         "and a goal (the campaign's scenario has no goal)")
    if isinstance(confs, list):
        runs = overrides.get("runs_per_configuration", ScenariosParams.model_fields["runs_per_configuration"].default)
        confs = [_old_spelling(c, i) for i, c in enumerate(confs)]
        data["configurations"] = [{"trials": runs, **c} if isinstance(c, dict) else c for c in confs]
    return model.model_validate(data)
