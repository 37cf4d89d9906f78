"""Stance search and alignment on the real simulator: deterministic for a seed, an
unreachable tray is a ``reach`` failure before any motion, and a tray 4 cm off and turned
8 deg is picked after the robot aligns itself (the whole campaign trial); the thesis's
table-only planning scene holds no tray."""

from __future__ import annotations

import math

import numpy as np
from test_manip_sim import _scene  # noqa: E402  (tests/ is on sys.path)

from waiter_cli.manipulation import stance as S
from waiter_cli.manipulation.params import ManipulationParams
from waiter_cli.sim.client import open_client
from waiter_cli.sim.planning_scene import PlanningScene
from waiter_cli.sim.world import build_world
from waiter_cli.skills import Failure


def test_stance_search_is_deterministic_for_a_seed_and_moves_closer():
    scen, world = _scene()
    st = scen.robot.start
    with open_client() as client:
        sim = build_world(client, scen, world, None)
        h = sim.handles_in_base()
        out = []
        for _ in range(2):
            ps = PlanningScene(world, (st.x, st.y, st.yaw))
            try:
                out.append(S.search(ps, ManipulationParams(), np.random.default_rng(3), sim.tray_model,
                                    h["right"], h["left"], (st.x, st.y, st.yaw)))
            finally:
                ps.close()
    a, b = out
    assert not isinstance(a, Failure), a
    assert (a.dx, a.dy, a.dyaw, a.distance, a.score) == (b.dx, b.dy, b.dyaw, b.distance, b.score)
    # tray1 at the thesis's 0.57 m: its lift is out of reach there, the stance is closer
    assert a.distance < 0.56 and a.dx > 0.0 and a.score > 0


def test_unreachable_tray_is_a_reach_failure_before_any_motion():
    from waiter_cli.manipulation.skills import ArmLog, align

    scen, world = _scene()
    st = scen.robot.start
    with open_client() as client:
        sim = build_world(client, scen, world, None)
        h = sim.handles_in_base()
        up = np.array([0.0, 0.0, 0.35])  # the handles as seen on a table 0.35 m higher
        q0 = sim.robot.arm_positions("right"), sim.robot.arm_positions("left")
        b0 = sim.robot.base_pose()
        ps = PlanningScene(world, (st.x, st.y, st.yaw))
        looks = []
        try:
            out = align(sim, ps, ManipulationParams(), np.random.default_rng(0), h["right"] + up, h["left"] + up,
                        (st.x, st.y, st.yaw), lambda aim: looks.append(1), ArmLog())
        finally:
            ps.close()
        assert isinstance(out, Failure) and out.stage == "reach", out
        assert "out of reach" in out.reason and "1.04 m height" in out.reason, out.reason
        assert not looks
        assert np.allclose(sim.robot.arm_positions("right"), q0[0]) and np.allclose(sim.robot.arm_positions("left"), q0[1])
        assert np.allclose(sim.robot.base_pose(), b0)


def test_tray_4cm_off_and_turned_8deg_is_picked_after_alignment(tmp_path):
    from waiter_cli.campaigns.loading import load_campaign
    from waiter_cli.runner.worker import quiet_fds, run_one

    f = tmp_path / "m.yaml"
    f.write_text(f"""\
name: mshift
kind: manipulation
scenario: cafe_manipulation
trials: 1
seed: 5
params:
  configurations:
    - name: Tray1
      scenario:
        extends: cafe_manipulation
        sensors: {{camera: {{width: 320, height: 240}}}}
        robot: {{start_jitter: {{xy: 0.0, yaw_deg: 0.0}}}}
        tray: {{pose: {{x: 2.04, y: 5.95, yaw: {math.radians(8.0)}}}, jitter: {{xy: 0.0, yaw_deg: 0.0}}}}
      trials: 1
""")
    with quiet_fds():
        row, _ = run_one(load_campaign(str(f)), 0)
    assert row["status"] == "pass", (row["failure_stage"], row["failure_reason"])
    assert abs(row["stance_dyaw_deg"] - 8.0) < 2.0 and row["stance_dy_mm"] < -20  # turned and moved across
    assert row["align_s"] > 0 and abs(row["true_residual_yaw_deg"]) < 1.5
    assert math.hypot(row["true_residual_x_mm"], row["true_residual_y_mm"]) < 10
    assert row["max_tilt_deg"] <= 3.0


def test_table_only_planning_scene_holds_no_tray():
    from waiter_cli.manipulation.params import PROFILES

    assert PROFILES["thesis"]["planning_scene"] == "table"
    scen, world = _scene()
    st = scen.robot.start
    with open_client() as client:
        sim = build_world(client, scen, world, None)
        h = sim.handles_in_base()
        seen = {}
        for mode in ("table_and_tray", "table"):
            ps = PlanningScene(world, (st.x, st.y, st.yaw))
            try:
                out = S.search(ps, ManipulationParams(planning_scene=mode), np.random.default_rng(3), sim.tray_model,
                               h["right"], h["left"], (st.x, st.y, st.yaw))
                seen[mode] = (out, ps.tray is not None, sorted(ps.obstacles))
            finally:
                ps.close()
    assert not isinstance(seen["table"][0], Failure), seen["table"][0]
    assert seen["table_and_tray"][1] and seen["table_and_tray"][2] == ["tray", "tray_table"]
    assert not seen["table"][1] and seen["table"][2] == ["tray_table"]


