"""Base motions the behaviour tree adds around the navigator, and the carry monitor.

``straight`` drives the base straight on its wheels (MoveBack; the last ``back_m`` up to a
table, where the navigator's inflated costmap would not let it go): the speed ramped within
the acceleration limit, the heading held by wheel odometry (the robot's own sensor, with its
slip noise), the distance measured by odometry too; every ``contact_s`` the contacts are
read with the navigator's rule (:func:`waiter_cli.sim.contacts.collisions`: the held tray
against the robot is no collision, against anything else it is).

``CarryMonitor`` samples, while the tray is carried, its tilt, its motion relative to the
grippers (slip) and the plan-view clearance of the robot (to every world object but the
``skip`` ones: the table it docks at) and of the tray (to every object rising above its
bottom: not the table tops it is carried over); true poses, read for scoring only. It wraps
``sim.step`` of that one SimWorld while inside its ``with`` block, so it sees every physics
step of the navigator as well (at the step the navigator sets).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .geometry import FOOTPRINT, clearance, outline, shapes

TRAY_BELOW_M = 0.02  # the tray frame is its bottom face's centre; margin for a tilted edge


@dataclass
class Straight:
    travelled_m: float = 0.0                          # by odometry (signed)
    sim_s: float = 0.0
    collisions: int = 0
    collided_with: list[str] = field(default_factory=list)
    odom_delta: tuple[float, float, float] = (0.0, 0.0, 0.0)  # in the start frame (x ahead, y left, yaw)
    truth: list[tuple[float, float, float]] = field(default_factory=list)


def straight(sim, rng, *, speed: float, acc: float, distance: float | None = None, seconds: float | None = None,
             held=(), control_hz: float = 30.0, settle_s: float = 0.5, contact_s: float = 1 / 30) -> Straight:
    """Drive straight: ``distance`` metres (signed; odometry) or ``seconds`` at ``speed``
    (its sign: the direction). The scenario's physics step; ramps within ``acc``."""
    from waiter_cli.sim.contacts import collisions, held_bodies
    from waiter_cli.sim.odometry import WheelOdometry
    from waiter_cli.sim.robot import WHEEL_RADIUS, WHEEL_SEPARATION, DriveLimits

    robot, dt = sim.robot, sim.time_step
    held_ids = held_bodies(held, sim.bodies)
    noise = sim.scenario.sensors.odometry
    odom = WheelOdometry.from_noise(noise, rng, wheel_angles=robot.wheel_angles(), radius=WHEEL_RADIUS,
                                    separation=WHEEL_SEPARATION)  # the scenario's slip and radius error
    direction = math.copysign(1.0, distance if distance is not None else speed)
    v_max, goal = abs(speed), abs(distance) if distance is not None else None
    out = Straight()
    limits = robot.limits
    robot.limits = DriveLimits(v_max=max(limits.v_max, v_max), v_min=min(limits.v_min, -v_max),
                               w_max=limits.w_max, wheel_force=limits.wheel_force)
    per = max(1, int(round(1.0 / (control_hz * dt))))
    every = max(1, int(round(contact_s / dt)))
    in_contact, v, k = False, 0.0, 0

    def run(v_target_of):
        nonlocal v, k, in_contact
        while True:
            x, y, yaw = odom.update(*robot.wheel_angles())
            target = v_target_of(math.hypot(x, y), out.sim_s)
            if target is None:
                return
            v = min(target, v + acc * dt * per) if target >= v else max(target, v - acc * dt * per)
            robot.drive(direction * v, -2.0 * yaw)  # hold the odometry heading
            for _ in range(per):
                sim.step(1)
                k += 1
                out.sim_s += dt
                if k % every == 0:
                    cs = collisions(sim.client, robot, sim.bodies, held_ids)
                    if cs and not in_contact:
                        out.collisions += 1
                        out.collided_with += [c.label for c in cs if c.label not in out.collided_with]
                    in_contact = bool(cs)
            out.truth.append(robot.base_pose())

    def cruise(d, t):
        if goal is not None:
            left = goal - d
            if left <= 0.002:
                return None
            return max(0.02, min(v_max, math.sqrt(2 * acc * left)))
        return v_max if t < seconds else None

    try:
        run(cruise)
        run(lambda d, t, t_end=out.sim_s + max(v / acc, 0.0) + dt: 0.0 if t < t_end else None)
        robot.drive(0.0, 0.0)
        for _ in range(max(1, int(round(settle_s / dt)))):
            sim.step(1)
            out.sim_s += dt
    finally:
        robot.limits = limits
    x, y, yaw = odom.update(*robot.wheel_angles())
    out.travelled_m = direction * math.hypot(x, y)
    out.odom_delta = (x, y, yaw)
    return out


