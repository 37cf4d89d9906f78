"""The navigator's parameters and its result (see :mod:`.navigator`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .dwa import DWAParams


@dataclass
class NavParams:
    max_vel_x: float = 0.35
    max_rot: float = 1.0
    acc_x: float = 1.5  # m/s^2: the robot's command ramp and DWA's dynamic window
    acc_theta: float = 3.0
    inflation_radius: float = 0.6
    cost_scaling: float = 5.0
    occdist_bias: float = 0.01
    sim_time: float = 1.7
    xy_goal_tolerance: float = 0.02
    yaw_goal_tolerance: float = 0.02
    planner: str = "dijkstra"
    controller_hz: float = 10.0
    lidar_hz: float = 10.0
    camera_hz: float = 2.0
    ptu_pan: float = 0.0
    ptu_tilt: float = -0.5
    obstacle_range: float = 3.5
    raytrace_range: float = 3.65
    cloud_min_z: float = 0.1
    cloud_max_z: float = 1.2
    particles: int = 500
    pf_beams: int = 180  # beams of a scan the particle filter weighs (AMCL max_beams)
    pf_model: str = "product"
    refine_radius: float = 1.0
    timeout_s: float = 90.0
    blocked_patience_s: float = 2.0
    max_recoveries: int = 3
    recovery_keep_m: float = 3.0  # ROS conservative reset distance
    backup_m: float = 0.25  # back-up recovery: distance reversed (if the rear footprint is free)
    backup_speed: float = 0.1
    backup_margin: float = 0.05  # the footprint must stay free this much further back
    global_inflation_radius: float = 1.0  # the global costmap's inflation (the local one: inflation_radius)
    global_cost_scaling: float = 3.0
    recovery_inflation_step: float = 0.15  # every recovery widens the global inflation by this
    final_min_rot: float = 0.05
    final_checks: int = 3  # re-align the yaw on a fresh refined pose up to this many times
    vx_samples: int = 20
    vth_samples: int = 40
    solver_iterations: int = 0  # > 0: PyBullet numSolverIterations for the drive (0: keep the client's)
    contact_check_s: float = 1.0 / 30.0  # contacts are polled this often
    drive_timestep: float = 0.0  # > 0: physics step while driving farther than fine_radius from the goal
    fine_radius: float = 0.5  # within this of the goal (and for recoveries, stops) the scenario's step
    abort_contact_s: float = 1.0
    start_sigma_xy: float = 0.15
    start_sigma_yaw: float = 0.1
    settle_s: float = 0.5

    def dwa(self) -> DWAParams:
        return DWAParams(max_vel_x=self.max_vel_x, max_rot=self.max_rot, acc_x=self.acc_x,
                         acc_theta=self.acc_theta, sim_time=self.sim_time, occdist_bias=self.occdist_bias,
                         xy_goal_tolerance=self.xy_goal_tolerance, yaw_goal_tolerance=self.yaw_goal_tolerance,
                         controller_frequency=self.controller_hz, final_min_rot=self.final_min_rot,
                         vx_samples=self.vx_samples, vth_samples=self.vth_samples)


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
