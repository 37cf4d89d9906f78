"""Manipulation in simulation: planning scene, dense re-check of a planned path, grasp
failures from a wrong perceived position (a Failure from the pick skill), a lifted tray
within the tilt bound (one trial). ``_scene`` and ``pick_with`` are shared with
test_skills_manip.py."""

from __future__ import annotations

import numpy as np

from waiter_cli.config.resolve import load_scenario
from waiter_cli.kinematics.phoebe import DOWN_RIGHT, mirror_right_to_left
from waiter_cli.manipulation import kinematics as K
from waiter_cli.manipulation.params import ManipulationParams
from waiter_cli.manipulation.planner import path_valid, plan, seed_ompl
from waiter_cli.paths import REPO_ROOT
from waiter_cli.sim.client import open_client
from waiter_cli.sim.planning_scene import PlanningScene
from waiter_cli.sim.world import build_world
from waiter_cli.skills import Failure

ORIGIN = REPO_ROOT / "campaigns" / "_.yaml"
SMALL = {"sensors": {"camera": {"width": 320, "height": 240}}}
# the pick tests stand where the default profile's alignment puts the robot (0.50 m from the
# tray; the shipped scene starts at the thesis's 0.57 m, from where tray1's lift is out of reach)
STANCE = {"x": 2.0, "y": 5.45, "yaw": 1.5707963}


def _scene(model="tray1"):
    scen, world = load_scenario({"extends": "cafe_manipulation", "tray": {"model": model, "jitter": {"xy": 0.0, "yaw_deg": 0.0}},
                                 "robot": {"start_jitter": {"xy": 0.0, "yaw_deg": 0.0}, "start": STANCE}, **SMALL}, ORIGIN)
    return scen, world


def _tray_world_pose(scen, world):
    T = np.eye(4)
    T[:3, 3] = (scen.tray.pose.x, scen.tray.pose.y, world.surface_height(scen.tray.table))
    return T


def test_planned_path_is_collision_free_when_rechecked_densely():
    seed_ompl(11)
    scen, world = _scene()
    st = scen.robot.start
    ps = PlanningScene(world, (st.x, st.y, st.yaw), "tray1.urdf", _tray_world_pose(scen, world))
    try:
        ar = K.arm_model("right")
        T_r, _ = K.dual_grasp_targets((0.5, -0.224, 0.692), (0.5, 0.224, 0.692), "horizontal")
        res = ar.ik(K.offset_pose(T_r, (-0.054, 0, 0)), None, np.random.default_rng(0), restarts=20)
        assert res.ok and ps.valid(res.q, mirror_right_to_left(res.q))
        out = plan(DOWN_RIGHT, res.q, ar.lower, ar.upper, ps.checker("mirror"), "RRTConnect", 3.0, 0.005)
        assert out.ok, out.reason
        ok, bad = path_valid(ps.checker("mirror"), out.path, max_step=0.005)
        assert ok, f"collision at dense index {bad}"
    finally:
        ps.close()


def test_scene_detects_a_gripper_inside_the_tray():
    scen, world = _scene()
    st = scen.robot.start
    ps = PlanningScene(world, (st.x, st.y, st.yaw), "tray1.urdf", _tray_world_pose(scen, world))
    try:
        ar = K.arm_model("right")
        # the ee at the tray's wall top: must collide with the tray
        res = ar.ik(K.grasp_pose((0.5 - 0.0, -0.175, 0.66), "horizontal"), None, np.random.default_rng(0), restarts=20)
        assert res.ok
        assert any("tray" in h for h in ps.collisions(res.q, mirror_right_to_left(res.q)))
    finally:
        ps.close()


def pick_with(handle_shift, model="tray1", then_place=False, surface_dz=None):
    """The pick skill (then place, if asked) on the shipped scene without jitter, from the
    ground-truth handle points moved by ``handle_shift``: (pick result, place result, log).
    ``surface_dz``: place onto a perceived surface this far from the table's true height."""
    from waiter_cli.manipulation.skills import ArmLog, pick, place

    seed_ompl(5)
    scen, world = _scene(model)
    params = ManipulationParams()
    log, placed = ArmLog(), None
    with open_client() as client:
        sim = build_world(client, scen, world, None)
        h = sim.handles_in_base()
        st = scen.robot.start
        ps = PlanningScene(world, (st.x, st.y, st.yaw))
        try:
            picked = pick(sim, ps, params, np.random.default_rng(0), h["right"] + handle_shift,
                          h["left"] + handle_shift, log)
            if then_place and not isinstance(picked, Failure):
                z = None if surface_dz is None else world.surface_height(scen.tray.table) + surface_dz
                placed = place(sim, ps, picked, surface_z=z)
        finally:
            ps.close()
    return picked, placed, log


