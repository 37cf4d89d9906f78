"""The frozen-arm variant: every URDF link at the same pose (merged links included), 4 links
left to simulate, base pose and teleport right although merging moved the base's centre of
mass, stands still."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from waiter_cli.sim.client import open_client
from waiter_cli.sim.robot import Phoebe


def _floor(c):
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[5, 5, 0.05], physicsClientId=c)
    p.createMultiBody(0, col, basePosition=[0, 0, -0.05], physicsClientId=c)


def test_frozen_arms_keep_links_and_poses():
    with open_client() as a, open_client() as b:
        ra, rb = Phoebe.load(a, (0.5, -0.2, 0.3)), Phoebe.load(b, (0.5, -0.2, 0.3), frozen_arms=True)
        # two wheels, pan, tilt and the two casters (fixed, kept for their friction): the rest is merged
        assert set(rb.joints) == {"left_wheel_joint", "right_wheel_joint", "ptu_pan_joint", "ptu_tilt_joint",
                                  "front_caster_joint", "rear_caster_joint"}
        assert np.linalg.norm(rb._T_base_com[:3, 3]) > 0.05  # the merged base's COM is off base_footprint
        assert p.getDynamicsInfo(rb.body, rb.links["rear_caster_link"], physicsClientId=b)[1] == pytest.approx(0.02)
        for r in (ra, rb):
            r.set_ptu(0.4, -0.3, reset=True)
        for name in ra.links:
            np.testing.assert_allclose(rb.link_pose(name), ra.link_pose(name), atol=1e-6, err_msg=name)
        np.testing.assert_allclose(rb.base_pose(), (0.5, -0.2, 0.3), atol=1e-9)
        for r in (ra, rb):
            r.teleport((1.0, 2.0, -2.5))
        np.testing.assert_allclose(rb.base_pose(), (1.0, 2.0, -2.5), atol=1e-9)
        np.testing.assert_allclose(rb.link_pose("hokuyo_link"), ra.link_pose("hokuyo_link"), atol=1e-6)
        np.testing.assert_allclose(rb.arm_positions("right"), ra.arm_positions("right"), atol=1e-9)
        with pytest.raises(RuntimeError):
            rb.set_arm_positions("right", np.zeros(7))


def _mass_properties(robot, client):
    """Total mass, centre of mass and inertia about it (world frame) of all links."""
    items = []
    for j in range(-1, p.getNumJoints(robot.body, physicsClientId=client)):
        d = p.getDynamicsInfo(robot.body, j, physicsClientId=client)
        if j == -1:
            pos, orn = p.getBasePositionAndOrientation(robot.body, physicsClientId=client)
        else:
            pos, orn = p.getLinkState(robot.body, j, computeForwardKinematics=True, physicsClientId=client)[:2]
        R = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
        items.append((d[0], np.array(pos), R @ np.diag(d[2]) @ R.T))
    M = sum(m for m, _, _ in items)
    com = sum(m * x for m, x, _ in items) / M
    inertia = sum(I + m * ((x - com) @ (x - com) * np.eye(3) - np.outer(x - com, x - com)) for m, x, I in items)
    return M, com, inertia


def test_merging_keeps_mass_centre_of_mass_and_inertia():
    """PyBullet's URDF_MERGE_FIXED_LINKS got the centre of mass wrong by 28 cm; ours must not."""
    with open_client() as a, open_client() as b:
        ra, rb = Phoebe.load(a, (0.0, 0.0, 0.7)), Phoebe.load(b, (0.0, 0.0, 0.7), frozen_arms=True)
        Ma, ca, Ia = _mass_properties(ra, a)
        Mb, cb, Ib = _mass_properties(rb, b)
        assert Mb == pytest.approx(Ma)
        np.testing.assert_allclose(cb, ca, atol=1e-6)
        assert ca[0] < -0.02  # behind the wheel axle: the rear caster carries load
        np.testing.assert_allclose(Ib, Ia, atol=1e-5)


def test_frozen_robot_stands_still():
    with open_client() as c:
        _floor(c)
        r = Phoebe.load(c, (0.0, 0.0, 0.0), frozen_arms=True)
        for _ in range(240):
            p.stepSimulation(physicsClientId=c)
        x0 = np.array(r.base_pose())
        for _ in range(240 * 5):
            p.stepSimulation(physicsClientId=c)
        assert np.abs(np.array(r.base_pose()) - x0).max() < 1e-3
