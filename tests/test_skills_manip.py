"""The perception and manipulation skills on the real simulator: the planning scene follows
the base pose the robot believes, perceive and pick return a Failure (not an exception),
and pick then place passes on the shipped scene."""

from __future__ import annotations

import math
import zlib

import numpy as np
from test_manip_sim import _scene, pick_with  # noqa: E402  (tests/ is on sys.path)

from waiter_cli.kinematics.phoebe import mirror_right_to_left
from waiter_cli.manipulation import kinematics as K
from waiter_cli.manipulation.skills import Picked, Placed
from waiter_cli.sim.planning_scene import PlanningScene
from waiter_cli.skills import Failure


def test_set_base_pose_moves_the_planning_robot():
    scen, world = _scene()
    st = scen.robot.start
    ps = PlanningScene(world)
    try:
        # both grippers below the table top, in front of its edge
        res = K.arm_model("right").ik(K.grasp_pose((0.3, -0.224, 0.60), "horizontal"), None,
                                      np.random.default_rng(0), restarts=20)
        assert res.ok
        q_r, q_l = res.q, mirror_right_to_left(res.q)
        ps.set_base_pose(st.x, st.y, st.yaw)
        assert ps.valid(q_r, q_l), ps.collisions(q_r, q_l)
        closer = (st.x + 0.3 * math.cos(st.yaw), st.y + 0.3 * math.sin(st.yaw), st.yaw)
        ps.set_base_pose(*closer)
        assert np.allclose(ps.T_world_base[:2, 3], closer[:2])
        hits = ps.collisions(q_r, q_l)
        assert any(h.startswith(("right_arm", "left_arm")) and h.endswith("-tray_table") for h in hits), hits
        ps.set_base_pose(st.x, st.y, st.yaw)
        assert ps.valid(q_r, q_l)
    finally:
        ps.close()


class _Ctx:
    """The part of a TrialContext the perception skill uses: one generator per stream."""

    def rng(self, stream: str) -> np.random.Generator:
        return np.random.default_rng(zlib.crc32(stream.encode()))


def test_perceive_returns_a_failure_when_it_sees_no_tray():
    from waiter_cli.campaigns.perception.params import handle_style
    from waiter_cli.perception.params import PerceptionParams, pipeline_dict
    from waiter_cli.perception.skill import Sensed, perceive
    from waiter_cli.sim.client import open_client
    from waiter_cli.sim.world import build_world

    scen, world = _scene()
    pipe = PerceptionParams.model_validate(pipeline_dict("default", handle_style(scen)))
    with open_client() as client:
        sim = build_world(client, scen, world, None)
        away = perceive(_Ctx(), sim, scen.sensors.camera, pipe, 1.5, 0.3, 0.3)  # looking sideways, up
        seen = perceive(_Ctx(), sim, scen.sensors.camera, pipe, 0.0, -0.7, 0.6)
    assert isinstance(away, Failure) and away.stage == "perception", away
    assert away.reason.startswith("handles not found (")
    assert isinstance(seen, Sensed) and seen.estimate.found


def test_pick_out_of_reach_returns_an_ik_failure():
    out, _, log = pick_with(np.array([1.0, 0.0, 0.0]))
    assert out == Failure(out.stage, out.reason) and out.stage == "ik", out
    assert log.metrics["mirrored"] in (0, 1) and "max_tilt_deg" in log.metrics


def test_pick_then_place_on_the_shipped_scene_passes():
    # placed onto the surface as a caller perceived it (here: exactly), the guarded lowering
    # stops when the table takes the tray, so it is let go resting, not dropped
    picked, placed, log = pick_with(np.zeros(3), then_place=True, surface_dz=0.0)
    assert isinstance(picked, Picked), picked
    assert picked.held.table == "tray_table" and picked.held.q_right.shape == (7,)
    assert isinstance(placed, Placed), placed
    assert placed.table == "tray_table" and placed.log is log
    m = log.metrics
    assert list(m)[-8:] == ["place_table_force_n", "release_height_mm", "final_tilt_deg", "final_height_err_mm",
                            "max_tilt_deg", "max_roll_deg", "max_pitch_deg", "sim_time_s"]
    assert 0.0 <= m["release_height_mm"] <= 3.0, m["release_height_mm"]
    assert 0.05 <= m["lift_height_m"] <= 0.08 and m["max_tilt_deg"] <= 3.0
    assert abs(m["final_height_err_mm"]) <= 5.0
    assert {"lift", "hold", "place", "release", "down"} <= set(log.monitor.stage)


def test_a_bad_re_look_is_outvoted_by_the_prediction_and_another_look():
    """The re-look's vote: of the odometry-carried estimate, the re-look and one more look
    from another viewpoint, each handle is the one agreeing best with the other two."""
    from waiter_cli.manipulation.skills import _most_agreeing

    pred, bad, good = np.array([0.50, 0.27, 0.655]), np.array([0.522, 0.275, 0.654]), np.array([0.499, 0.276, 0.655])
    for order in ([pred, bad, good], [bad, good, pred], [good, pred, bad]):
        pick = _most_agreeing(order)
        assert not np.array_equal(pick, bad) and np.linalg.norm(pick - good) < 0.007
