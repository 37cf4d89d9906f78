"""``navigation`` (thesis Table 7) and ``navigation_scenarios`` (thesis Table 8).

One trial: build the scenario's world (the robot at its start pose + seeded jitter; for
Table 8 the configuration's scenario, e.g. with an added obstacle that is not in the map),
load the map made by ``waiter map`` (``scenarios/maps/WORLD.yaml``; built once per process
with the mapper if missing), and drive to the goal with :class:`Navigator` (sensors only:
LiDAR, depth camera, wheel odometry). The achieved pose is read from the simulator's
ground truth after the robot stopped, for scoring only. A contact between the robot and
anything but the floor is a collision and fails the trial.

Profiles: ``safe`` (0.35 m/s, 1.0 rad/s; camera tilted to see table tops; inflation 0.6 local /
1.0 global, goal tolerance 0.01 m / 0.015 rad) and ``fast`` (the thesis's tests: 1.85 m/s,
2.5 rad/s, the thesis's costmap/DWA settings incl. inflation 0.35 for both costmaps, camera
level as after the thesis's LookUp). Both use the back-up recovery, LiDAR updates at 5 Hz,
DWA 10 x 20 samples and 10 solver iterations (for speed; the thesis's DWA had 20 x 40).
Speed (safe profile, measured with benchmarks/navigation.py): physics at 1/30 s while driving
farther than ``fine_radius`` (5 cm) from the goal, the scenario's 1/120 s for the final
approach, the rotation to the goal yaw, stops and recoveries (``drive_timestep``; at 1/30 s
throughout the yaw error grows to ~0.04 rad); the particle filter weighs 60 beams
(``pf_beams``, AMCL's max_beams; 180 before); the depth camera at 1 Hz (2 Hz before; Table 8
unchanged: 20/20, no contact). The fast profile keeps 1/120 s, 2 Hz and 180 beams.

Table 8's configuration scenarios are resolved when the campaign loads (``make_params``),
so they are validated up front, written to campaign.yaml and part of the fingerprint.
A trial whose estimate reached the goal but whose true pose is more than ``LOST_M`` away
fails with stage ``localisation``.
"""

from __future__ import annotations

import functools
import math
import time
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, Field

from waiter_cli.campaigns.base import CampaignKind, TrialContext, TrialResult
from waiter_cli.config.loader import deep_merge
from waiter_cli.config.scenario import Pose2D
from waiter_cli.config.world import Strict


_M = Strict  # parameter models reject unknown keys, like the config files
Goal = Pose2D


class NavSettings(_M):
    """The navigation stack's parameters (see waiter_cli.navigation.navigator.NavParams)."""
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
    solver_iterations: int = Field(10, ge=0, description="PyBullet solver iterations while driving (0: the client's 50)")
    contact_check_s: float = Field(1.0 / 30.0, gt=0)
    drive_timestep: float = Field(1.0 / 30.0, ge=0, description="physics step while driving farther than fine_radius "
                                  "from the goal (0: the scenario's step throughout)")
    fine_radius: float = Field(0.05, ge=0, description="within this of the goal (and while stopping, "
                               "rotating to the goal yaw, recovering) the scenario's physics step")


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


class Configuration(_M):
    name: str = Field(description="the thesis's configuration name (Table 8)")
    scenario: str = Field(description="scenario name in scenarios/ (start pose, added objects)")
    goal: Goal
    expect: str = Field("reach", pattern="^(reach|refuse)$",
                        description="reach: drive to the goal; refuse: the planner must refuse the goal")


class NavigationParams(_M):
    goal: Goal = Goal(x=2.0, y=5.25, yaw=1.5708)
    map: str = Field("", description="map YAML (ROS map_server); default scenarios/maps/WORLD.yaml")
    nav: NavSettings = NavSettings()
    artifacts: bool = True


class ScenariosParams(_M):
    configurations: list[Configuration]
    runs_per_configuration: int = Field(5, ge=1)
    map: str = ""
    nav: NavSettings = NavSettings()
    artifacts: bool = True


@functools.lru_cache(maxsize=4)
def _mapped(world_name: str):
    from waiter_cli.config.resolve import load_world
    from waiter_cli.navigation.mapping import build_map

    return build_map(load_world(world_name)).grid


