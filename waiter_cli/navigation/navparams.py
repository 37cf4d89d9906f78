"""The navigator's parameters and its result (see :mod:`.navigator`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from typing import Literal

from pydantic import Field, model_serializer

from waiter_cli.config.base import Strict

from .dwa import DWAParams


class PeopleParams(Strict):
    """Moving people: the LiDAR people tracker (:mod:`.people`), the local planner's
    prediction of them (:mod:`.dwa`) and waiting for them. ``tracking``: ``auto`` tracks people
    where the scenario says guests walk (``guests:``), ``on`` / ``off`` always / never (off:
    people are obstacles in the costmaps like anything else, the negative control)."""

    tracking: Literal["auto", "on", "off"] = "auto"
    person_radius: float = Field(0.25, gt=0, description="the radius a tracked person is assumed to have (m)")
    static_gap_m: float = Field(0.2, gt=0, description="hits this far from the static map are unexplained")
    cluster_gap_m: float = Field(0.25, gt=0)
    min_points: int = Field(3, ge=1)
    max_width_m: float = Field(1.0, gt=0)
    max_range_m: float = Field(8.0, gt=0)
    gate_m: float = Field(0.7, gt=0, description="association gate around a track's prediction (m)")
    alpha: float = Field(0.6, gt=0, le=1)
    beta: float = Field(0.3, gt=0, le=2)
    max_speed: float = Field(2.5, gt=0)
    lost_s: float = Field(1.0, gt=0, description="a track not seen this long is dropped")
    min_hits: int = Field(3, ge=1)
    min_speed: float = Field(0.3, ge=0, description="a track faster than this ... (m/s)")
    min_travel_m: float = Field(0.6, ge=0, description="... that travelled this far is a moving person")
    moving_window_s: float = Field(1.0, gt=0, description="... and moved faster than min_speed on average over this")
    still_window_s: float = Field(3.0, gt=0, description="a person slower than still_speed on average over this ...")
    still_speed: float = Field(0.08, ge=0, description="... is an obstacle again until it moves")
    clear_radius: float = Field(0.45, gt=0, description="obstacle cells within this of a moving person are cleared")
    personal_space_m: float = Field(0.45, ge=0, description="DWA: clearance to a person it costs to go below")
    hard_margin_m: float = Field(0.15, ge=0, description="DWA: rollouts predicted closer than this are illegal")
    bias: float = Field(30.0, ge=0, description="DWA: weight of the personal-space cost")
    wait_radius_m: float = Field(2.0, gt=0, description="blocked with a person this near: wait")
    wait_s: float = Field(8.0, ge=0, description="... up to this long before the recovery")


class NavParams(Strict):
    """Every parameter of the navigation stack, with the defaults of the ``safe`` profile
    (the one source: campaigns' ``nav:`` settings and profiles override these)."""

    max_vel_x: float = Field(0.35, gt=0)
    max_rot: float = Field(1.0, gt=0)
    acc_x: float = Field(1.5, gt=0)
    acc_theta: float = Field(3.0, gt=0)
    inflation_radius: float = Field(0.6, ge=0)
    cost_scaling: float = Field(5.0, ge=0)
    occdist_bias: float = Field(0.01, ge=0)
    sim_time: float = Field(1.7, gt=0)
    xy_goal_tolerance: float = Field(0.01, gt=0)
    yaw_goal_tolerance: float = Field(0.015, gt=0)
    planner: str = Field("dijkstra", pattern="^(dijkstra|astar)$")
    controller_hz: float = Field(10.0, gt=0)
    lidar_hz: float = Field(5.0, gt=0)
    camera_hz: float = Field(1.0, ge=0)
    ptu_pan: float = 0.0
    ptu_tilt: float = -0.5
    particles: int = Field(500, ge=10)
    pf_beams: int = Field(60, ge=1, description="beams per scan the particle filter weighs (AMCL max_beams)")
    pf_model: str = Field("product", pattern="^(amcl|product)$")
    refine_radius: float = Field(1.0, ge=0)
    timeout_s: float = Field(90.0, gt=0)
    blocked_patience_s: float = Field(2.0, ge=0)
    max_recoveries: int = Field(3, ge=0)
    recovery_keep_m: float = Field(3.0, ge=0)
    backup_m: float = Field(0.25, ge=0, description="back-up recovery distance (0: off)")
    backup_speed: float = Field(0.1, gt=0)
    backup_margin: float = Field(0.05, ge=0)
    global_inflation_radius: float = Field(1.0, ge=0)
    global_cost_scaling: float = Field(3.0, ge=0)
    recovery_inflation_step: float = Field(0.15, ge=0)
    final_min_rot: float = Field(0.05, gt=0)
    final_checks: int = Field(3, ge=0)
    vx_samples: int = Field(10, ge=1)
    vth_samples: int = Field(20, ge=1)
    min_trans_vel: float = Field(0.1, ge=0, description="DWA: slower samples that also turn slower than min_rot "
                                 "are not moving (ROS); <= acc_x / controller_hz, else no sample from rest")
    min_rot: float = Field(0.3, ge=0, description="DWA: minimum |w| of an in-place rotation; <= acc_theta / "
                           "controller_hz, else no sample from rest")
    solver_iterations: int = Field(10, ge=0, description="PyBullet solver iterations while driving (0: the client's 50)")
    contact_check_s: float = Field(1.0 / 30.0, gt=0)
    drive_timestep: float = Field(1.0 / 30.0, ge=0, description="physics step while driving farther than fine_radius "
                                  "from the goal (0: the scenario's step throughout)")
    fine_radius: float = Field(0.05, ge=0, description="within this of the goal (and while stopping, "
                               "rotating to the goal yaw, recovering) the scenario's physics step")
    obstacle_range: float = Field(3.5, gt=0, description="obstacles are marked within this range (m)")
    raytrace_range: float = Field(3.65, gt=0, description="LiDAR beams clear cells up to this range (m)")
    cloud_min_z: float = Field(0.1, description="depth points above this height are obstacles (m)")
    cloud_max_z: float = Field(1.2, description="... up to this height (the robot's own)")
    abort_contact_s: float = Field(1.0, gt=0, description="continuous contact this long aborts the drive")
    start_sigma_xy: float = Field(0.15, ge=0, description="initial pose uncertainty of the filter (m)")
    start_sigma_yaw: float = Field(0.1, ge=0, description="... (rad)")
    settle_s: float = Field(0.5, ge=0, description="time to come to rest when stopping")
    people: PeopleParams = PeopleParams()

    @model_serializer(mode="wrap")
    def _default_people_left_out(self, handler):
        out = handler(self)
        if self.people == PeopleParams() and isinstance(out, dict):
            out.pop("people", None)  # campaigns that do not set it dump (and fingerprint) as before
        return out

    def dwa(self) -> DWAParams:
        return DWAParams(max_vel_x=self.max_vel_x, max_rot=self.max_rot, acc_x=self.acc_x,
                         acc_theta=self.acc_theta, sim_time=self.sim_time, occdist_bias=self.occdist_bias,
                         xy_goal_tolerance=self.xy_goal_tolerance, yaw_goal_tolerance=self.yaw_goal_tolerance,
                         controller_frequency=self.controller_hz, final_min_rot=self.final_min_rot,
                         vx_samples=self.vx_samples, vth_samples=self.vth_samples,
                         min_trans_vel=self.min_trans_vel, min_rot=self.min_rot,
                         personal_space=self.people.personal_space_m, people_hard_margin=self.people.hard_margin_m,
                         people_bias=self.people.bias)


@dataclass
class NavResult:
    reached: bool
    stage: str = ""
    reason: str = ""
    sim_s: float = 0.0
    estimate: np.ndarray | None = None  # final pose estimate (map frame)
    planned_path: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    planned_length_m: float = 0.0
    driven: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))  # ground truth, for plots
    estimates: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    collisions: int = 0
    collided_with: list[str] = field(default_factory=list)
    replans: int = 0
    recoveries: int = 0
    max_speed: float = 0.0
    timings: dict[str, float] = field(default_factory=dict)
    backed_up_m: float = 0.0  # total distance reversed by back-up recoveries
    events: list[tuple[float, str]] = field(default_factory=list)  # (sim time, what happened)
    waits: int = 0  # times the robot stopped to wait for people (blocked with a person near)
    people_tracks: int = 0  # tracks found to be moving people
