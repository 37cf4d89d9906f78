"""The workspace study's sampling (tray placements, table heights, robot starts) and its report."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from waiter_cli.campaigns.manipulation.workspace import WorkspaceSampling, sample_setup
from waiter_cli.campaigns.manipulation.workspace_report import workspace_blocks, workspace_plot
from waiter_cli.config.resolve import load_scenario
from waiter_cli.config.world import World
from waiter_cli.errors import UserError
from waiter_cli.report.render import to_markdown

ORIGIN = Path("scenarios/x.yaml")


def _cafe():
    return load_scenario("cafe", ORIGIN)


def test_table_height_is_a_scenario_variant_of_the_tray_table():
    scen, world = load_scenario({"extends": "cafe", "tray": {"table_height": 0.70}}, ORIGIN)
    assert world.surface_height("tray_table") == pytest.approx(0.70)
    assert world.surface_height("serving_table") == pytest.approx(0.637)  # same type, its own height kept
    with pytest.raises(UserError, match=r"tray.table_height"):
        load_scenario({"extends": "cafe", "tray": {"table_height": 0.05}}, ORIGIN)
    boxed = World(name="w", interior={"x": [0, 2], "y": [0, 2]},
                  objects=[{"name": "crate", "shape": "box", "size": [0.4, 0.4, 0.6], "pose": {"x": 1, "y": 1, "z": 0.3}}])
    with pytest.raises(ValueError, match="'crate' is not a table"):
        boxed.with_surface_height("crate", 0.7)


def test_sampling_is_seeded_stratified_and_puts_the_robot_in_front_of_the_edge():
    scen, world = _cafe()
    ws = WorkspaceSampling()
    a = [sample_setup(ws, scen, world, i, np.random.default_rng([7, i]))[2] for i in range(8)]
    b = [sample_setup(ws, scen, world, i, np.random.default_rng([7, i]))[2] for i in range(8)]
    assert a == b
    assert [c["table_height_m"] for c in a] == [0.60, 0.65, 0.70, 0.75] * 2
    for i, cols in enumerate(a):
        s, w, _ = sample_setup(ws, scen, world, i, np.random.default_rng([7, i]))
        assert w.surface_height("tray_table") == pytest.approx(cols["table_height_m"])
        # the cafe's tray table is a 0.4 m square at (2.0, 6.0) and the robot comes from -y
        assert 6.0 - 0.2 - s.robot.start.y == pytest.approx(cols["start_distance_m"], abs=1e-3)
        assert 0.45 <= cols["start_distance_m"] <= 0.65 and abs(cols["start_yaw_deg"]) <= 5.0
        assert s.robot.start_jitter.xy == 0 and s.tray.jitter.yaw_deg == 0
        assert s.tray.pose.y - 6.0 == pytest.approx(cols["tray_dx_mm"] / 1000, abs=1e-3)   # dx: away from the robot
        assert 2.0 - s.tray.pose.x == pytest.approx(cols["tray_dy_mm"] / 1000, abs=1e-3)   # dy: its left is -x
        assert math.degrees(s.tray.pose.yaw) == pytest.approx(cols["tray_yaw_deg"], abs=0.01)
        assert abs(cols["tray_yaw_deg"]) <= 15.0


def test_workspace_table_and_plot(tmp_path):
    rows = [{"status": st, "failure_stage": stage, "failure_reason": why, "configuration": conf,
             "table_height_m": h, "tray_dx_mm": 10.0 * k, "tray_dy_mm": -5.0 * k, "tray_yaw_deg": k}
            for k, (st, stage, why, conf, h) in enumerate([
                ("pass", "", "", "Tray1", 0.60), ("fail", "reach", "table too high for the right arm", "Tray1", 0.75),
                ("fail", "grasp", "no finger", "Tray1", 0.60), ("pass", "", "", "Tray2", 0.75)])]
    md = to_markdown(workspace_blocks(rows))
    assert "| Tray1 | 0.6 | 2 | 1 | 0 |" in md and "| Tray1 | 0.75 | 1 | 0 | 1 |" in md
    assert "table too high for the right arm" in md and "grasp 1" in md
    png = workspace_plot(rows, tmp_path)
    assert png.name == "workspace.png" and png.stat().st_size > 10_000
