"""Parameters of the ``integration`` kind: one profile holds the tree's shape and every skill's
parameters (perception pipeline, pick/place, navigation while carrying).

Profiles:
* ``default`` -- waiter's tree: the thesis's, with AlignBase and a re-look between
  DetectHandles and PickTray (``tree.align``: ``manipulation.skills.align``; the pick's IK
  first continues the stance's checked solution), and the target table's surface found as a
  plane in the depth cloud (GoToTable looks from the pre-stance, before the held tray is over
  the top; PlaceTray lowers onto it).
  Waiter's perception (robust handle fit, 3 readings averaged) and pick (checked mirror,
  grasp turned with the tray). Carrying: MoveBack 0.25 m/s for 2 s, navigation at 0.35 m/s,
  0.6 rad/s with gentle accelerations (0.3 m/s^2, 0.6 rad/s^2).
* ``thesis`` -- the thesis's tree and methods: outermost-point perception averaged over 3
  readings, the strict mirror, the fixed stance (no AlignBase), LookUp to (0, 0), MoveBack
  0.5 m/s for 2 s, navigation at 0.35 m/s and 1.0 rad/s with its move_base accelerations
  (2.0 m/s^2, 4.0 rad/s^2), the table's nominal height (no surface check).

Physics while driving: without the tray the navigator's own (its coarse ``drive_timestep``
and 10 solver iterations); while the tray is carried ``carry.drive_timestep`` and
``carry.solver_iterations`` (the navigator's 10 iterations at 1/30 s let the friction grasp
slip: 13 deg, 26 mm).
"""

from __future__ import annotations

import copy
import math
from typing import Any, Literal

from pydantic import Field

from waiter_cli.campaigns.configurations import Configuration, check_worlds, with_overrides
from waiter_cli.campaigns.perception.params import LookAt, configuration_pipelines
from waiter_cli.config.base import Strict
from waiter_cli.config.loader import deep_merge
from waiter_cli.manipulation.params import ManipulationParams
from waiter_cli.manipulation.params import profile_dict as manipulation_profile
from waiter_cli.navigation.navparams import NavParams


class IntegrationConfiguration(Configuration):
    go_to_tray_table: bool = Field(False, description="drive to the tray table first (GoToTrayTable)")
    place_table: str = Field("", description="the table this configuration puts the tray on (empty: params.place.table)")


class TreeParams(Strict):
    align: bool = Field(True, description="AlignBase + re-look between DetectHandles and PickTray")
    detect_retries: int = Field(3, ge=1, description="RetryUntilSuccessful(N) around DetectHandles")
    perceive_surface: bool = Field(True, description="PlaceTray finds the table surface in the depth cloud")
    fixed_goal: tuple[float, float, float] | None = Field(None, description=(
        "GoToTable drives to this world pose (x, y, yaw) instead of a stance from the held tray, then "
        "fixed_dock_m straight ahead open loop (the thesis: (-3.0, -7.43, -pi/2), then 1.0 m at 0.5 m/s; "
        "thesis_method.md step 7)"))
    fixed_dock_m: float = Field(1.0, gt=0, description="the open-loop drive after fixed_goal (m)")
    fixed_dock_speed: float = Field(0.5, gt=0, description="its speed (m/s)")


class MoveBackParams(Strict):
    speed: float = Field(0.25, gt=0, description="m/s, backwards")
    seconds: float = Field(2.0, gt=0)


class CarryParams(Strict):
    """The carry. Its physics is the scenario's fine step: measured on the same seeds, 1/120 s
    (50 or 100 solver iterations) or 1/60 s (100) gave 2-4.6x the slip and up to +1.5 deg of
    tilt of 1/240 s, for at most 13 % less CPU per trial."""

    dock_speed: float = Field(0.08, gt=0, description="the last back_m straight up to a table (m/s)")
    back_m: float = Field(0.25, ge=0, description="the navigation goal this far behind the stance at a table")
    stance_margin_m: float = Field(0.1, ge=0, description="plan-view clearance a stance keeps to other objects")
    slip_mm: float = Field(15.0, gt=0, description="the tray moved this far in the grippers = slipped")
    tilt_deg: float = Field(10.0, gt=0, description="tilt during the carry that fails GoToTable")
    tray_half_width_m: float = Field(0.125, gt=0, description="the tray's half width across its handles (outline)")
    sample_s: float = Field(0.1, gt=0, description="carry monitor period (simulated s)")
    drive_timestep: float = Field(1.0 / 240.0, ge=0, description="the navigator's physics step while it "
                                  "carries the tray (its drive_timestep; 0: the scenario's step)")
    solver_iterations: int = Field(0, ge=0, description="PyBullet solver iterations while carrying "
                                   "(0: the closed grippers' hold iterations, sim.arm_exec.HOLD_SOLVER_ITERATIONS = 150)")
    model: Literal["full", "frozen_arms"] = Field("frozen_arms", description="the robot while carrying (MoveBack "
                                                  "to GoToTable's end): its arm joints fixed where they hold the "
                                                  "tray, the fingers joints (sim.carry_model; ~2x cheaper steps, "
                                                  "docs/fidelity.md 'Carry fidelity'), or full")


