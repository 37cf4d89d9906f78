"""``perception``: locate the tray's two handles in the Xtion cloud (thesis Table 5, Fig. 25).

Task description: build the scene (robot, table, tray), point the PTU at the tray
(LookAtTheTray: pan 0, tilt -0.7), capture k depth frames, express each cloud in
base_footprint through the robot's own kinematics (Pinocchio, from the measured PTU
angles, not from ground truth), run the pipeline and average the k estimates.

Randomizations (per trial seed): the depth noise of every frame (stream ``camera``), the
RANSAC draws (``ransac``), the tray's placement jitter if the scenario has one (``placement``).

Success conditions: both handles found, each within ``tolerance_m`` (the gripper's slack,
11.5 mm) of the ground-truth handle point of the tray's actual pose; ground truth is read
only here, for scoring.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from waiter_cli.campaigns.base import CampaignKind, TrialContext, TrialResult
from waiter_cli.campaigns.errors import profiles as with_ideal
from waiter_cli.campaigns.perception.params import PROFILES, PerceptionCampaignParams, make_params

AXES = ("x", "y", "z")
SIDES = ("left", "right")


def _round(v: float) -> float:
    return round(float(v), 6)


class Perception(CampaignKind):
    name = "perception"
    description = "tray handle detection in the depth cloud (thesis Table 5)"
    profiles = with_ideal(PROFILES)
    default_profile = "default"
    key_metrics = ("left_err_3d_mm", "right_err_3d_mm")

    def make_params(self, profile: str, overrides: dict[str, Any], scenario=None,
                    load=None) -> PerceptionCampaignParams:
        from waiter_cli.campaigns.errors import with_errors

        return make_params(*with_errors(profile, overrides), scenario)

    def run_trial(self, ctx: TrialContext) -> TrialResult:
        from waiter_cli.perception.skill import look_and_locate
        from waiter_cli.sim.calibration import apply_trial_errors
        from waiter_cli.sim.client import open_client
        from waiter_cli.sim.world import build_world

        p: PerceptionCampaignParams = ctx.params
        scen, world = ctx.resolved.scenario, ctx.resolved.world
        t0 = time.perf_counter()
        with open_client(gui=ctx.gui, timestep=scen.physics.timestep) as client:
            sim = build_world(client, scen, world, ctx.rng("placement"))
            errs = apply_trial_errors(ctx, sim, p.errors)
            sim.stage = "perceive"  # for the recording
            setup_s = time.perf_counter() - t0
            sensed = look_and_locate(ctx, sim, scen.sensors.camera, p.pipeline, p.ptu.pan, p.ptu.tilt,
                                     p.ptu_settle_s)
            actual = sim.handles_in_base() if sim.tray_id is not None else None
        timings = {"setup_s": setup_s, **sensed.timings}
        out = self._score(sensed.estimate, actual, p, timings, sensed.points, sensed.readings[-1])
        out.metrics.update(errs)
        return out

    def _score(self, est, actual, p, timings, points, last) -> TrialResult:
        m: dict[str, Any] = {}
        for side in SIDES:
            for i, ax in enumerate(AXES):
                m[f"{side}_actual_{ax}"] = _round(actual[side][i]) if actual is not None else np.nan
        for side in SIDES:
            comp = getattr(est, side)
            for i, ax in enumerate(AXES):
                m[f"{side}_computed_{ax}"] = _round(comp[i]) if comp is not None else np.nan
        errs = {}
        for side in SIDES:
            for ax in AXES:
                m[f"{side}_err_{ax}_mm"] = _round(1000 * (m[f"{side}_computed_{ax}"] - m[f"{side}_actual_{ax}"]))
            e3 = float(np.sqrt(sum(m[f"{side}_err_{ax}_mm"] ** 2 for ax in AXES)))
            m[f"{side}_err_3d_mm"] = _round(e3)
            errs[side] = e3
        for key, n in est.n_points.items():
            m[f"n_{key}"] = int(n)
        m.update({k: round(v, 5) for k, v in timings.items()})
        artifacts = {}
        if last.tray_points is not None:
            artifacts["cloud"] = points[:: max(1, len(points) // 30000)].astype(np.float32)
            artifacts["tray"] = last.tray_points.astype(np.float32)
            for side, pts in last.handle_points.items():
                artifacts[f"handle_{side}"] = np.asarray(pts, dtype=np.float32)
        for side in SIDES:
            if getattr(est, side) is not None:
                artifacts[f"computed_{side}"] = np.asarray(getattr(est, side))
            if actual is not None:
                artifacts[f"actual_{side}"] = np.asarray(actual[side])
        if not est.found:
            return TrialResult("fail", m, "perception", est.reason or "handles not found", artifacts)
        if actual is None:
            return TrialResult("fail", m, "perception", "handles reported but no tray in the scene", artifacts)
        bad = [s for s in SIDES if not errs[s] <= 1000 * p.tolerance_m]
        if bad:
            reason = "; ".join(f"{s} handle error {errs[s]:.1f} mm > {1000 * p.tolerance_m:.1f} mm" for s in bad)
            return TrialResult("fail", m, "perception", reason, artifacts)
        return TrialResult("pass", m, artifacts=artifacts)

    def tables(self, rows: list[dict], resolved: dict) -> list:
        from waiter_cli.campaigns.perception.report import perception_tables

        return perception_tables(rows, resolved)

    def terminal_table(self, rows: list[dict], resolved: dict) -> list:
        from waiter_cli.campaigns.perception.report import perception_terminal_table

        return perception_terminal_table(rows)

    def plots(self, rows: list[dict], out_dir: Path, resolved: dict, artifacts_dir: Path) -> list[Path]:
        from waiter_cli.campaigns.perception.report import perception_plots

        return perception_plots(rows, out_dir, artifacts_dir)

    def summary(self, rows: list[dict]) -> dict[str, Any]:
        out = {}
        for side in SIDES:
            vals = [r[f"{side}_err_3d_mm"] for r in rows if np.isfinite(r.get(f"{side}_err_3d_mm", np.nan))]
            if vals:
                out[f"{side}_err_3d_mm"] = {"mean": float(np.mean(vals)), "max": float(np.max(vals)),
                                            "found": len(vals)}
        return out


KIND = Perception()
