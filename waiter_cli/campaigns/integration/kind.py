"""``integration``: perceive, pick, carry across the cafe, place (thesis Table 9), driven by a
py_trees behaviour tree (:mod:`waiter_cli.integration.tree`).

Task description: build the configuration's world (``thesis start``: the robot where the
thesis put it, 0.57 m in front of the tray; ``from the cafe``: elsewhere in the cafe, the
tree starts with GoToTrayTable), load the navigation map (``scenarios/maps/WORLD.yaml``),
and tick the tree until it finishes. Each leaf wraps one skill; the tray is held only by
the friction of the closed fingers while the base drives on its wheels within the
profile's speed and acceleration limits; the place is on ``params.place.table``.

Randomizations (per trial seed): the robot's start and the tray's placement jitter
(``placement``), depth noise (``camera``, a suffixed stream per retry and per look), RANSAC
(``ransac``), IK restarts (``ik``), OMPL (``planner``: seeded once per process, each trial
in a fresh one), LiDAR, odometry slip and the particle filter per drive (``lidar/<leaf>``, ...).

Success conditions: the tree's root succeeds (every leaf's skill returned no Failure) and no
collision happened (the robot or the held tray against the world; the tray against its
grippers is none). The row's ``failure_stage`` is the deepest leaf that failed in the tick
where the root failed, ``failure_reason`` its message (the skill's ``stage: reason``),
``skill_stage`` the skill's own stage; ``bt_ticks``, ``bt_path``; the trace of every status
change goes to ``artifacts/trial_NNNN/bt.json`` with the final tree and what the navigator
did on each drive (``nav_events``: replans, recoveries, in trial time).
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from waiter_cli.campaigns.base import CampaignKind, TrialContext, TrialResult
from waiter_cli.campaigns.errors import profiles as with_ideal
from waiter_cli.campaigns.configurations import configuration_for
from waiter_cli.campaigns.integration.params import DEFAULT_CONFIGURATIONS, PROFILES, IntegrationParams, make_params


class Integration(CampaignKind):
    name = "integration"
    description = "perceive, pick, carry across the cafe, place, by a behaviour tree (thesis Table 9)"
    profiles = with_ideal(PROFILES)
    default_profile = "default"
    fresh_process = True  # OMPL's global RNG is seeded once per process
    params_model = IntegrationParams
    default_scenario = DEFAULT_CONFIGURATIONS[0]["scenario"]  # the default list is for it
    key_metrics = ("sim_time_s", "carry_max_tilt_deg", "place_error_mm", "nav_time_s")

    def make_params(self, profile: str, overrides: dict[str, Any], scenario=None, load=None):
        from waiter_cli.campaigns.errors import with_errors

        return make_params(*with_errors(profile, overrides, off={"manipulation": {"servo": {"enabled": False}}}), load)

    def input_files(self, params, resolved) -> dict[str, Path]:
        from waiter_cli.campaigns.navigation.maps import map_files

        worlds = {w.name: w for w in [resolved.world] + [w for _, w in resolved.scenarios.values()]}
        return {k: v for w in worlds.values() for k, v in map_files(params.map, w).items()}

    def run_trial(self, ctx: TrialContext) -> TrialResult:
        from waiter_cli.kinematics.phoebe import use_model
        from waiter_cli.manipulation.planner import seed_ompl

        seeded = seed_ompl(ctx.stream_seed("planner"))
        p: IntegrationParams = ctx.params
        conf, _ = configuration_for(p.configurations, ctx.trial)
        t0 = time.perf_counter()
        model = p.manipulation.robot_model or ctx.resolved.scenario_for(conf.scenario)[0].robot.model
        with use_model(model):  # the robot model (the thesis profile: phoebe_thesis, the thesis's arms)
            out = _trial(ctx, p, conf, self.hooks(ctx))
        out.metrics["ompl_seeded"] = int(seeded)
        out.metrics["trial_wall_s"] = round(time.perf_counter() - t0, 3)
        return out  # trial_cpu_s: the worker's, as every kind's

    def hooks(self, ctx: TrialContext):
        """What a kind built on this one adds to the trial (``_trial``'s ``hooks``); None here."""
        return None

    def tables(self, rows, resolved):
        from waiter_cli.campaigns.integration.report import integration_tables

        return integration_tables(rows, resolved)

    def terminal_table(self, rows, resolved):
        from waiter_cli.campaigns.integration.report import table9

        return [table9(rows, resolved)]

    def plots(self, rows, out_dir, resolved, artifacts_dir):
        from waiter_cli.campaigns.integration.report import integration_plots

        return integration_plots(rows, out_dir, resolved, artifacts_dir)

    def summary(self, rows):
        from waiter_cli.campaigns.integration.report import integration_summary

        return integration_summary(rows)


def _trial(ctx: TrialContext, p: IntegrationParams, conf, hooks=None) -> TrialResult:
    """``hooks`` (the ``serving`` kind's): ``params(p, sim)`` -> the trial's params once the world
    is built, ``start(trial)`` before the tree, ``tree(trial, conf, belief)`` -> the root (None:
    Table 9's), ``finish(trial, out)`` on the result."""
    from waiter_cli.campaigns.failure_kinds import integration_kind, observe
    from waiter_cli.campaigns.navigation.maps import load_nav_map
    from waiter_cli.integration.drive_leaves import end_carry
    from waiter_cli.integration.leaves import Trial
    from waiter_cli.integration.trace import run_tree
    from waiter_cli.integration.tree import build
    from waiter_cli.manipulation.skills import ArmLog
    from waiter_cli.perception.params import PerceptionParams
    from waiter_cli.sim.calibration import apply_trial_errors
    from waiter_cli.sim.client import open_client
    from waiter_cli.sim.planning_scene import PlanningScene
    from waiter_cli.sim.world import build_world

    scen, world = ctx.resolved.scenario_for(conf.scenario)
    if getattr(conf, "place_table", ""):  # the configuration's own place table
        p = p.model_copy(update={"place": p.place.model_copy(update={"table": conf.place_table})})
    nav_map = load_nav_map(p.map, world)
    pipe = PerceptionParams.model_validate(p.pipelines[conf.name])
    t0 = time.perf_counter()
    with open_client(gui=ctx.gui, timestep=scen.physics.timestep) as client:
        sim = build_world(client, scen, world, ctx.rng("placement"))
        errs = apply_trial_errors(ctx, sim, p.errors)
        if hooks is not None:
            p = hooks.params(p, sim)
        scene = PlanningScene(sim.world, obstacles=(scen.tray.table,))  # with the scenario's extra objects
        trial = Trial(ctx, p, conf, sim, scene, nav_map.grid, pipe, log=ArmLog(), map_frame=nav_map.frame,
                      map_surface=nav_map.surface)
        trial.metrics.update(errs)
        crowd = None
        if scen.guests is not None:  # people walking (issue 29's busy cafe; their own random stream)
            from waiter_cli.campaigns.integration.guests import add_guests

            crowd = add_guests(trial)
        try:
            st = scen.robot.start  # where the robot believes it starts (no localisation before the first drive)
            if hooks is not None:
                hooks.start(trial)
            root = hooks.tree(trial, conf, (st.x, st.y, st.yaw)) if hooks is not None else None
            if root is None:
                root = build(trial, conf.go_to_tray_table, (st.x, st.y, st.yaw))
            res = run_tree(root)
            end_carry(trial)
            obs = observe(sim, scen.tray.table)  # for failure_kind only
        finally:
            if trial.carry is not None:
                trial.carry.__exit__(None, None, None)
            scene.close()
            if crowd is not None:
                crowd.detach()
    wall = time.perf_counter() - t0
    out = _result(ctx, p, conf, scen, trial, res, wall)
    if crowd is not None:
        from waiter_cli.campaigns.integration.guests import guest_artifacts, guest_metrics

        out.metrics.update(guest_metrics(crowd, trial))
        if p.artifacts:
            out.artifacts.update(guest_artifacts(crowd, trial))
    stages = [str(s) for s in trial.log.monitor.stage]
    out.metrics["failure_kind"] = "" if out.status == "pass" else \
        integration_kind(out.failure_stage, out.metrics.get("skill_stage", ""), out.metrics, trial.log.metrics, obs, stages)
    return hooks.finish(trial, out) if hooks is not None else out


def _result(ctx, p, conf, scen, trial, res, wall) -> TrialResult:
    m: dict[str, Any] = {"configuration": conf.name, "tray_table": scen.tray.table, "place_table": p.place.table,
                         "skill_stage": "", "bt_ticks": res.bt_ticks, "bt_path": res.bt_path,
                         "sim_time_s": round(trial.clock, 3), "nav_time_s": 0.0, "path_length_m": 0.0,
                         "collisions": trial.collisions, "collided_with": ",".join(trial.collided_with),
                         "carry_max_tilt_deg": float("nan"), "tray_slip_mm": float("nan"),
                         "carry_min_clearance_m": float("nan"), "place_error_mm": float("nan"),
                         "place_final_tilt_deg": float("nan"), "released": 0}
    m.update(trial.metrics)
    arm = trial.log.metrics
    for k in ("plan_s", "ik_s", "mirrored", "perceived_yaw_deg", "approach_max_force_n", "lift_height_m",
              "max_tilt_deg", "place_table_force_n", "final_tilt_deg", "final_height_err_mm"):
        if k in arm:
            m[f"arm_{k}" if not k.startswith("arm") else k] = arm[k]
    m.update({k: v for k, v in arm.items() if k.startswith("servo_")})  # the pre-grasp look's offsets (issue 26)
    m["build_wall_s"] = round(wall, 3)
    arts = {}
    if p.artifacts:
        s = trial.samples
        order = np.argsort(np.asarray(s["t"], float), kind="stable")
        arts = {"t": np.asarray(s["t"], float)[order], "tilt": np.asarray(s["tilt"], float)[order],
                "z": np.asarray(s["z"], float)[order], "phase": np.asarray(s["phase"])[order],
                "driven": np.asarray(trial.driven, dtype=np.float32).reshape(-1, 3),
                "phases": np.asarray([f"{n}:{a}:{b}" for n, a, b in trial.phases])}
    arts["bt_json"] = np.frombuffer(json.dumps({
        "trial": ctx.trial, "configuration": conf.name, "status": res.status, "ticks": res.bt_ticks,
        "path": res.bt_path, "failure_stage": res.failure_stage, "failure_reason": res.failure_reason,
        "events": res.events, "nav_events": trial.nav_events, "tree": res.tree_unicode,
        "tree_html": res.tree_html}, indent=1).encode(), np.uint8)
    if res.status != "SUCCESS":
        return TrialResult("fail", m, res.failure_stage, res.failure_reason, arts)
    if trial.collisions:
        return TrialResult("fail", m, "collision", f"{trial.collisions} contact(s) with {m['collided_with']}", arts)
    return TrialResult("pass", m, "", "", arts)


KIND = Integration()
