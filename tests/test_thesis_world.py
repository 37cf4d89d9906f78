"""The thesis's Gazebo tables (scenario ``table_heights``, scenarios/cafe_thesis_gazebo.yaml) and
the octomap of the depth camera's cloud in the thesis profile's planning scene (sim/octomap.py)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from waiter_cli.config.resolve import load_scenario
from waiter_cli.errors import UserError
from waiter_cli.kinematics.phoebe import DOWN_RIGHT, mirror_right_to_left
from waiter_cli.sim.octomap import Octomap, cells, off_tables
from waiter_cli.sim.planning_scene import PlanningScene

ORIGIN = Path("scenarios/x.yaml")


def test_the_thesis_tables_stand_at_0650_and_a_bad_height_names_the_field(tmp_path):
    _, world = load_scenario("cafe_thesis_gazebo", ORIGIN)
    assert world.surface_height("tray_table") == pytest.approx(0.650)
    assert world.surface_height("serving_table") == pytest.approx(0.650)
    assert world.surface_height("cafe_table_1") == pytest.approx(0.775)  # the other tables keep theirs
    _, w2 = load_scenario({"extends": "cafe_thesis_gazebo", "tray": {"table_height": 0.637}}, ORIGIN)
    assert w2.surface_height("tray_table") == pytest.approx(0.637)  # tray.table_height wins (the sweep's variant)
    assert w2.surface_height("serving_table") == pytest.approx(0.650)
    _, plain = load_scenario("cafe_thesis", ORIGIN)
    assert plain.surface_height("tray_table") == pytest.approx(0.637)  # waiter's own scenes unchanged
    with pytest.raises(UserError, match=r"table_heights.bar_table: world 'cafe' has no table 'bar_table'"):
        load_scenario({"extends": "cafe", "table_heights": {"bar_table": 0.7}}, ORIGIN)
    bad = tmp_path / "s.yaml"
    bad.write_text("name: s\nextends: cafe\ntable_heights: {tray_table: 3.0}\n")
    r = subprocess.run([sys.executable, "-m", "waiter_cli", "validate", str(bad)], capture_output=True, text=True)
    assert r.returncode == 2
    err = r.stderr.strip().splitlines()
    assert len(err) == 1 and "s.yaml" in err[0] and "table_heights" in err[0] and "(0.2, 1.5]" in err[0]


def test_cells_bin_points_on_the_base_grid_within_range():
    pts = np.array([[0.551, 0.001, 0.705], [0.574, 0.02, 0.72], [0.576, 0.001, 0.705], [9.0, 0.0, 0.7], [np.nan, 0, 0]])
    c = cells(pts, 0.025, 3.5, origin=(0.0, 0.0, 1.1))
    assert c.shape == (2, 3)  # the first two share a cell, the far and the invalid point are out
    assert np.allclose(sorted(c[:, 0]), [0.5625, 0.5875])


def test_the_points_on_a_table_top_the_scene_holds_are_left_out():
    _, world = load_scenario("cafe_thesis_gazebo", ORIGIN)
    T = np.eye(4)  # base = world here; the tray table's top: 0.4 m square at (2.0, 6.0), surface 0.650
    pts = np.array([[2.0, 6.0, 0.651], [2.19, 5.81, 0.646], [2.205, 6.0, 0.655],  # the top, an edge point
                    [2.0, 5.83, 0.70],  # a tray wall standing on it
                    [2.0, 6.0, 0.55], [2.4, -1.6, 0.776]])  # under the top; another table's top (not named)
    kept = off_tables(pts, world, ["tray_table"], T, 0.0125)
    assert kept.tolist() == pts[3:].tolist()


def test_octomap_cells_block_the_arms_and_the_self_filter_drops_those_at_the_robot():
    _, world = load_scenario("cafe_thesis_gazebo", ORIGIN)
    scene = PlanningScene(world, base_pose=(2.0, 5.38, np.pi / 2), obstacles=("tray_table",))
    try:
        home = np.zeros(7)
        down_r, down_l = DOWN_RIGHT, mirror_right_to_left(DOWN_RIGHT)
        assert scene.valid(home, home) and scene.valid(down_r, down_l)
        octo = Octomap(scene, 0.025, 0.1)
        # a slab of cells around the right arm's home pose (the arm straight ahead) and a tray-like
        # slab in front of the robot, as a cloud would give them
        import pybullet as p

        scene.set_arms(home, home)
        hand = p.getLinkState(scene.robot, scene.joint_index["right_arm_wrist_roll_joint"],
                              physicsClientId=scene.client)[0]
        T = np.linalg.inv(scene.T_world_base)
        hand_base = T[:3, :3] @ np.asarray(hand) + T[:3, 3]
        g = np.arange(-0.05, 0.051, 0.025)
        near = hand_base + np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
        tray = np.stack(np.meshgrid(np.arange(0.45, 0.70, 0.025), np.arange(-0.2, 0.2, 0.025), [0.68],
                                    indexing="ij"), -1).reshape(-1, 3)
        pts = np.vstack([near, tray])
        kept = octo.update(cells(pts, 0.025, 3.5), home, home)  # seen with the arms at home: the hand's cells go
        assert 0 < kept < len(cells(pts, 0.025, 3.5))
        assert scene.valid(home, home)  # the start state stays free, as MoveIt's self filter keeps it
        kept_down = octo.update(cells(pts, 0.025, 3.5), down_r, down_l)  # seen with the arms down
        assert kept_down > kept
        assert not scene.valid(home, home)  # now the cells where the hand would be block it
        assert any(h.split("-")[-1].startswith("octomap") for h in scene.collisions(home, home))
        octo.clear()
        assert scene.valid(home, home) and not any(k.startswith("octomap") for k in scene.obstacles)
    finally:
        scene.close()
