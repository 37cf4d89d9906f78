"""A recorded trial played back into a fresh DIRECT scene (no physics), and its camera views.

``Playback`` builds the trial's world as a trial does (``build_world``, no settling) and puts
it in sample ``i`` of a recording (``sim.recorder.Motion``): every body's recorded pose and
the robot's joint angles are set (``resetBasePositionAndOrientation``, ``resetJointState``),
nothing is stepped. ``ViewCamera`` renders it with TinyRenderer: ``top`` looks straight down
on the whole room (its long side across the frame), ``robot`` is the robot's own camera
(``xtion_optical_frame``), ``orbit`` circles the robot (a turn every 30 s of simulated time).
"""

from __future__ import annotations

import math

import numpy as np
import pybullet as p

VIEWS = ("top", "robot", "orbit")
WIDTH, HEIGHT = 480, 360
ORBIT_PERIOD_S = 30.0


class Playback:
    """The trial's world in a DIRECT client; ``show(i)`` puts it in the recording's sample ``i``."""

    def __init__(self, scen, world, motion):
        from waiter_cli.sim.client import connect
        from waiter_cli.sim.world import build_world

        self.client = connect(timestep=scen.physics.timestep)
        # the jitter draws only place the bodies; every moving pose comes from the recording
        self.sim = build_world(self.client, scen, world, np.random.default_rng(0), settle=False)
        ids = {name: bid for bid, name in self.sim.names.items()}
        self.motion = m = motion
        moving = np.any(np.abs(m.pos - m.pos[:1]) > 1e-7, axis=(0, 2)) | np.any(np.abs(m.quat - m.quat[:1]) > 1e-7,
                                                                                   axis=(0, 2))
        self.bodies = [(k, ids[name]) for k, name in enumerate(m.bodies) if name in ids]
        for k, bid in self.bodies:   # every body once at its first recorded pose
            p.resetBasePositionAndOrientation(bid, m.pos[0, k], m.quat[0, k], physicsClientId=self.client)
        self.moving = [(k, bid) for k, bid in self.bodies if moving[k]]
        self.robot = self.sim.robot.body
        self.world = world

    def show(self, i: int) -> None:
        m, c = self.motion, self.client
        for k, bid in self.moving:
            p.resetBasePositionAndOrientation(bid, m.pos[i, k], m.quat[i, k], physicsClientId=c)
        for j, q in zip(m.joints, m.q[i]):
            p.resetJointState(self.robot, j, float(q), physicsClientId=c)

    def close(self) -> None:
        if p.isConnected(physicsClientId=self.client):
            p.disconnect(physicsClientId=self.client)


class ViewCamera:
    """View and projection matrices of one view, per frame."""

    def __init__(self, view: str, playback, width: int = WIDTH, height: int = HEIGHT):
        self.view, self.pb, self.w, self.h = view, playback, width, height
        aspect = width / height
        if view == "robot":
            cam = playback.sim.scenario.sensors.camera
            fov_v = math.degrees(2 * math.atan(math.tan(cam.hfov / 2) / aspect))   # the sensor's hfov
            self.proj = p.computeProjectionMatrixFOV(fov_v, aspect, 0.05, 20.0)
            return
        self.fov = 50.0 if view == "top" else 55.0
        self.proj = p.computeProjectionMatrixFOV(self.fov, aspect, 0.05, 60.0)
        if view == "top":
            (x0, x1), (y0, y1) = playback.world.interior.x, playback.world.interior.y
            t = math.tan(math.radians(self.fov) / 2)
            across, up = (x1 - x0, y1 - y0), [0, 1, 0]     # x to the right, y up
            if y1 - y0 > x1 - x0:                          # a long room lies across the frame: y right, x down
                across, up = (y1 - y0, x1 - x0), [-1, 0, 0]
            hgt = 1.05 * max(across[1] / 2 / t, across[0] / 2 / (t * aspect)) + 1.0
            c = ((x0 + x1) / 2, (y0 + y1) / 2)
            self.top = p.computeViewMatrix([c[0], c[1], hgt], [c[0], c[1], 0.0], up)

    def matrix(self, t: float):
        if self.view == "top":
            return self.top
        if self.view == "robot":
            T = self.pb.sim.robot.link_pose("xtion_optical_frame")   # z forward, y down (optical frame)
            eye = T[:3, 3]
            return p.computeViewMatrix(eye, eye + T[:3, 2], -T[:3, 1])
        x, y, _ = self.pb.sim.robot.base_pose()
        a = 2 * math.pi * t / ORBIT_PERIOD_S + math.radians(-135)
        return p.computeViewMatrix([x + 2.6 * math.cos(a), y + 2.6 * math.sin(a), 2.0], [x, y, 0.7], [0, 0, 1])

    def render(self, t: float) -> np.ndarray:
        _, _, rgba, _, _ = p.getCameraImage(self.w, self.h, self.matrix(t), self.proj, shadow=0,
                                            lightDirection=[0.4, -0.5, 1.0], renderer=p.ER_TINY_RENDERER,
                                            flags=p.ER_NO_SEGMENTATION_MASK, physicsClientId=self.pb.client)
        return np.asarray(rgba, np.uint8).reshape(self.h, self.w, 4)[:, :, :3]