class PlaceParams(Strict):
    table: str = Field("serving_table", description="the world's table the tray is put on")
    look: LookAt = LookAt(pan=0.0, tilt=-0.8)
    surface_tolerance_m: float = Field(0.02, gt=0, description="perceived surface vs the map's height")
    com_margin_m: float = Field(0.06, ge=0, description="the tray's centre at least this inside the top's "
                                "outline (it may overhang the edge; integration/place_stance.py)")
    dock_to_edge: bool = Field(False, description="the docking distance corrected by the top's near edge seen "
                               "from look_back_m (integration/surface.near_edge; off: measured 15-27 mm off under "
                               "the default calibration errors, the localisation 1.5 mm; docs/serving.md)")
    look_back_m: float = Field(0.5, gt=0, description="with dock_to_edge: the navigation goal this far behind the "
                               "stance, where the look sees the near edge beyond the held tray (else carry.back_m)")
    edge_search_m: float = Field(0.12, gt=0, description="the edge's points within this of the map's outline")
    edge_max_m: float = Field(0.08, gt=0, description="a larger correction is not trusted (none is made)")


class IntegrationParams(Strict):
    configurations: list[IntegrationConfiguration]
    tree: TreeParams = TreeParams()
    manipulation: ManipulationParams = ManipulationParams()
    pipelines: dict[str, dict[str, Any]] = Field(default_factory=dict,
                                                 description="perception parameters per configuration (filled in)")
    perception_overrides: dict[str, Any] = Field(default_factory=dict)
    look: LookAt = LookAt()
    look_up: LookAt = Field(LookAt(pan=0.0, tilt=-0.15), description="LookUp: the camera while carrying "
                            "(the held tray must be out of view, else the navigator sees it as an obstacle)")
    ptu_settle_s: float = Field(0.6, ge=0)
    pick_stance_m: float = Field(0.50, gt=0, description="GoToTrayTable: base to tray-table centre (m)")
    move_back: MoveBackParams = MoveBackParams()
    nav: NavParams = NavParams()
    carry: CarryParams = CarryParams()
    place: PlaceParams = PlaceParams()
    map: str = Field("", description="map YAML (ROS map_server); default scenarios/maps/WORLD.yaml")
    artifacts: bool = True
    errors: bool = Field(True, description="apply the scenario's calibration errors (the profile's: off in ideal, thesis)")


DEFAULT_CONFIGURATIONS = [
    {"name": "thesis start", "scenario": "integration", "trials": 20},
    {"name": "from the cafe", "scenario": "integration_cafe", "trials": 20, "go_to_tray_table": True},
]

PROFILES: dict[str, dict[str, Any]] = {
    # ``nav``: every drive; its physics (drive_timestep, solver_iterations) the navigator's own
    # without the tray, ``carry``'s while the tray is held (see CarryParams)
    "default": {
        # DWA's minimum speeds within one control period of the accelerations (else no sample from rest:
        # measured, every drive began blocked, backed up 0.25 m blind and turned once in place)
        "nav": {"max_vel_x": 0.35, "max_rot": 0.6, "acc_x": 0.3, "acc_theta": 0.6, "min_trans_vel": 0.025,
                "min_rot": 0.05, "camera_hz": 0.5},  # a depth frame every 0.7 m at 0.35 m/s (0.5-5 m range)
    },
    "thesis": {
        "tree": {"align": False, "perceive_surface": False},
        "look_up": {"pan": 0.0, "tilt": 0.0},
        "move_back": {"speed": 0.5, "seconds": 2.0},
        "nav": {"max_vel_x": 0.35, "max_rot": 1.0, "acc_x": 2.0, "acc_theta": 4.0, "ptu_tilt": 0.0},
    },
}

# what the integration's thesis tree changes in the manipulation thesis profile (thesis_method.md):
# ManipulaitonServers.py instead of demo.py, waiter.cpp's hard-coded handles (the pick ignores
# perception), a Pick that answers success even where it failed; the fixed GoToTable goal
MANIPULATION_OVERRIDES: dict[str, dict[str, Any]] = {
    "thesis": {"manipulation": {"thesis": {"handles": "hardcoded", "depth_fixed_right": 0.0535, "retreat_m": 0.054,
                                           "pick_reports_success": True}},
               "tree": {"fixed_goal": (-3.0, -7.43, -math.pi / 2)}},
}


def make_params(profile: str, overrides: dict[str, Any], load) -> IntegrationParams:
    """The profile (its manipulation and perception profiles of the same name) with the
    campaign's ``params`` on top; every configuration's scenario resolved with ``load`` and
    given the perception pipeline for its tray (3 readings averaged, as the thesis's tree)."""
    base = deep_merge(copy.deepcopy(PROFILES[profile]), {"manipulation": manipulation_profile(profile),
                                                         "configurations": DEFAULT_CONFIGURATIONS})
    base = deep_merge(base, copy.deepcopy(MANIPULATION_OVERRIDES.get(profile, {})))
    params = IntegrationParams.model_validate(with_overrides(base, overrides))
    check_worlds(params.configurations, load, "integration", params.place.table)
    pipelines = configuration_pipelines(params.configurations, profile, load,
                                        deep_merge({"readings": {"k": 3}}, params.perception_overrides))
    return params.model_copy(update={"pipelines": pipelines})