def test_grasp_on_a_tray_2cm_off_the_perceived_position_fails():
    out, _, log = pick_with(np.array([0.02, 0.0, 0.0]))
    assert isinstance(out, Failure)
    assert out.stage in ("handle_collision", "grasp"), (out.stage, out.reason)
    assert log.metrics["sim_time_s"] > 0 and log.monitor.t  # measured up to the failure


def test_campaign_trial_lifts_the_tray_level(tmp_path):
    """One Tray1 trial through the campaign kind (perception -> pick -> place)."""
    from waiter_cli.campaigns.loading import load_campaign
    from waiter_cli.runner.worker import quiet_fds, run_one

    f = tmp_path / "m.yaml"
    f.write_text("""\
name: mt
kind: manipulation
scenario: cafe_manipulation
trials: 1
seed: 7
params:
  configurations:
    - {name: Tray1, scenario: {extends: cafe_manipulation, sensors: {camera: {width: 320, height: 240}}}, trials: 1}
""")
    with quiet_fds():
        row, arts = run_one(load_campaign(str(f)), 0)
    assert row["configuration"] == "Tray1"
    assert row["status"] == "pass", (row["failure_stage"], row["failure_reason"])
    assert row["max_tilt_deg"] <= 3.0
    assert 0.05 <= row["lift_height_m"] <= 0.08
    carry = np.isin(arts["stage"], ["lift", "hold", "place"])
    assert np.max(arts["tilt"][carry]) <= 3.0


def _gripper_rig(client):
    """Phoebe on a fixed base and an Executor over it (no tray, no table)."""
    from types import SimpleNamespace

    from waiter_cli.sim.arm_exec import Executor
    from waiter_cli.sim.robot import Phoebe
    from waiter_cli.sim.world import SimWorld

    robot = Phoebe.load(client, fixed_base=True)
    scenario = SimpleNamespace(tray=None, physics=SimpleNamespace(timestep=1.0 / 240.0))
    sim = SimWorld(client, scenario, None, {}, robot, (0.0, 0.0, 0.0))
    sim.tray_pose = lambda: np.eye(4)
    ex = Executor(sim)
    ex.prepare_grippers()
    return robot, ex


def test_coupled_fingers_stay_symmetric_and_pinch_a_centred_bar_evenly():
    """The finger coupling (finger2 = -finger1): symmetric in free air under gravity (the old
    JOINT_GEAR + two motors settled 1.4 mm off), and a 10 mm bar centred between the jaws is
    pinched by both fingers with about equal forces."""
    import pybullet as p

    with open_client() as client:
        robot, ex = _gripper_rig(client)
        ex.grippers(False, 20.0, 0.5, "open")
        for side in ("right", "left"):
            f1, f2 = ex.finger_links[side]
            q1, q2 = (s[0] for s in p.getJointStates(robot.body, [f1, f2], physicsClientId=client))
            assert abs(q1 + 0.010) < 3e-4 and abs(q1 + q2) < 2e-4, (side, q1, q2)
        # a fixed 10 mm bar at the jaws' centre (finger origins' midpoint, URDF) of the right gripper
        wrist = p.getLinkState(robot.body, robot.links["right_arm_wrist_roll_link"], physicsClientId=client)
        R = np.array(p.getMatrixFromQuaternion(wrist[5])).reshape(3, 3)
        centre = np.array(wrist[4]) + R @ np.array([-0.001755, 0.00485, 0.077225])
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.005, 0.0025, 0.015], physicsClientId=client)
        bar = p.createMultiBody(0.0, shape, -1, centre.tolist(), wrist[5], physicsClientId=client)
        ex.grippers(True, 20.0, 0.6, "close")
        f1, f2 = ex.finger_links["right"]
        q1, q2 = (s[0] for s in p.getJointStates(robot.body, [f1, f2], physicsClientId=client))
        forces = [sum(cp[9] for cp in p.getContactPoints(robot.body, bar, link, physicsClientId=client)) for link in (f1, f2)]
        assert abs(q1 + q2) < 3e-4, (q1, q2)
        assert min(forces) > 5.0 and abs(forces[0] - forces[1]) < 0.15 * max(forces), forces
