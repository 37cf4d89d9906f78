"""Workspace sampling for the manipulation kind: where the tray stands and where the robot
starts, drawn per trial (``params.workspace``; ``campaigns/manipulation_workspace.yaml``).

A trial's setup is made from its configuration's scenario before the world is built:

* the tray table's surface height, one of ``table_heights`` (stratified: the k-th trial of a
  configuration takes height k mod n, so every height gets the same share), applied as the
  scenario variant ``tray.table_height`` (the robot's map has the same table);
* the tray's centre offset from the centre of the table top, in the frame of the robot's nominal approach
  (``tray_dx`` away from the robot, ``tray_dy`` to its left), uniform in the given ranges,
  and its yaw offset, uniform in +-``tray_yaw_deg``;
* the robot's start: on the line from the table centre towards the scenario's nominal start,
  ``start_distance`` from the table's edge (uniform in the range), ``start_lateral`` to the
  side and ``start_yaw_deg`` off facing the table centre -- where a navigation stop in front
  of the table would leave it.

The scenario's own jitter is switched off: the sampled pose replaces it. Everything comes
from the trial's ``workspace`` stream, so the same seed gives the same placement. The row
gets the sampled values as columns (``tray_dx_mm``, ``tray_dy_mm``, ``tray_yaw_deg``,
``table_height_m``, ``start_distance_m``, ``start_lateral_mm``, ``start_yaw_deg``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from pydantic import Field, model_validator

from waiter_cli.config.base import Strict
from waiter_cli.config.scenario import Jitter, Pose2D, Scenario
from waiter_cli.config.outlines import top_outline
from waiter_cli.config.world import World

Range = tuple[float, float]


class WorkspaceSampling(Strict):
    """Per-trial tray placements, table heights and robot starts (metres, degrees)."""

    table_heights: list[float] = Field(default_factory=lambda: [0.60, 0.65, 0.70, 0.75], min_length=1,
                                       description="surface heights of the tray table, taken in turn")
    tray_dx: Range = Field((-0.08, 0.08), description="tray centre offset away from the robot (m)")
    tray_dy: Range = Field((-0.08, 0.08), description="tray centre offset to the robot's left (m)")
    tray_yaw_deg: float = Field(15.0, ge=0, le=90)
    start_distance: Range = Field((0.45, 0.65), description="robot centre to the table's near edge (m)")
    start_lateral: float = Field(0.05, ge=0, description="robot offset to the side, uniform in +-this (m)")
    start_yaw_deg: float = Field(5.0, ge=0, le=45)

    @model_validator(mode="after")
    def _ordered(self):
        for name in ("tray_dx", "tray_dy", "start_distance"):
            lo, hi = getattr(self, name)
            if lo > hi:
                raise ValueError(f"{name}: expected [min, max] with min <= max")
        if self.start_distance[0] <= 0:
            raise ValueError("start_distance: the robot must start in front of the table (> 0)")
        if min(self.table_heights) <= 0.2:
            raise ValueError("table_heights: every height must be above 0.2 m")
        return self


def sample_setup(ws: WorkspaceSampling, scenario: Scenario, world: World, index: int,
                 rng: np.random.Generator) -> tuple[Scenario, World, dict[str, Any]]:
    """The scenario and world of one workspace trial (``index``: the trial's number within its
    configuration) and the sampled values as row columns."""
    if scenario.tray is None:
        raise ValueError(f"scenario {scenario.name!r}: the workspace sampling needs a tray")
    tray = scenario.tray
    height = float(ws.table_heights[index % len(ws.table_heights)])
    u_dx, u_dy, u_yaw, u_d, u_lat, u_syaw = (float(v) for v in rng.uniform(0.0, 1.0, size=6))
    lerp = lambda r, t: float(r[0] + (r[1] - r[0]) * t)
    tray_dx, tray_dy = lerp(ws.tray_dx, u_dx), lerp(ws.tray_dy, u_dy)
    tray_dyaw = math.radians(ws.tray_yaw_deg) * (2 * u_yaw - 1)
    dist = lerp(ws.start_distance, u_d)
    lateral = ws.start_lateral * (2 * u_lat - 1)
    dyaw = math.radians(ws.start_yaw_deg) * (2 * u_syaw - 1)

    obj = world.object(tray.table)
    c = np.array([obj.pose.x, obj.pose.y])
    nominal = np.array([scenario.robot.start.x, scenario.robot.start.y])
    u = nominal - c
    if np.linalg.norm(u) < 1e-6:
        raise ValueError(f"scenario {scenario.name!r}: the robot's start is on the tray table's centre")
    u /= np.linalg.norm(u)                      # table centre -> robot
    fwd = -u                                    # the robot's facing direction at its nominal stance
    left = np.array([-fwd[1], fwd[0]])
    facing = math.atan2(fwd[1], fwd[0])
    pos = c + u * (top_outline(world, tray.table).edge_distance(u) + dist) + left * lateral
    robot = scenario.robot.model_copy(update={"start": Pose2D(x=float(pos[0]), y=float(pos[1]), yaw=facing + dyaw),
                                              "start_jitter": Jitter()})
    tc = c + fwd * tray_dx + left * tray_dy
    tray_new = tray.model_copy(update={"pose": Pose2D(x=float(tc[0]), y=float(tc[1]), yaw=tray.pose.yaw + tray_dyaw),
                                       "jitter": Jitter(), "table_height": height})
    scen = scenario.model_copy(update={"robot": robot, "tray": tray_new})
    cols = {"table_height_m": round(height, 3), "tray_dx_mm": round(1000 * tray_dx, 1),
            "tray_dy_mm": round(1000 * tray_dy, 1), "tray_yaw_deg": round(math.degrees(tray_dyaw), 2),
            "start_distance_m": round(dist, 4), "start_lateral_mm": round(1000 * lateral, 1),
            "start_yaw_deg": round(math.degrees(dyaw), 2)}
    return scen, world.with_surface_height(tray.table, height), cols


__all__ = ["WorkspaceSampling", "sample_setup"]
