"""``manipulation``: lift the tray with both arms, keep it level, set it down (thesis Table 6).

One campaign, several configurations (Tray1, Tray2): ``params.configurations`` lists them
in order with a scenario and a trial count each; trial i runs the configuration whose
range contains i (Tray1: 0..29, Tray2: 30..59 by default) and its row names it in
``configuration``.

Task description: build the configuration's world, then the skills ``perceive``
(LookAtTheTray: pan 0, tilt -0.7, k depth frames, ``locate_handles``) -> ``pick`` with the
DETECTED handle points (never ground truth) -> ``align`` (default profile: a stance searched
from the perceived handles, driven to on the wheels with odometry, the handles looked at
again; no stance = failure stage ``reach``) -> ``pick`` -> ``place`` on the same table. The
planning scene has the robot at the base pose it believes (the nominal start plus the
odometry of the alignment: no localisation here). For scoring only: the true residual of
the aligned base relative to the tray (``true_residual_*``), the re-looked handles' error
(``relook_*_handle_err_mm``) and the believed base pose's error (``belief_err_*``: the
planning scene's table is off by it).

Randomizations (per trial seed): the robot's start and the tray's placement jitter
(stream ``placement``), the depth noise (``camera``), the RANSAC draws (``ransac``), the IK
restarts (``ik``), the stance search and the odometry noise (``align``) and OMPL (``planner``: seeded once per process, each trial runs in a
fresh one, so the same seed gives the same row).

Success conditions: no skill returns a Failure; the first one is the row's failure stage
and reason (perception, reach, align, ik, planning, cartesian_path, handle_collision, grasp,
unequal_arms, dropped, place_collision): the tray rises at least ``lift_m - drop_m``, tilts
at most ``tilt_deg`` while carried, and ends released, resting on the table (within
``on_table_m``) and level (within ``level_deg``).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from waiter_cli.campaigns.base import CampaignKind, TrialContext, TrialResult
from waiter_cli.campaigns.errors import profiles as with_ideal
from waiter_cli.campaigns.configurations import configuration_for
from waiter_cli.campaigns.manipulation.params import (DEFAULT_CONFIGURATIONS, PROFILES, ManipulationCampaignParams,
                                                      make_params)


class Manipulation(CampaignKind):
    name = "manipulation"
    description = "dual-arm tray pick and place, Tray1 and Tray2 (thesis Table 6)"
    profiles = with_ideal(PROFILES)
    default_profile = "default"
    fresh_process = True  # OMPL's global RNG is seeded once per process, before any OMPL object
    params_model = ManipulationCampaignParams
    default_scenario = DEFAULT_CONFIGURATIONS[0]["scenario"]  # the default list is for it
    key_metrics = ("plan_s", "plan_length_rad", "max_tilt_deg", "left_handle_err_mm")

    def make_params(self, profile: str, overrides: dict[str, Any], scenario=None, load=None):
        from waiter_cli.campaigns.errors import with_errors

        return make_params(*with_errors(profile, overrides, off={"servo": {"enabled": False}}), load)

    # ------------------------------------------------------------------- trial
    def run_trial(self, ctx: TrialContext) -> TrialResult:
        from waiter_cli.kinematics.phoebe import use_model
        from waiter_cli.manipulation.planner import seed_ompl

        seeded = seed_ompl(ctx.stream_seed("planner"))
        p: ManipulationCampaignParams = ctx.params
        conf, index = configuration_for(p.configurations, ctx.trial)
        scen, world = ctx.resolved.scenario_for(conf.scenario)
        sampled: dict[str, Any] = {}
        if p.workspace is not None:  # the workspace study: this trial's placement, table height and start
            from waiter_cli.campaigns.manipulation.workspace import sample_setup

            scen, world, sampled = sample_setup(p.workspace, scen, world, index, ctx.rng("workspace"))
        t0 = time.perf_counter()
        with use_model(p.robot_model or scen.robot.model):  # the robot model (thesis profile: phoebe_thesis)
            out = self._trial(ctx, p, conf, scen, world)
        _failure_kind(out)
        out.metrics["ompl_seeded"] = int(seeded)
        out.metrics["trial_wall_s"] = round(time.perf_counter() - t0, 3)
        out.metrics = {"configuration": conf.name, **sampled, **out.metrics}
        return out

    def _trial(self, ctx, p, conf, scen, world) -> TrialResult:
        from waiter_cli.manipulation.skills import ArmLog, align, pick, place
        from waiter_cli.perception.params import PerceptionParams
        from waiter_cli.perception.skill import perceive
        from waiter_cli.sim.calibration import apply_trial_errors
        from waiter_cli.campaigns.failure_kinds import observe
        from waiter_cli.sim.client import open_client
        from waiter_cli.sim.planning_scene import PlanningScene
        from waiter_cli.sim.world import build_world
        from waiter_cli.skills import failed

        m: dict[str, Any] = {}
        t0 = time.perf_counter()
        pipe = PerceptionParams.model_validate(p.pipelines[conf.name])
        log = ArmLog()
        with open_client(gui=ctx.gui, timestep=scen.physics.timestep) as client:
            sim = build_world(client, scen, world, ctx.rng("placement"))
            m.update(apply_trial_errors(ctx, sim, p.errors, p.error_budget))
            sim.stage = "perceive"  # for the recording (the pick's stages: the executor's)
            sensed = perceive(ctx, sim, scen.sensors.camera, pipe, p.ptu.pan, p.ptu.tilt, p.ptu_settle_s)
            actual = sim.handles_in_base()
            m["perception_s"] = round(time.perf_counter() - t0, 4)
            bx, by, byaw = sim.robot.base_pose()
            st = scen.robot.start
            m["base_err_x_mm"] = round(1000 * (bx - st.x), 3)
            m["base_err_y_mm"] = round(1000 * (by - st.y), 3)
            m["base_err_yaw_deg"] = round(float(np.degrees(byaw - st.yaw)), 4)
            if failed(sensed):
                return TrialResult("fail", m, sensed.stage, sensed.reason)
            est = sensed.estimate
            for side in ("left", "right"):
                m[f"{side}_handle_err_mm"] = round(1000 * float(np.linalg.norm(getattr(est, side) - actual[side])), 3)
            scene = PlanningScene(world)
            try:
                scene.set_base_pose(st.x, st.y, st.yaw)  # where the robot believes it is: no localisation here
                look = lambda aim: _relook(ctx, sim, scen, pipe, p, aim)  # noqa: E731
                t1 = time.perf_counter()
                sim.stage = "align"
                res = align(sim, scene, p, ctx.rng("align"), est.right, est.left, (st.x, st.y, st.yaw), look, log)
                m["align_wall_s"] = round(time.perf_counter() - t1, 4)
                if not failed(res):
                    if p.align:
                        m.update(_true_residual(sim, res.log.metrics))
                        now = sim.handles_in_base()  # scoring only: the re-looked handles against the truth
                        tb = sim.robot.base_pose()  # and what the robot believes of its base against the truth
                        m["belief_err_x_mm"] = round(1000 * (res.base_belief[0] - tb[0]), 2)
                        m["belief_err_y_mm"] = round(1000 * (res.base_belief[1] - tb[1]), 2)
                        m["belief_err_yaw_deg"] = round(float(np.degrees(np.arctan2(
                            np.sin(res.base_belief[2] - tb[2]), np.cos(res.base_belief[2] - tb[2])))), 3)
                        for side in ("left", "right"):
                            m[f"relook_{side}_handle_err_mm"] = round(
                                1000 * float(np.linalg.norm(getattr(res, side) - now[side])), 3)
                    scene.set_base_pose(*res.base_belief)
                    res = pick(sim, scene, p, ctx.rng("ik"), res.right, res.left, log, res.q_seed)
                if not failed(res):
                    res = place(sim, scene, res)
            finally:
                scene.close()
            m["_obs"] = observe(sim, scen.tray.table if scen.tray else None)  # for failure_kind only
        m.update({k: (round(v, 5) if isinstance(v, float) else v) for k, v in log.metrics.items()})
        m["plan_s"] = round(m.get("plan_s", 0.0), 4)
        m["plan_length_rad"] = round(m.get("plan_length_rad", 0.0), 4)
        m["planner"] = p.planner.name
        m.setdefault("lift_height_m", float("nan"))
        m.setdefault("max_tilt_deg", 0.0)
        mon = log.monitor
        arts = {}
        if mon.t:
            arts = {"t": np.asarray(mon.t), "tilt": np.asarray(mon.tilt), "z": np.asarray(mon.z),
                    "roll": np.asarray(mon.roll), "pitch": np.asarray(mon.pitch),
                    "stage": np.asarray(mon.stage)}
        if failed(res):
            return TrialResult("fail", m, res.stage, res.reason, arts)
        return TrialResult("pass", m, "", "", arts)

    # ------------------------------------------------------------------ output
    def tables(self, rows: list[dict], resolved: dict) -> list:
        from waiter_cli.campaigns.manipulation.report import manipulation_tables

        return manipulation_tables(rows, resolved)

    def terminal_table(self, rows: list[dict], resolved: dict) -> list:
        from waiter_cli.campaigns.manipulation.report import table6

        return [table6(rows, resolved)]

    def plots(self, rows: list[dict], out_dir: Path, resolved: dict, artifacts_dir: Path) -> list[Path]:
        from waiter_cli.campaigns.manipulation.report import manipulation_plots

        return manipulation_plots(rows, out_dir, artifacts_dir)

    def summary(self, rows: list[dict]) -> dict[str, Any]:
        from waiter_cli.campaigns.manipulation.report import manipulation_summary

        return manipulation_summary(rows)


def _failure_kind(out: TrialResult) -> None:
    """The row's ``failure_kind`` (empty when it passed) from what the simulation observed
    (``campaigns.failure_kinds``); the observation itself is not a column."""
    from waiter_cli.campaigns.failure_kinds import manipulation_kind

    obs = out.metrics.pop("_obs", {})
    stages = out.artifacts.get("stage", ())
    kind = manipulation_kind(out.failure_stage, out.metrics, obs, [str(s) for s in stages]) if out.status == "fail" else ""
    out.metrics["failure_kind"] = kind


def _relook(ctx, sim, scen, pipe, p, aim=None):
    """The re-look of ``align``: perceive again (the PTU aimed at ``aim``, base frame, if
    given), (right, left) handle points or the Failure."""
    from waiter_cli.kinematics.phoebe import shared_kinematics
    from waiter_cli.perception.skill import perceive
    from waiter_cli.skills import failed

    pan, tilt = shared_kinematics().aim_ptu(aim) if aim is not None else (p.ptu.pan, p.ptu.tilt)
    sensed = perceive(ctx, sim, scen.sensors.camera, pipe, pan, tilt, p.ptu_settle_s)
    return sensed if failed(sensed) else (sensed.estimate.right, sensed.estimate.left)


def _true_residual(sim, metrics) -> dict:
    """For scoring only: the aligned base's true pose relative to the tray, minus the stance
    it aimed at (tray centre at (distance, lateral), square to the base)."""
    import math

    T = np.linalg.inv(sim.base_matrix()) @ sim.tray_pose()
    yaw = math.atan2(T[1, 0], T[0, 0]) - math.pi / 2  # tray x axis along base -y when square
    yaw = math.atan2(math.sin(yaw), math.cos(yaw))
    if abs(yaw) > math.pi / 2:  # a symmetric tray: either end may be the left one
        yaw = math.atan2(math.sin(yaw + math.pi), math.cos(yaw + math.pi))
    d, lat = metrics.get("stance_distance_m", 0.0), metrics.get("stance_lateral_m", 0.0)
    return {"true_residual_x_mm": round(1000 * (T[0, 3] - d), 2), "true_residual_y_mm": round(1000 * (T[1, 3] - lat), 2),
            "true_residual_yaw_deg": round(math.degrees(yaw), 3)}


KIND = Manipulation()
