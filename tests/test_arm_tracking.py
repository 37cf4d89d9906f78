"""The arms' position motors track a joint path planned below their velocity limit, and
lag when it is planned at the limit: why the pick's Cartesian motions (approach, lift,
place, retreat) keep ``motion.cartesian_qd_share`` of ``qd_max`` (workspace trial 7: the
shoulder yaw at 0.96 of its 1 rad/s lagged 0.05 rad and the gripper ran 13 mm below its
approach line into the tray's tab)."""

from __future__ import annotations

import numpy as np
from test_manip_sim import _scene  # noqa: E402  (tests/ is on sys.path)

from waiter_cli.manipulation.params import ManipulationParams
from waiter_cli.manipulation.timing import parameterise
from waiter_cli.sim.arm_exec import Executor
from waiter_cli.sim.client import open_client
from waiter_cli.sim.world import build_world


def _lag(sim, ex, q0, q1, qd_max: float) -> np.ndarray:
    """Largest |commanded - actual| per right-arm joint along a straight joint path."""
    tr = parameterise(np.linspace(q0, q1, 30), None, qd_max, 0.45)
    cmd, errs = [q0[:7]], []
    set_arm, step = sim.robot.set_arm_positions, ex.step

    def recording_set(side, q, reset=False):
        if side == "right":
            cmd[0] = np.asarray(q, float)
        return set_arm(side, q, reset)

    def recording_step(stage, n, probe=None):
        step(stage, n, probe)
        errs.append(np.abs(sim.robot.arm_positions("right") - cmd[0]))

    sim.robot.set_arm_positions, ex.step = recording_set, recording_step
    try:
        ex.follow(tr, "test")
    finally:
        sim.robot.set_arm_positions, ex.step = set_arm, step
    sim.robot.set_arm_positions("right", q0[:7], reset=True)
    ex.wait(0.3, "test")
    return np.max(errs, axis=0)


def test_shoulder_yaw_lags_at_the_velocity_limit_and_tracks_below_it():
    share = ManipulationParams().motion.cartesian_qd_share
    qd_max = ManipulationParams().motion.qd_max
    assert share <= 0.5
    scen, world = _scene()
    with open_client() as client:
        sim = build_world(client, scen, world, None)
        ex = Executor(sim)
        q0 = np.concatenate([sim.robot.arm_positions("right"), sim.robot.arm_positions("left")])
        q1 = q0.copy()
        q1[0] += 0.4
        q1[2] += 0.6  # the shoulder yaw, the joint that lagged in the workspace study
        at_limit = _lag(sim, ex, q0, q1, qd_max)
        below = _lag(sim, ex, q0, q1, share * qd_max)
    assert at_limit[2] > 0.01, at_limit
    assert np.max(below) < 0.002, below