def load_nav_map(ref: str, world):
    """The map for navigating ``world``: ``ref`` (a map YAML path), else
    ``scenarios/maps/WORLD.yaml`` (cwd first, then the repository), else built once per
    process by the mapper (as ``waiter map WORLD`` would)."""
    from waiter_cli.navigation.mapio import load_map
    from waiter_cli.paths import data_dirs

    if ref:
        return load_map(Path(ref))
    for d in data_dirs("scenarios/maps"):
        if (d / f"{world.name}.yaml").is_file():
            return load_map(d / f"{world.name}.yaml")
    return _mapped(world.name)


def _nav_params(settings: NavSettings):
    from waiter_cli.navigation.navigator import NavParams

    return NavParams(**settings.model_dump())


def drive_trial(ctx: TrialContext, scen, world, goal: Goal, settings: NavSettings, map_ref: str, artifacts: bool):
    """Build the scene, navigate, score against ground truth. Returns (metrics, nav result, sim stats)."""
    from waiter_cli.navigation.navigator import Navigator, driven_length
    from waiter_cli.sim.client import open_client
    from waiter_cli.sim.world import build_world

    grid = load_nav_map(map_ref, world)
    t0 = time.perf_counter()
    with open_client(gui=ctx.gui, timestep=scen.physics.timestep) as client:
        sim = build_world(client, scen, world, ctx.rng("placement"))
        st = scen.robot.start
        rngs = {k: ctx.rng(k) for k in ("lidar", "camera", "odometry", "pf")}
        nav = Navigator(sim, grid, _nav_params(settings), rngs, (st.x, st.y, st.yaw))
        res = nav.go_to((goal.x, goal.y, goal.yaw))
        ax, ay, ayaw = sim.robot.base_pose()  # ground truth, for scoring only
        start = sim.robot_start
    wall = time.perf_counter() - t0
    yaw_err = abs((ayaw - goal.yaw + math.pi) % (2 * math.pi) - math.pi)
    m: dict[str, Any] = {
        "goal_x": goal.x, "goal_y": goal.y, "goal_theta": goal.yaw,
        "achieved_x": round(ax, 4), "achieved_y": round(ay, 4), "achieved_theta": round(ayaw, 4),
        "estimated_x": round(float(res.estimate[0]), 4), "estimated_y": round(float(res.estimate[1]), 4),
        "estimated_theta": round(float(res.estimate[2]), 4),
        "pos_error_mm": round(1000 * math.hypot(ax - goal.x, ay - goal.y), 1),
        "yaw_error_rad": round(yaw_err, 4),
        "loc_error_mm": round(1000 * math.hypot(ax - res.estimate[0], ay - res.estimate[1]), 1),
        "reached": bool(res.reached), "collisions": int(res.collisions),
        "collided_with": ",".join(res.collided_with),
        "nav_time_s": round(res.sim_s, 2), "path_length_m": round(driven_length(res.driven), 3),
        "planned_length_m": round(res.planned_length_m, 3), "max_speed": round(res.max_speed, 3),
        "replans": res.replans, "recoveries": res.recoveries, "backed_up_m": round(res.backed_up_m, 3),
        "start_x": round(start[0], 4), "start_y": round(start[1], 4), "start_yaw": round(start[2], 4),
        "drive_wall_s": round(wall, 3),  # world building + navigation (nav_time_s / drive_wall_s: the speed-up)
    }
    m.update({k: round(v, 4) for k, v in res.timings.items()})
    arts = {}
    if artifacts:
        arts = {"planned": np.asarray(res.planned_path, dtype=np.float32),
                "driven": np.asarray(res.driven, dtype=np.float32)}
    return m, res, arts


LOST_M = 0.25  # "goal reached" by the estimate but farther than this from the goal in truth


def _verdict(res, m) -> tuple[str, str, str]:
    if res.collisions:
        return "fail", "collision", f"{res.collisions} contact(s) with {m['collided_with']}" + (
            f"; then {res.stage}: {res.reason}" if not res.reached and res.stage != "collision" else "")
    if not res.reached:
        return "fail", res.stage, res.reason
    if m["pos_error_mm"] > 1000 * LOST_M:
        return "fail", "localisation", (f"goal reached in the estimate but {m['pos_error_mm'] / 1000:.2f} m from it "
                                        f"in truth (localisation lost)")
    return "pass", "", ""


