"""Issue 24's manipulation defects: OMPL's motion check agrees with the dense re-check
(item 1), the place's lowering, release and retreat are checked before lowering (item 2),
the grip force the fingers squeeze with (item 3)."""

from __future__ import annotations

import numpy as np

from waiter_cli.kinematics.phoebe import DOWN_RIGHT, mirror_right_to_left
from waiter_cli.manipulation import kinematics as K
from waiter_cli.manipulation.planner import densify, path_valid, plan, seed_ompl


def _thin_walls(q) -> bool:
    """Three 3 mm walls across joint 1, each with a gap in joint 2: thinner than the 0.01
    rad step, so the points OMPL's own L2 validator checks can jump through them where the
    re-check's points land inside (before the fix: 16 of 30 paths failed the re-check)."""
    return not any(abs(q[0] - c) < 0.0015 and not 0.3 < q[1] < 0.4 for c in (-0.4, 0.0, 0.4))


def test_every_path_ompl_accepts_passes_the_dense_recheck_and_uses_its_step():
    seed_ompl(3)
    for _ in range(12):
        res = plan([-0.8] + [0.0] * 6, [0.8] + [0.0] * 6, [-1.0] * 7, [1.0] * 7, _thin_walls, "RRTConnect", 2.0, 0.01)
        assert res.ok, res.reason
        ok, bad = path_valid(_thin_walls, res.path, 0.01)
        assert ok, f"OMPL's path fails the re-check at dense point {bad}"
        # OMPL's resolution is the re-check's step: fraction x extent = 0.01 rad (L2), and
        # no motion it checked moved a joint more than 0.01 rad between two checked points
        assert abs(res.segment_fraction * res.max_extent - 0.01) < 1e-12
        assert abs(res.max_extent - np.sqrt(7 * 2.0 ** 2)) < 1e-9
        assert 0.0 < res.check_step <= 0.01 + 1e-12


def test_real_plans_in_the_planning_scene_pass_the_dense_recheck():
    from waiter_cli.sim.planning_scene import PlanningScene

    from tests.test_manip_sim import _scene, _tray_world_pose

    seed_ompl(11)
    scen, world = _scene()
    st = scen.robot.start
    ps = PlanningScene(world, (st.x, st.y, st.yaw), "tray1.urdf", _tray_world_pose(scen, world))
    try:
        ar = K.arm_model("right")
        T_r, _ = K.dual_grasp_targets((0.5, -0.224, 0.692), (0.5, 0.224, 0.692), "horizontal")
        goals = []
        for dz in (0.0, 0.03):
            ik = ar.ik(K.offset_pose(T_r, (-0.054, 0.0, dz)), None, np.random.default_rng(0), restarts=20)
            assert ik.ok and ps.valid(ik.q, mirror_right_to_left(ik.q))
            goals.append(ik.q)
        for q in goals:  # the mirror (7-D) and the two-arm (14-D) spaces, padded from the tray
            for mode, start, goal, lo, hi in (
                    ("mirror", DOWN_RIGHT, q, ar.lower, ar.upper),
                    ("both", np.r_[DOWN_RIGHT, mirror_right_to_left(DOWN_RIGHT)], np.r_[q, mirror_right_to_left(q)],
                     np.r_[ar.lower, K.arm_model("left").lower], np.r_[ar.upper, K.arm_model("left").upper])):
                check = ps.checker(mode, padding={"tray": 0.005})
                res = plan(start, goal, lo, hi, check, "RRTConnect", 3.0, 0.01)
                assert res.ok, res.reason
                assert path_valid(check, res.path, 0.01)[0], mode
                assert res.check_step <= 0.01 + 1e-12 and abs(res.segment_fraction * res.max_extent - 0.01) < 1e-12
                assert len(densify(res.path, 0.01)) > len(res.path)
    finally:
        ps.close()


def _closed_on_the_handles(client, model: str):
    """The shipped scene (no jitter), both grippers reset open at the grasp the grasp search
    picks on the true handles, then closed with 20 N on the real tray: (sim, executor)."""
    from waiter_cli.manipulation import grasps as G
    from waiter_cli.manipulation.params import ManipulationParams
    from waiter_cli.sim.arm_exec import Executor
    from waiter_cli.sim.planning_scene import PlanningScene
    from waiter_cli.sim.robot import GRIPPER_OPEN
    from waiter_cli.sim.world import build_world

    from tests.test_manip_sim import _scene

    scen, world = _scene(model)
    sim = build_world(client, scen, world, None)
    params = ManipulationParams()
    h = sim.handles_in_base()
    st = scen.robot.start
    ps = PlanningScene(world, (st.x, st.y, st.yaw))
    try:
        T_tray, _ = G.tray_pose_from_handles(h["right"], h["left"], float(sim.tray_model.handles.plus_x[2]))
        ps.set_tray(sim.tray_model.urdf, ps.base_to_world(T_tray))
        checker = G.SequenceChecker(ps, params, np.random.default_rng(0))
        best, _ = G.search(checker, sim.tray_model, h["right"], h["left"], params.grasps.ik_tries)
        assert best.ok, best.reason
    finally:
        ps.close()
    q = best.approach_path[-1]
    for side, qs in (("right", q[:7]), ("left", q[7:])):
        sim.robot.set_arm_positions(side, qs, reset=True)
        sim.robot.set_gripper(side, GRIPPER_OPEN, reset=True)
    ex = Executor(sim)
    ex.prepare_grippers(params.sequence.spinning_friction, params.sequence.couple_fingers)
    ex.wait(0.2, "settle")
    ex.grippers(True, 20.0, params.sequence.close_s, "close")
    return sim, ex


