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
from waiter_cli.integration.place_stance import PlaceSearch, place_stances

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
    assert top_outline(world, table).inside_margin(st.target) >= 0.06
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


def test_a_lower_place_table_makes_the_pick_check_the_lowering_deeper():
    """The arms' reach down is the held grasp's wherever the base stands: picking from the 0.75 m
    counter for a 0.72 m round table checks the place's lowering 3 cm deeper; the cafe's
    serving table (as high as the tray table) leaves the parameters as they are."""
    from types import SimpleNamespace

    from waiter_cli.campaigns.registry import get_kind
    from waiter_cli.integration.leaves import for_place

    def load(ref):
        return load_scenario(ref, HERE / "x")

    p = get_kind("integration").make_params("default", {}, None, load)
    for scen_name, table, below in (("bistro", "round_table_2", 0.03), ("integration", "serving_table", 0.0)):
        scen, world = load(scen_name)
        place = p.place.model_copy(update={"table": table})
        t = SimpleNamespace(p=p.model_copy(update={"place": place}), sim=SimpleNamespace(world=world, scenario=scen))
        mp = for_place(t)
        assert mp.sequence.place_below_m == pytest.approx(below)
        assert (mp is p.manipulation) == (below == 0.0)


def test_the_sequence_check_refuses_a_grasp_that_cannot_lower_the_tray_onto_a_far_lower_table():
    """At the stance found for a place on the same table, the same grasp check with the place's
    table 0.4 m lower fails on the place's lowering (the arms cannot reach down that far)."""
    from test_manip_sim import _scene  # tests/ is on sys.path

    from waiter_cli.manipulation import grasps as G
    from waiter_cli.manipulation import stance as S
    from waiter_cli.manipulation.params import ManipulationParams
    from waiter_cli.sim.client import open_client
    from waiter_cli.sim.planning_scene import PlanningScene
    from waiter_cli.sim.world import build_world
    from waiter_cli.skills import Failure

    scen, world = _scene()
    st = scen.robot.start
    start = (st.x, st.y, st.yaw)
    p = ManipulationParams()
    p = p.model_copy(update={"stance": p.stance.model_copy(update={"robust": False})})  # one stance is enough here
    deep = p.model_copy(update={"sequence": p.sequence.model_copy(update={"place_below_m": 0.4})})
    with open_client() as client:
        sim = build_world(client, scen, world, None)
        h = sim.handles_in_base()
        ps = PlanningScene(world, start)
        try:
            a = S.search(ps, p, np.random.default_rng(3), sim.tray_model, h["right"], h["left"], start)
            assert not isinstance(a, Failure), a
            ps.set_base_pose(*S.compose(start, a.dx, a.dy, a.dyaw))
            right, left = (S.in_frame(h[k], a.dx, a.dy, a.dyaw) for k in ("right", "left"))
            checks = {}
            for name, params in (("same", p), ("deep", deep)):
                checker = G.SequenceChecker(ps, params, np.random.default_rng(3), eef_step=p.stance.cartesian_step_m)
                checks[name], _ = G.search(checker, sim.tray_model, right, left, p.stance.ik_tries)
        finally:
            ps.close()
    assert checks["same"].ok, checks["same"].reason
    assert not checks["deep"].ok  # only place_below_m differs


def test_at_a_corner_table_the_robot_can_turn_with_the_tray_at_the_pre_stance(bistro):
    """The held tray reaches 0.66 m from the base centre: at the pre-stance it must not sweep
    into the walls while the robot turns there (a stance facing the corner table square to a
    wall swept the tray's end into it: measured, bistro trial 15)."""
    from waiter_cli.integration.geometry import wall_distance

    world, scene = bistro
    free = lambda pose: not scene.base_collisions(*pose, clearance=0.02)  # noqa: E731
    search = PlaceSearch(swing_m=math.hypot(0.48 + 0.125, 0.272), tray_bottom_m=0.825)
    found = place_stances(world, "corner_table", AHEAD, 0.25, (0.0, 1.6), 0.1, free, search)
    assert found
    for st in found:
        assert float(wall_distance(world, np.array([st.pre[:2]]))[0]) >= search.swing_m + 0.02
        assert top_outline(world, "corner_table").inside_margin(st.target) >= 0.06
