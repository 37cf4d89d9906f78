"""``navigation`` (thesis Table 7) and ``navigation_scenarios`` (thesis Table 8).

Task description: build the scenario's world (for Table 8 the configuration's scenario,
e.g. with an added obstacle that is not in the map), load the map made by ``waiter map``
(``scenarios/maps/WORLD.yaml``, in its own frame, the mapping run's start pose, with its
registration ``WORLD.json``; built once per process with the mapper if missing), and drive
to the goal, given in the map frame as with ROS, with :class:`Navigator` (sensors only:
LiDAR, depth camera, wheel odometry). See :func:`drive_trial` for the start pose and the
world-frame scoring (``navigation.mapframe``).

Randomizations (per trial seed): the start-pose jitter (``placement``), LiDAR and depth
noise (``lidar``, ``camera``), wheel slip (``odometry``), the particle filter (``pf``).

Success conditions: the goal reached within the profile's tolerances with no collision (a
contact between the robot and anything but the floor), and the true pose, read from the
simulator after the robot stopped and only for scoring, within ``LOST_M`` of the goal
(else stage ``localisation``). Table 8's "goal too close to the wall" passes when the
global planner refuses it.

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

import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from waiter_cli.campaigns.base import CampaignKind, TrialContext, TrialResult
from waiter_cli.campaigns.errors import profiles as with_ideal
from waiter_cli.campaigns.navigation.params import COUPLED, PROFILES, Goal, NavigationParams, make_params
from waiter_cli.navigation.navparams import NavParams


def drive_trial(ctx: TrialContext, scen, world, goal: Goal, settings: NavParams, map_ref: str, artifacts: bool):
    """Build the scene, navigate to ``goal`` (map frame), score against ground truth. Returns
    (metrics, nav result, artifacts).

    The particle filter starts from the scenario's nominal start pose placed on the map by the
    map's drawing (``MapFrame.content``, as a user's "2D Pose Estimate"; the start's jitter
    stays unknown). Scoring (ground truth, after the drive): the true pose expressed in the map
    frame through the map frame's true place in the world (``MapFrame.frame``), so
    ``pos_error_mm`` is the world-frame error including the map's own error;
    ``map_error_mm`` is that part (where the map's drawing puts the goal against where the map
    frame does) and ``nav_error_mm`` the rest (the true pose against the map's drawing)."""
    from waiter_cli.campaigns.navigation.maps import load_nav_map
    from waiter_cli.navigation.navigator import Navigator, driven_length
    from waiter_cli.sim.calibration import apply_trial_errors
    from waiter_cli.sim.client import open_client
    from waiter_cli.sim.world import build_world

    nav_map = load_nav_map(map_ref, world)
    frame = nav_map.frame
    st = scen.robot.start
    start_guess = frame.to_map((st.x, st.y, st.yaw), "content")
    t0 = time.perf_counter()
    with open_client(gui=ctx.gui, timestep=scen.physics.timestep) as client:
        sim = build_world(client, scen, world, ctx.rng("placement"))
        errs = apply_trial_errors(ctx, sim, ctx.params.errors)
        crowd = None
        if scen.guests is not None:  # people walking (their own random stream: the others do not shift)
            from waiter_cli.campaigns.navigation.crowd import add_guests

            crowd = add_guests(sim, scen.guests, ctx.rng("guests"), frame.to_world((goal.x, goal.y, goal.yaw)))
        rngs = {k: ctx.rng(k) for k in ("lidar", "camera", "odometry", "pf")}
        nav = Navigator(sim, nav_map.grid, settings, rngs, start_guess, surface=nav_map.surface)
        res = nav.go_to((goal.x, goal.y, goal.yaw))
        truth = sim.robot.base_pose()  # ground truth (world), for scoring only
        start = sim.robot_start
        if crowd is not None:
            crowd.detach()
    wall = time.perf_counter() - t0
    ax, ay, ayaw = frame.to_map(truth)  # the true pose in the map frame
    gw = frame.to_world((goal.x, goal.y, goal.yaw))
    cw = frame.to_world((goal.x, goal.y, goal.yaw), "content")
    yaw_err = abs((ayaw - goal.yaw + math.pi) % (2 * math.pi) - math.pi)
    m: dict[str, Any] = {
        "goal_x": goal.x, "goal_y": goal.y, "goal_theta": goal.yaw,
        "achieved_x": round(ax, 4), "achieved_y": round(ay, 4), "achieved_theta": round(ayaw, 4),
        "estimated_x": round(float(res.estimate[0]), 4), "estimated_y": round(float(res.estimate[1]), 4),
        "estimated_theta": round(float(res.estimate[2]), 4),
        "pos_error_mm": round(1000 * math.hypot(ax - goal.x, ay - goal.y), 1),
        "map_error_mm": round(1000 * math.hypot(cw[0] - gw[0], cw[1] - gw[1]), 1),
        "nav_error_mm": round(1000 * math.hypot(truth[0] - cw[0], truth[1] - cw[1]), 1),
        "yaw_error_rad": round(yaw_err, 4),
        "loc_error_mm": round(1000 * math.hypot(ax - res.estimate[0], ay - res.estimate[1]), 1),
        "reached": bool(res.reached), "collisions": int(res.collisions),
        "collided_with": ",".join(res.collided_with),
        "nav_time_s": round(res.sim_s, 2), "path_length_m": round(driven_length(res.driven), 3),
        "planned_length_m": round(res.planned_length_m, 3), "max_speed": round(res.max_speed, 3),
        "replans": res.replans, "recoveries": res.recoveries, "backed_up_m": round(res.backed_up_m, 3),
        "goal_world_x": round(gw[0], 4), "goal_world_y": round(gw[1], 4),
        "achieved_world_x": round(float(truth[0]), 4), "achieved_world_y": round(float(truth[1]), 4),
        "start_x": round(start[0], 4), "start_y": round(start[1], 4), "start_yaw": round(start[2], 4),
        "map_registered": frame.registered,
        "drive_wall_s": round(wall, 3),  # world building + navigation (nav_time_s / drive_wall_s: the speed-up)
    }
    m.update({k: round(v, 4) for k, v in res.timings.items()})
    arts = {}
    if artifacts:  # both in the map frame (the driven path is the truth through MapFrame.frame)
        arts = {"planned": np.asarray(res.planned_path, dtype=np.float32),
                "driven": frame.poses_to_map(res.driven).astype(np.float32)}
    if crowd is not None:
        from waiter_cli.campaigns.navigation.crowd import guest_metrics, guest_tracks

        m.update(guest_metrics(crowd, res, gw))
        if artifacts:
            arts.update(guest_tracks(crowd, frame))
    m.update(errs)
    return m, res, arts


LOST_M = 0.25  # "goal reached" by the estimate but farther than this from the goal in truth


def verdict(res, m) -> tuple[str, str, str]:
    """The drive's verdict (``navigation.skill.nav_failure``), then the truth check."""
    from waiter_cli.navigation.skill import nav_failure

    failure = nav_failure(res)
    if failure is not None:
        return "fail", failure.stage, failure.reason
    if m["pos_error_mm"] > 1000 * LOST_M:
        return "fail", "localisation", (f"goal reached in the estimate but {m['pos_error_mm'] / 1000:.2f} m from it "
                                        f"in truth (localisation lost)")
    return "pass", "", ""


class Navigation(CampaignKind):
    name = "navigation"
    description = "drive to the same goal repeatedly (thesis Table 7)"
    profiles = with_ideal(PROFILES)
    default_profile = "safe"
    key_metrics = ("pos_error_mm", "yaw_error_rad", "nav_time_s", "max_speed")
    params_model = NavigationParams
    coupled = COUPLED

    def make_params(self, profile: str, overrides: dict[str, Any], scenario=None, load=None):
        from waiter_cli.campaigns.errors import with_errors

        return make_params(self.params_model, *with_errors(profile, overrides, "safe"))

    def input_files(self, params, resolved) -> dict[str, Path]:
        from waiter_cli.campaigns.navigation.maps import map_files

        worlds = {w.name: w for w in [resolved.world] + [w for _, w in resolved.scenarios.values()]}
        return {k: v for w in worlds.values() for k, v in map_files(params.map, w).items()}

    def run_trial(self, ctx: TrialContext) -> TrialResult:
        p: NavigationParams = ctx.params
        m, res, arts = drive_trial(ctx, ctx.resolved.scenario, ctx.resolved.world, p.goal, p.nav, p.map, p.artifacts)
        status, stage, reason = verdict(res, m)
        return TrialResult(status, m, stage, reason, arts)

    def tables(self, rows, resolved):
        from waiter_cli.campaigns.navigation.report import table7

        return table7(rows, resolved)

    def terminal_table(self, rows, resolved):
        from waiter_cli.campaigns.navigation.report import table7_terminal

        return table7_terminal(rows, resolved)

    def plots(self, rows, out_dir, resolved, artifacts_dir):
        from waiter_cli.campaigns.navigation.report import nav_plots

        return nav_plots(rows, out_dir, resolved, artifacts_dir, scatter=True)

    def summary(self, rows):
        from waiter_cli.campaigns.navigation.report import table7_summary

        return table7_summary(rows)


KIND = Navigation()