def test_the_pads_squeeze_the_tray_handle_with_the_commanded_force():
    """20 N commanded: each pad presses 20 N (+-10 %) on the handle, in the executor's steps
    and in steps outside it (the carry's navigator), which the closed grippers keep at the
    hold's solver iterations: at the client's 50 the force-limited finger motors squeezed
    only ~10 N (checked here too). The release restores the client's 50."""
    import pybullet as p

    from waiter_cli.sim.arm_exec import HOLD_SOLVER_ITERATIONS
    from waiter_cli.sim.client import open_client

    iters = lambda c: p.getPhysicsEngineParameters(physicsClientId=c)["numSolverIterations"]  # noqa: E731
    for model in ("tray1", "tray2"):
        with open_client() as client:
            sim, ex = _closed_on_the_handles(client, model)
            assert all(all(ex.fingers_on_tray(s)) for s in ("right", "left")), model
            ex.wait(0.5, "hold")
            held = {s: ex.grip_force(s) for s in ("right", "left")}
            assert iters(client) == HOLD_SOLVER_ITERATIONS
            sim.step(120)  # outside the executor, as a navigator steps
            carried = {s: ex.grip_force(s) for s in ("right", "left")}
            for side in ("right", "left"):
                for f in (held[side], carried[side]):
                    assert abs(f - 20.0) <= 2.0, (model, side, held, carried)
                pads = [sum(cp[9] for cp in p.getContactPoints(sim.robot.body, sim.tray_id, link, physicsClientId=client))
                        for link in ex.finger_links[side]]
                assert min(pads) > 15.0, (model, side, pads)  # both pads press, not one
            # the defect itself: at the client's 50 iterations the motors squeeze about half
            p.setPhysicsEngineParameter(numSolverIterations=50, physicsClientId=client)
            sim.step(120)
            assert max(ex.grip_force(s) for s in ("right", "left")) < 16.0
            p.setPhysicsEngineParameter(numSolverIterations=HOLD_SOLVER_ITERATIONS, physicsClientId=client)
            ex.grippers(False, 20.0, 0.5, "release")  # opened: no squeeze left, the client's iterations back
            assert iters(client) == 50 and not ex.tray_contacts()


def test_a_place_whose_retreat_collides_is_refused_before_lowering_and_a_normal_one_runs():
    """One real pick of tray1, then three places on its table: a retreat that would push the
    open fingers 3 cm into the tray (``retreat_m`` -0.03) and one out of the arms' reach
    (0.6 m) are refused before anything moves, each Failure naming the retreat, the tray
    still lifted; the normal place then lowers, releases, retreats and ends on the table."""
    from waiter_cli.manipulation.params import ManipulationParams
    from waiter_cli.manipulation.skills import ArmLog, Placed, pick, place
    from waiter_cli.sim.client import open_client
    from waiter_cli.sim.planning_scene import PlanningScene
    from waiter_cli.sim.world import build_world
    from waiter_cli.skills import Failure

    from tests.test_manip_sim import _scene

    seed_ompl(5)
    scen, world = _scene("tray1")
    with open_client() as client:
        sim = build_world(client, scen, world, None)
        h = sim.handles_in_base()
        st = scen.robot.start
        ps = PlanningScene(world, (st.x, st.y, st.yaw))
        try:
            picked = pick(sim, ps, ManipulationParams(), np.random.default_rng(0), h["right"], h["left"], ArmLog())
            assert not isinstance(picked, Failure), picked
            run, normal = picked.run, picked.run.p
            z_held = sim.tray_pose()[2, 3]
            for retreat_m, stage in ((-0.03, "place_collision"), (0.6, "cartesian_path")):
                run.p = normal.model_copy(update={"sequence": normal.sequence.model_copy(update={"retreat_m": retreat_m})})
                n0 = len(run.ex.mon.t)
                out = place(sim, ps, picked)
                assert isinstance(out, Failure) and out.stage == stage, out
                assert "retreat" in out.reason and "before lowering" in out.reason, out.reason
                assert len(run.ex.mon.t) == n0  # nothing was stepped: no lowering, no release
                assert abs(sim.tray_pose()[2, 3] - z_held) < 1e-3 and all(run.ex.fingers_on_tray("right"))
            run.p = normal
            out = place(sim, ps, picked)
            assert isinstance(out, Placed), out
            assert "place" in run.ex.mon.stage and "retreat" in run.ex.mon.stage
            assert abs(picked.log.metrics["final_height_err_mm"]) < 5.0
        finally:
            ps.close()