@dataclass
class CarrySamples:
    t: list[float] = field(default_factory=list)
    tilt: list[float] = field(default_factory=list)
    z: list[float] = field(default_factory=list)
    slip_mm: list[float] = field(default_factory=list)
    clearance_m: list[float] = field(default_factory=list)
    nearest: list[str] = field(default_factory=list)
    path: list[tuple[float, float]] = field(default_factory=list)


class CarryMonitor:
    """Samples the carried tray every ``period_s`` of simulated time (see the module docstring)."""

    def __init__(self, sim, tray_outline: np.ndarray, t0: float = 0.0, period_s: float = 0.1,
                 skip_clearance: tuple[str, ...] = ()):
        self.sim, self.outline, self.period = sim, tray_outline, period_s
        self.s = CarrySamples()
        self.t, self._next = t0, t0
        self.skip = skip_clearance
        self._ref = None  # the tray in the right gripper's frame when the carry started
        self._shapes = shapes(sim.world)

    def _rel(self) -> np.ndarray:
        G = self.sim.robot.link_pose("right_arm_gripper_finger1_link")
        return np.linalg.inv(G) @ self.sim.tray_pose()

    def __enter__(self) -> CarryMonitor:
        from waiter_cli.sim.settings import physics_parameters

        self._ref = self._rel()
        orig = self.sim.step
        client = self.sim.client

        def step(n: int = 1):
            for _ in range(int(n)):
                orig(1)
                self.t += physics_parameters(client)["fixedTimeStep"]  # the navigator may change it (~1 us)
                if self.t >= self._next - 1e-9:
                    self.sample()
                    self._next = self.t + self.period

        self.sim.step = step
        self.sample()
        return self

    def __exit__(self, *exc) -> None:
        del self.sim.step  # the class's method again

    def sample(self) -> None:
        from waiter_cli.sim.arm_exec import tilt_deg

        T = self.sim.tray_pose()
        s = self.s
        s.t.append(round(self.t, 3))
        s.tilt.append(tilt_deg(T))
        s.z.append(float(T[2, 3]))
        s.slip_mm.append(float(1000 * np.linalg.norm(self._rel()[:3, 3] - self._ref[:3, 3])))
        pose = self.sim.robot.base_pose()
        ct, ctheta = math.cos(math.atan2(T[1, 0], T[0, 0])), math.sin(math.atan2(T[1, 0], T[0, 0]))
        tray = np.stack([T[0, 3] + ct * self.outline[:, 0] - ctheta * self.outline[:, 1],
                         T[1, 3] + ctheta * self.outline[:, 0] + ct * self.outline[:, 1]], axis=1)
        world = self.sim.world
        d, name = clearance(world, outline(FOOTPRINT, pose), self.skip, outlines=self._shapes)
        d_tray, name_tray = clearance(world, tray, above=float(T[2, 3]) - TRAY_BELOW_M, outlines=self._shapes)
        if d_tray < d:
            d, name = d_tray, f"tray-{name_tray}"
        s.clearance_m.append(d)
        s.nearest.append(name)
        s.path.append((pose[0], pose[1]))
