"""``manipulation``: lift the tray with both arms, keep it level, set it down (thesis Table 6).

One campaign, several configurations (Tray1, Tray2): ``params.configurations`` lists them
in order with a scenario and a trial count each; trial i runs the configuration whose
range contains i (Tray1: 0..29, Tray2: 30..59 by default) and its row names it in
``configuration``. A trial: build the configuration's world (seeded base-pose and tray
jitter), LookAtTheTray (PTU 0, -0.7), capture k depth frames, ``locate_handles``, and drive
the pick with the DETECTED handle points (never ground truth) through
``waiter_cli.manipulation.pick``. OMPL is seeded per trial (``stream_seed('planner')``) in
a fresh process per trial, so the same seed gives the same row.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from waiter_cli.campaigns.base import CampaignKind, TrialContext, TrialResult
from waiter_cli.campaigns.configurations import configuration_for
from waiter_cli.campaigns.manipulation.params import PROFILES, ManipulationCampaignParams, make_params


class Manipulation(CampaignKind):
    name = "manipulation"
    description = "dual-arm tray pick and place, Tray1 and Tray2 (thesis Table 6)"
    profiles = tuple(PROFILES)
    default_profile = "default"
    fresh_process = True  # OMPL's global RNG is seeded once per process, before any OMPL object
    params_model = ManipulationCampaignParams

    def make_params(self, profile: str, overrides: dict[str, Any], scenario=None, load=None):
        return make_params(profile, overrides, load)

    # ------------------------------------------------------------------- trial
    def run_trial(self, ctx: TrialContext) -> TrialResult:
        from waiter_cli.manipulation.planner import seed_ompl

        seeded = seed_ompl(ctx.stream_seed("planner"))
        p: ManipulationCampaignParams = ctx.params
        conf, _ = configuration_for(p.configurations, ctx.trial)
        scen, world = ctx.resolved.scenario_for(conf.scenario)
        t0 = time.perf_counter()
        out = self._trial(ctx, p, conf, scen, world)
        out.metrics["ompl_seeded"] = int(seeded)
        out.metrics["trial_wall_s"] = round(time.perf_counter() - t0, 3)
        out.metrics = {"configuration": conf.name, **out.metrics}
        return out

    def _trial(self, ctx, p, conf, scen, world) -> TrialResult:
        from waiter_cli.perception.skill import look_and_locate
        from waiter_cli.manipulation.pick import PickPlace
        from waiter_cli.manipulation.sim_scene import PlanningScene
        from waiter_cli.perception.params import PerceptionParams
        from waiter_cli.sim.client import open_client
        from waiter_cli.sim.world import build_world

        m: dict[str, Any] = {}
        t0 = time.perf_counter()
        pipe = PerceptionParams.model_validate(p.pipelines[conf.name])
        with open_client(gui=ctx.gui, timestep=scen.physics.timestep) as client:
            sim = build_world(client, scen, world, ctx.rng("placement"))
            est = look_and_locate(ctx, sim, scen.sensors.camera, pipe, p.ptu.pan, p.ptu.tilt,
                                  p.ptu_settle_s).estimate
            actual = sim.handles_in_base()
            m["perception_s"] = round(time.perf_counter() - t0, 4)
            bx, by, byaw = sim.robot.base_pose()
            st = scen.robot.start
            m["base_err_x_mm"] = round(1000 * (bx - st.x), 3)
            m["base_err_y_mm"] = round(1000 * (by - st.y), 3)
            m["base_err_yaw_deg"] = round(float(np.degrees(byaw - st.yaw)), 4)
            if not est.found:
                return TrialResult("fail", m, "perception", f"handles not found ({est.reason})")
            for side in ("left", "right"):
                m[f"{side}_handle_err_mm"] = round(1000 * float(np.linalg.norm(getattr(est, side) - actual[side])), 3)
            scene = PlanningScene(world, (st.x, st.y, st.yaw), None, None)
            try:
                pick = PickPlace(sim, scene, p, ctx.rng("ik"))
                outcome = pick.run(est.right, est.left)
            finally:
                scene.close()
        m.update({k: (round(v, 5) if isinstance(v, float) else v) for k, v in outcome.metrics.items()})
        m["plan_s"] = round(m.get("plan_s", 0.0), 4)
        m["plan_length_rad"] = round(m.get("plan_length_rad", 0.0), 4)
        m["planner"] = p.planner.name
        m.setdefault("lift_height_m", float("nan"))
        m.setdefault("max_tilt_deg", 0.0)
        mon = outcome.monitor
        arts = {}
        if mon is not None and mon.t:
            arts = {"t": np.asarray(mon.t), "tilt": np.asarray(mon.tilt), "z": np.asarray(mon.z),
                    "roll": np.asarray(mon.roll), "pitch": np.asarray(mon.pitch),
                    "stage": np.asarray(mon.stage)}
        return TrialResult(outcome.status, m, outcome.stage, outcome.reason, arts)

    # ------------------------------------------------------------------ output
    def tables(self, rows: list[dict], resolved: dict) -> str:
        from waiter_cli.campaigns.manipulation.report import manipulation_tables

        return manipulation_tables(rows, resolved)

    def terminal_table(self, rows: list[dict], resolved: dict) -> str:
        from waiter_cli.campaigns.manipulation.report import table6

        return table6(rows, resolved)

    def plots(self, rows: list[dict], out_dir: Path, resolved: dict, artifacts_dir: Path) -> list[Path]:
        from waiter_cli.campaigns.manipulation.report import manipulation_plots

        return manipulation_plots(rows, out_dir, artifacts_dir)

    def summary(self, rows: list[dict]) -> dict[str, Any]:
        from waiter_cli.campaigns.manipulation.report import manipulation_summary

        return manipulation_summary(rows)


KIND = Manipulation()