def test_ik_branch_search_reaches_tray2_on_a_065_m_table():
    """Tray2 on a table 5 cm higher than the shipped one: the single IK solution nearest the
    zero seed (the thesis's selection) puts a joint at its limit along the lift from every
    stance (``reach``); trying the distinct branches of the arms' redundancy, widest
    joint-limit margin first, finds a stance whose whole sequence keeps its margins."""
    from test_manip_sim import ORIGIN, SMALL, STANCE

    from waiter_cli.config.resolve import load_scenario

    scen, world = load_scenario({"extends": "cafe_manipulation", "tray": {"model": "tray2", "table_height": 0.65,
                                 "jitter": {"xy": 0.0, "yaw_deg": 0.0}},
                                 "robot": {"start_jitter": {"xy": 0.0, "yaw_deg": 0.0}, "start": STANCE}, **SMALL}, ORIGIN)
    st = scen.robot.start
    out = {}
    with open_client() as client:
        sim = build_world(client, scen, world, None)
        h = sim.handles_in_base()
        for select in ("first", "margin"):
            ps = PlanningScene(world, (st.x, st.y, st.yaw))
            try:
                p = ManipulationParams(grasps={"ik_select": select}, motion={"saturate": select == "margin"})
                out[select] = S.search(ps, p, np.random.default_rng(3), sim.tray_model, h["right"], h["left"],
                                       (st.x, st.y, st.yaw))
            finally:
                ps.close()
    assert isinstance(out["first"], Failure) and out["first"].stage == "reach", out["first"]
    good = out["margin"]
    assert not isinstance(good, Failure), good
    assert good.check.terms["joint_margin_rad"] >= 0.03 and good.robust == 1


def _check_at(height, x, y, yaw_deg, distance, grasp_updates):
    """The grasp search's verdict (per update of ``grasps``) for tray1 on the tray table at
    ``height``, its centre at (x, y) turned ``yaw_deg``, from the stance ``distance`` in
    front of it, square to it (ground-truth handles: this tests the kinematics)."""
    from test_manip_sim import ORIGIN, SMALL

    from waiter_cli.config.resolve import load_scenario
    from waiter_cli.manipulation import grasps as G

    scen, world = load_scenario({"extends": "cafe_manipulation", "tray": {
        "table_height": height, "pose": {"x": x, "y": y, "yaw": math.radians(yaw_deg)},
        "jitter": {"xy": 0.0, "yaw_deg": 0.0}}, "robot": {"start_jitter": {"xy": 0.0, "yaw_deg": 0.0}}, **SMALL}, ORIGIN)
    st = scen.robot.start
    belief = (st.x, st.y, st.yaw)
    with open_client() as client:
        sim = build_world(client, scen, world, None)
        h = sim.handles_in_base()
    T_tray, _ = G.tray_pose_from_handles(h["right"], h["left"], float(sim.tray_model.handles.plus_x[2]))
    dx, dy, dyaw = S.stance_for(S.tray_in_base(sim.tray_model, h["right"], h["left"]), distance, 0.0)
    right, left = S.in_frame(h["right"], dx, dy, dyaw), S.in_frame(h["left"], dx, dy, dyaw)
    p, out = ManipulationParams(), []
    ps = PlanningScene(world, belief)
    try:
        ps.set_tray(sim.tray_model.urdf, ps.base_to_world(T_tray))
        ps.set_base_pose(*S.compose(belief, dx, dy, dyaw))
        for g in grasp_updates:
            q = p.model_copy(update={"grasps": p.grasps.model_copy(update=g)})
            ck = G.SequenceChecker(ps, q, np.random.default_rng(3), eef_step=p.stance.cartesian_step_m)
            out.append(G.search(ck, sim.tray_model, right, left, p.stance.ik_tries)[0])
    finally:
        ps.close()
    return sim.tray_model, right, left, out


def test_grasp_slid_along_the_tab_or_elbows_swung_keep_the_inner_arm_off_the_table():
    """Facing the tray squarely with one grasp point in over a small table's top, the
    nominal grasp (the middle of the free tab, the branch centred for joint margin) puts the
    inner arm on the table. Tray1 6.8 cm to the right on a 0.70 m table, turned -11 deg:
    the grasp slid 2 cm outward along the tabs (within the tray's ``grasp_slide``) clears
    it. Tray1 7.4 cm to the left on a 0.60 m table, turned 8.7 deg: swinging the elbows
    along the arms' self-motion (``swivel_steps``) clears it. Tray2's fingers close across
    its bar: no slide in its family."""
    from waiter_cli.config.trays import tray_catalogue
    from waiter_cli.manipulation import grasps as G

    gp = ManipulationParams().grasps
    assert [v.slide_m for v in G.family(tray_catalogue()["tray1"], gp)] == [0.0, 0.02]
    tray2 = G.family(tray_catalogue()["tray2"], gp)
    assert {v.slide_m for v in tray2} == {0.0} and len(tray2) == 4  # its pitch/roll variants are kept
    nominal = {"slide_m": [0.0], "swivel_steps": 0}
    tm, right, left, (c0, c1) = _check_at(0.70, 2.068, 5.945, -11.0, 0.48, (nominal, {"swivel_steps": 0}))
    assert not c0.ok and "collides" in c0.reason and "left_arm" in c0.reason, c0.reason
    assert c1.ok and c1.targets.variant.slide_m == 0.02, c1.reason
    g0 = G.targets(tm, right, left, G.GraspVariant("horizontal")).T_r[:3, 3]
    g2 = G.targets(tm, right, left, G.GraspVariant("horizontal", slide_m=0.02)).T_r[:3, 3]
    assert abs(np.linalg.norm(g2 - g0) - 0.02) < 1e-6 and g2[1] < g0[1]  # the right grasp 2 cm further right
    _, _, _, (c0, c1) = _check_at(0.60, 1.926, 5.95, 8.7, 0.48, (nominal, {"slide_m": [0.0]}))
    assert not c0.ok, c0
    assert c1.ok and c1.targets.variant.slide_m == 0.0, c1.reason
