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
