"""The frozen-arm variant: same links at the same poses, far fewer moving joints, stands still."""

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
        assert ra.links == rb.links and ra.joints == rb.joints
        for name in ra.links:
            if name in ("base_footprint",):
                continue
            np.testing.assert_allclose(rb.link_pose(name), ra.link_pose(name), atol=1e-9, err_msg=name)
        movable = [j for j in range(p.getNumJoints(rb.body, physicsClientId=b))
                   if p.getJointInfo(rb.body, j, physicsClientId=b)[2] != p.JOINT_FIXED]
        assert len(movable) == 4  # two wheels, pan, tilt
        np.testing.assert_allclose(rb.arm_positions("right"), ra.arm_positions("right"), atol=1e-9)
        with pytest.raises(RuntimeError):
            rb.set_arm_positions("right", np.zeros(7))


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
