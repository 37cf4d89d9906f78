"""Parameters of the manipulation campaign (every number the pick/place uses lives here).

Profiles:
* ``thesis`` -- the thesis's method: outermost-point perception (its PCL numbers), the
  fixed grasp orientation (no correction for the tray's yaw), the left arm always the
  mirror of the right (joint rule, never checked), MoveIt-like Cartesian steps (eef 0.01),
  place -0.060 m (the tray is released 15 mm above the table), tilt tolerance 5 deg.
* ``default`` -- this project's best: the robust perception (with the tray-model handle
  fit), the grasp turned with the perceived tray yaw, the mirror method used only when
  ``mirror_valid`` says it holds (else the left arm gets its own IK), finer Cartesian
  steps, place -0.065 m (released ~5 mm above the table, allowing for grasp sag), tilt tolerance 3 deg.
"""

from __future__ import annotations

import copy
from typing import Any, Literal

from pydantic import Field

from waiter_cli.config.base import Strict
from waiter_cli.manipulation.planner import PLANNERS


class PlannerParams(Strict):
    name: Literal["RRTConnect", "PRMstar", "RRTstar", "BITstar"] = "RRTConnect"
    time_limit: float = Field(3.0, gt=0)
    attempts: int = Field(2, ge=1)
    simplify: bool = True
    resolution: float = Field(0.01, gt=0, lt=1, description="rad between motion checks")


class MotionParams(Strict):
    qd_max: float = Field(1.0, gt=0, description="joint speed limit rad/s")
    v_lin: float = Field(0.45, gt=0, description="end-effector linear limit m/s")
    free_speed_scale: float = Field(0.8, gt=0, le=1)
    cartesian_speed: float = Field(0.06, gt=0, description="m/s for approach/lift/place/retreat")
    eef_step: float = Field(0.005, gt=0)
    jump_threshold: float = Field(0.2, gt=0)


class SequenceParams(Strict):
    approach_m: float = 0.054
    lift_m: float = 0.075
    place_m: float = 0.065
    retreat_m: float = 0.054
    hold_s: float = Field(2.0, ge=0)
    gripper_force: float = Field(20.0, gt=0)
    close_s: float = Field(0.6, gt=0)
    open_s: float = Field(0.5, gt=0)
    spinning_friction: float = Field(0.0045, ge=0, description="finger pad torsional friction (m): mu x patch radius")
    couple_fingers: bool = Field(True, description="finger2 = -finger1 (the gripper's single servo)")


class Tolerances(Strict):
    tilt_deg: float = Field(3.0, gt=0, description="max tray tilt during lift/hold/place (unequal_arms)")
    hit_force_n: float = Field(1.0, gt=0, description="robot-tray contact force during the approach = a hit")
    hit_shift_m: float = Field(0.004, gt=0, description="tray pushed this far during the approach = a hit")
    drop_m: float = Field(0.025, gt=0, description="tray lower than the commanded lift by this = dropped")
    level_deg: float = Field(2.0, gt=0, description="max tilt of the tray resting on the table at the end")
    on_table_m: float = Field(0.005, gt=0, description="tray frame within this of the table surface at the end")
    place_force_n: float = Field(15.0, gt=0, description="robot pressing on the table harder than this = place collision")
    mirror_pos_m: float = 0.004
    mirror_rot_deg: float = 2.0


class ManipulationParams(Strict):
    """What the dual-arm pick and place use (the campaign adds its configurations and perception)."""

    mirror: Literal["strict", "checked"] = "checked"
    follow_tray_yaw: bool = True
    ik_restarts: int = Field(12, ge=0)
    planner: PlannerParams = PlannerParams()
    motion: MotionParams = MotionParams()
    sequence: SequenceParams = SequenceParams()
    tolerances: Tolerances = Tolerances()
    record_every: int = Field(6, ge=1, description="physics steps between tilt samples")


PROFILES: dict[str, dict[str, Any]] = {
    "default": {},
    "thesis": {
        "mirror": "strict",
        "follow_tray_yaw": False,
        "motion": {"eef_step": 0.01, "jump_threshold": 0.5},
        "sequence": {"place_m": 0.060},
        "tolerances": {"tilt_deg": 5.0},
    },
}

def profile_dict(profile: str) -> dict[str, Any]:
    if profile not in PROFILES:
        raise ValueError(f"unknown manipulation profile {profile!r} (known: {', '.join(PROFILES)})")
    return copy.deepcopy(PROFILES[profile])


assert set(PLANNERS) >= {"RRTConnect", "PRMstar", "RRTstar", "BITstar"}
