"""The place on any table a cafe has (issue 28, integration/place_stance.py): the bistro's
round, high and corner tables each get a stance whose tray stays over the top, the shipped
cafe's serving table keeps its old stance, and a tray put down where the stance puts it on
a 0.7 m round top rests there in the simulator (one whose centre is off the rim does not)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from waiter_cli.config.outlines import top_outline
from waiter_cli.config.resolve import load_scenario
from waiter_cli.integration.geometry import stances
from waiter_cli.integration.place_stance import PlaceSearch, inside_margin, place_stances

HERE = Path(__file__).parent
AHEAD = (0.48, 0.0)  # the tray held 0.48 m ahead of the base (the failing trials)


@pytest.fixture(scope="module")
def bistro():
    from waiter_cli.sim.planning_scene import PlanningScene

    scen, world = load_scenario("bistro", HERE / "x")
    scene = PlanningScene(world, obstacles=(scen.tray.table,))
    yield world, scene
    scene.close()


@pytest.mark.parametrize("table", ["round_table_1", "round_table_2", "high_table", "corner_table", "counter"])
def test_every_bistro_table_has_a_free_stance_with_the_tray_over_its_top(bistro, table):
    world, scene = bistro
    free = lambda pose: not scene.base_collisions(*pose, clearance=0.02)  # noqa: E731
    found = place_stances(world, table, AHEAD, 0.25, (0.0, 2.0), 0.1, free, PlaceSearch(com_margin=0.06))
    assert found, table
    st = found[0]
    assert inside_margin(top_outline(world, table), st.target) >= 0.06
    assert not scene.base_collisions(*st.pose, clearance=0.02)
    c, s = math.cos(st.pose[2]), math.sin(st.pose[2])  # the target is where the held tray comes down
    assert st.target == pytest.approx((st.pose[0] + c * AHEAD[0], st.pose[1] + s * AHEAD[0]), abs=1e-9)


def test_round_and_corner_tops_had_no_centred_stance(bistro):
    """What the issue met: with the tray centred over the top the base is against it."""
    world, scene = bistro
    free = lambda pose: not scene.base_collisions(*pose, clearance=0.02)  # noqa: E731
    for table in ("round_table_1", "round_table_2", "corner_table"):
        assert stances(world, table, AHEAD, 0.25, (0.0, 2.0), 0.1, base_free=free) == []


def test_the_cafe_serving_table_keeps_its_centred_stance():
    from waiter_cli.sim.planning_scene import PlanningScene

    scen, world = load_scenario("integration", HERE / "x")
    scene = PlanningScene(world, obstacles=(scen.tray.table,))
    try:
        free = lambda pose: not scene.base_collisions(*pose, clearance=0.02)  # noqa: E731
        old = stances(world, "serving_table", AHEAD, 0.25, (2.0, 5.0), 0.1, base_free=free)
        new = place_stances(world, "serving_table", AHEAD, 0.25, (2.0, 5.0), 0.1, free)
    finally:
        scene.close()
    assert new[0].pose == pytest.approx(old[0].pose) and new[0].target == pytest.approx(old[0].target)


def _rest(tray_xy, tray_yaw, seconds=3.0):
    """The tray let go (at rest) on round_table_2 at ``tray_xy``: its pose after ``seconds``."""
    from waiter_cli.sim.arm_exec import tilt_deg
    from waiter_cli.sim.client import open_client
    from waiter_cli.sim.world import build_world

    spec = {"name": "rest", "extends": "bistro", "robot": {"start": {"x": 0.0, "y": 0.5, "yaw": 0.0}},
            "tray": {"model": "tray1", "table": "round_table_2",
                     "pose": {"x": float(tray_xy[0]), "y": float(tray_xy[1]), "yaw": float(tray_yaw)},
                     "jitter": {"xy": 0.0, "yaw_deg": 0.0}}}
    scen, world = load_scenario(spec, HERE / "scenarios" / "x.yaml")
    with open_client(timestep=scen.physics.timestep) as client:
        sim = build_world(client, scen, world, np.random.default_rng(0))
        sim.step_seconds(seconds)
        T = sim.tray_pose()
        return T, tilt_deg(T), world.surface_height("round_table_2")


def test_a_tray_put_where_the_stance_puts_it_rests_on_a_round_top(bistro):
    world, scene = bistro
    free = lambda pose: not scene.base_collisions(*pose, clearance=0.02)  # noqa: E731
    st = place_stances(world, "round_table_2", AHEAD, 0.25, (0.0, 2.0), 0.1, free)[0]
    T, tilt, z = _rest(st.target, st.pose[2] + math.pi / 2)  # held square to the base: handles left and right
    assert tilt < 1.0 and abs(T[2, 3] - z) < 0.005
    assert math.hypot(T[0, 3] - st.target[0], T[1, 3] - st.target[1]) < 0.005


def test_a_tray_whose_centre_is_off_the_rim_does_not_rest():
    """The negative control of the stability rule: the centre 3 cm beyond the 0.35 m rim."""
    _, world = load_scenario("bistro", HERE / "x")
    top = top_outline(world, "round_table_2")
    T, tilt, z = _rest((top.x, top.y - top.radius - 0.03), math.pi / 2 + 0.0)
    assert tilt > 10.0 or T[2, 3] < z - 0.05


def test_a_configurations_place_table_not_in_its_world_is_one_line_exit_2(tmp_path):
    import subprocess
    import sys

    src = (HERE.parent / "campaigns" / "integration_bistro.yaml").read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(src.replace("place_table: corner_table", "place_table: bar_table"))
    r = subprocess.run([sys.executable, "-m", "waiter_cli", "validate", str(bad)], capture_output=True, text=True)
    assert r.returncode == 2
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "params.configurations.3.place_table" in lines[0] and "bar_table" in lines[0]