class Navigation(CampaignKind):
    name = "navigation"
    description = "drive to the same goal repeatedly (thesis Table 7)"
    profiles = tuple(PROFILES)
    default_profile = "safe"
    params_model = NavigationParams

    def make_params(self, profile: str, overrides: dict[str, Any], scenario=None, load=None) -> BaseModel:
        nav = deep_merge(PROFILES[profile], overrides.get("nav") or {})
        return self.params_model.model_validate({**overrides, "nav": nav})

    def run_trial(self, ctx: TrialContext) -> TrialResult:
        p: NavigationParams = ctx.params
        m, res, arts = drive_trial(ctx, ctx.resolved.scenario, ctx.resolved.world, p.goal, p.nav, p.map, p.artifacts)
        status, stage, reason = _verdict(res, m)
        return TrialResult(status, m, stage, reason, arts)

    def tables(self, rows, resolved):
        from waiter_cli.campaigns.navigation_report import table7

        return table7(rows, resolved)

    def terminal_table(self, rows, resolved):
        from waiter_cli.campaigns.navigation_report import table7_terminal

        return table7_terminal(rows, resolved)

    def plots(self, rows, out_dir, resolved, artifacts_dir):
        from waiter_cli.campaigns.navigation_report import nav_plots

        return nav_plots(rows, out_dir, resolved, artifacts_dir, scatter=True)

    def summary(self, rows):
        from waiter_cli.campaigns.navigation_report import table7_summary

        return table7_summary(rows)


class NavigationScenarios(Navigation):
    name = "navigation_scenarios"
    description = "four test configurations x 5 runs (thesis Table 8)"
    params_model = ScenariosParams

    def make_params(self, profile: str, overrides: dict[str, Any], scenario=None, load=None) -> BaseModel:
        """Also resolves every configuration's scenario (and its world) with ``load``: they are
        validated when the campaign is loaded (a mistake in one is one clear error line),
        recorded in campaign.yaml and covered by the fingerprint, so editing a configuration's
        scenario invalidates old results; trials use these resolved copies."""
        params = super().make_params(profile, overrides, scenario, load)
        if load is not None:
            for conf in params.configurations:
                load(conf.scenario)
        return params

    def run_trial(self, ctx: TrialContext) -> TrialResult:
        p: ScenariosParams = ctx.params
        k = min(ctx.trial // p.runs_per_configuration, len(p.configurations) - 1)
        conf = p.configurations[k]
        scen, world = ctx.resolved.scenario_for(conf.scenario)
        m, res, arts = drive_trial(ctx, scen, world, conf.goal, p.nav, p.map, p.artifacts)
        m = {"configuration": conf.name, "expect": conf.expect, "outcome": _outcome(res, m),
             "scenario": conf.scenario, **m}
        if conf.expect == "refuse":
            refused = res.stage == "global_planner" and "inflated zone" in res.reason
            m["refusal_reason"] = res.reason if refused else ""
            if refused and not res.collisions:
                return TrialResult("pass", m, artifacts=arts)
            if res.collisions:
                return TrialResult("fail", m, "collision", f"contact with {m['collided_with']}", arts)
            return TrialResult("fail", m, "global_planner", "goal too close to the wall was not refused"
                               + (" (the robot drove there)" if res.reached else f"; {res.stage}: {res.reason}"), arts)
        m["refusal_reason"] = ""
        status, stage, reason = _verdict(res, m)
        return TrialResult(status, m, stage, reason, arts)

    def tables(self, rows, resolved):
        from waiter_cli.campaigns.navigation_report import table8

        return table8(rows, resolved)

    def terminal_table(self, rows, resolved):
        from waiter_cli.campaigns.navigation_report import table8

        return table8(rows, resolved).split("\n\n| trial |")[0] + "\n"

    def plots(self, rows, out_dir, resolved, artifacts_dir):
        from waiter_cli.campaigns.navigation_report import nav_plots

        return nav_plots(rows, out_dir, resolved, artifacts_dir, scatter=False)

    def summary(self, rows):
        from waiter_cli.campaigns.navigation_report import table8_summary

        return table8_summary(rows)


def _outcome(res, m=None) -> str:
    if res.collisions:
        return "collision"
    if res.reached and m is not None and m["pos_error_mm"] > 1000 * LOST_M:
        return "localisation lost"
    if res.reached:
        return "reached"
    if res.stage == "global_planner" and "inflated zone" in res.reason:
        return "refused"
    return res.stage or "failed"


KIND = Navigation()
