"""Frontier exploration (``waiter map``): the smallest shipped world mapped from a corner on the
robot's own sensors, the map in the start pose's frame, and a negative control that makes the
world's geometry unreadable while exploring."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from waiter_cli.config.resolve import load_scenario
from waiter_cli.config.world import World
from waiter_cli.navigation import explore_drive
from waiter_cli.navigation.explore import ExploreParams, GrowingMap
from waiter_cli.navigation.frontiers import choose_frontier, find_frontiers
from waiter_cli.navigation.grid import OccupancyGrid
from waiter_cli.navigation.mapping import build_map


def corner():
    return load_scenario("flat_corner", Path.cwd() / "x")


def test_frontiers_are_free_cells_next_to_unknown_and_the_best_is_reachable():
    data = np.full((40, 60), -1, dtype=np.int8)
    data[5:35, 5:30] = 0  # a known free room, unknown beyond x = 30
    data[4:36, 4] = data[4:36, 30] = 100
    data[4, 4:31] = data[35, 4:31] = 100
    data[15:25, 30] = 0  # a 0.5 m opening in the east wall
    g = OccupancyGrid(data, 0.05)
    fr = find_frontiers(g)
    assert len(fr) == 1 and abs(fr[0].centroid[0] - 30.5 * 0.05) < 1e-9
    passable = data == 0
    choice = choose_frontier(g, passable, (0.5, 1.0))
    assert choice.best is not None and choice.best.path_m < 2.0
    blocked = passable.copy()
    blocked[:, 20:] = False  # no way to the opening: the frontier is listed unreachable
    assert choose_frontier(g, blocked, (0.5, 1.0), view_radius=0.5).best is None


def test_the_map_grows_keeping_its_cell_alignment():
    m = GrowingMap(0.05, 2.0, margin=0.5, step=1.0)
    c0 = m.lmap.origin
    m.ensure(-3.0, -0.2, 0.2, 4.0)
    ox, oy, _ = m.lmap.origin
    assert ox <= -3.5 and oy < c0[1] + 1e-9 and m.lmap.shape[0] * 0.05 + oy >= 4.5
    assert abs((ox - c0[0]) / 0.05 - round((ox - c0[0]) / 0.05)) < 1e-9  # whole cells


def test_the_flat_is_mapped_from_a_corner_in_the_start_pose_frame():
    scen, world = corner()
    res = build_map(world, scen, ExploreParams(budget_s=120.0), seed=0)
    s = res.summary()
    assert res.explored.collisions == 0
    assert s["exploration"]["stop_reason"] == "no reachable frontier left"
    # the map frame is the start pose: the registration from the true start is the scenario's start
    fs = s["registration"]["from_start"]
    assert math.hypot(fs["x"] - 0.7, fs["y"] - 0.7) < 0.01 and abs(fs["yaw"] - 0.785) < 0.01
    assert s["registration"]["difference"]["translation_mm"] < 30
    assert res.coverage >= 0.95, s["coverage"]
    f1 = s["f1"]["best"]
    # every occupied map cell lies on a truth occupied cell; the strict precision (against the
    # surfaces only) counts the noise tail behind walls, 2 cells deep in this 45 deg map frame
    assert f1["precision_all_cells"] >= 0.95 and f1["f1"] >= 0.9 and f1["f1_visible"] >= 0.95, f1
    assert s["trajectory_error"]["from_start"]["max_mm"] < 50


def test_exploring_never_reads_the_world_file(monkeypatch):
    """Negative control: the world's geometry raises while exploring; the run still explores,
    ends, and is scored afterwards (scoring is the only reader of the world)."""
    scen, world = corner()
    poisoned = {"interior", "walls", "objects", "table_types", "object", "surface_height"}
    state = {"exploring": False}
    real_getattr = World.__getattribute__

    def guarded(self, name):
        if state["exploring"] and name in poisoned:
            raise AssertionError(f"the explorer read world.{name}")
        return real_getattr(self, name)

    real_explore = explore_drive.explore

    def explore(*args, **kw):
        state["exploring"] = True
        try:
            return real_explore(*args, **kw)
        finally:
            state["exploring"] = False

    monkeypatch.setattr(World, "__getattribute__", guarded)
    monkeypatch.setattr(explore_drive, "explore", explore)
    res = build_map(world, scen, ExploreParams(budget_s=15.0), seed=1)
    assert res.explored.sim_s >= 14.0 and res.explored.explored_m2 > 10.0
    assert 0.0 < res.coverage <= 1.0 and res.scores["f1"]["best"]["precision"] > 0.5


def test_map_command_bad_scenario_is_one_line_exit_2(tmp_path):
    from typer.testing import CliRunner

    from waiter_cli.cli import app

    r = CliRunner().invoke(app, ["map", "flat", "--scenario", "cafe", "--out", str(tmp_path)])
    assert r.exit_code == 2 and "expected 'flat'" in r.output and len(r.output.strip().splitlines()) == 1
    r = CliRunner().invoke(app, ["map", "flat", "--budget", "0", "--out", str(tmp_path)])
    assert r.exit_code == 2 and "--budget" in r.output


@pytest.mark.parametrize("name", ["flat", "office"])
def test_shipped_mapping_worlds_have_a_default_start(name):
    from waiter_cli.config.resolve import load_world
    from waiter_cli.navigation.mapping import default_scenario

    assert default_scenario(load_world(name)) == name


def test_the_robot_drives_through_a_gap_a_few_cm_wider_than_itself():
    """Two rooms joined by a 1.2 m long corridor 1.04 m wide (Phoebe is 0.92 m wide: 6 cm each
    side; the planning clearance leaves a 5 cm band, the narrow one 9 cm): the narrow-passage
    follower drives it on the wheels, without contact, to map the room behind (DWA alone turned
    in place in front of such bands until its timeouts)."""
    from waiter_cli.navigation.explore import ExploreParams

    box = {"shape": "box", "size": [1.2, 0.68, 1.0]}
    world = World.model_validate({
        "name": "gap", "interior": {"x": [0.0, 4.6], "y": [0.0, 2.4]}, "walls": {"thickness": 0.1, "height": 1.2},
        "objects": [{"name": "south", **box, "pose": {"x": 2.3, "y": 0.34, "z": 0.5}},
                    {"name": "north", **box, "pose": {"x": 2.3, "y": 2.06, "z": 0.5}}]})
    scen, _ = load_scenario("flat", Path.cwd() / "x")
    scen = scen.model_copy(update={"world": "gap", "robot": scen.robot.model_copy(update={
        "start": scen.robot.start.model_copy(update={"x": 1.0, "y": 1.2, "yaw": 0.0})})})
    res = build_map(world, scen, ExploreParams(budget_s=40.0), seed=0)
    e = res.explored
    assert e.collisions == 0, e.collided_with
    assert e.trajectory_truth[:, 0].max() > 3.2, e.events  # through the corridor, into the east room
    assert any("narrow passage" in what for _, what in e.events)
    assert e.stop_reason == "no reachable frontier left" and res.coverage >= 0.98
