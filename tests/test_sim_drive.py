"""Phoebe drives on its wheels (velocity-controlled wheel joints); odometry follows it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from waiter_cli.config.scenario import Scenario
from waiter_cli.config.world import World
from waiter_cli.sim.client import open_client
from waiter_cli.sim.odometry import WheelOdometry
from waiter_cli.sim.robot import DriveLimits
from waiter_cli.sim.world import build_world

HALL = World(name="hall", interior={"x": [-2, 14], "y": [-4, 4]})
SCEN = Scenario(name="hall", tray=None, robot={"start": {"x": 0, "y": 0, "yaw": 0}})
ODO_EVERY = 4  # odometry updates at 60 Hz


@pytest.fixture
def hall():
    with open_client() as client:
        yield build_world(client, SCEN, HALL, None)


def _ramp(cur: float, target: float, step: float) -> float:
    return min(target, cur + step) if target >= cur else max(target, cur - step)


class Driver:
    """Steps the sim with acceleration-limited unicycle commands and two odometries."""

    def __init__(self, sim, slip_sigma=0.01, seed=0, acc=0.8, alpha=1.5):
        self.sim, self.acc, self.alpha = sim, acc, alpha
        pose, wheels = sim.robot.base_pose(), sim.robot.wheel_angles()
        self.exact = WheelOdometry(start=pose, wheel_angles=wheels)
        self.noisy = WheelOdometry(slip_sigma=slip_sigma, rng=np.random.default_rng(seed), start=pose,
                                   wheel_angles=wheels)
        self.v = self.w = 0.0
        self.i = 0
        self.max_tilt = 0.0

    def step(self, v_target: float, w_target: float) -> None:
        dt = self.sim.time_step
        self.v = _ramp(self.v, v_target, self.acc * dt)
        self.w = _ramp(self.w, w_target, self.alpha * dt)
        self.sim.robot.drive(self.v, self.w)
        self.sim.step(1)
        self.i += 1
        if self.i % ODO_EVERY == 0:
            wheels = self.sim.robot.wheel_angles()
            self.exact.update(*wheels)
            self.noisy.update(*wheels)
        T = self.sim.base_matrix()
        self.max_tilt = max(self.max_tilt, math.degrees(math.acos(min(1.0, T[2, 2]))))

    def stop(self, seconds: float = 1.5) -> None:
        for _ in range(int(seconds / self.sim.time_step)):
            self.step(0.0, 0.0)
        wheels = self.sim.robot.wheel_angles()
        self.exact.update(*wheels)
        self.noisy.update(*wheels)


def test_drive_forward_one_metre(hall):
    d = Driver(hall)
    v, stop_at = 0.5, 1.0 - 0.5 * 0.5 ** 2 / 0.8   # start braking so that it stops near 1 m
    while d.exact.x < stop_at:
        d.step(v, 0.0)
        assert d.i < 10 * 240
    d.stop()
    x, y, yaw = hall.robot.base_pose()
    assert x == pytest.approx(1.0, abs=0.02)
    assert abs(y) < 0.005 and abs(yaw) < math.radians(0.5)
    # Bullet's soft contacts let the wheels creep ~0.6 % (the robot travels a little less than
    # wheel angle x radius); beyond that the noise-free odometry follows the ground truth
    ex, ey, eyaw = np.subtract(d.exact.pose, (x, y, yaw))
    assert abs(ex) < 0.01 * x and abs(ey) < 0.003 and abs(eyaw) < math.radians(0.3)
    ex, ey, eyaw = np.subtract(d.noisy.pose, (x, y, yaw))
    assert math.hypot(ex, ey) < 0.02 and abs(eyaw) < math.radians(1.0)
    assert d.max_tilt < 1.0


def test_turn_ninety_degrees(hall):
    d = Driver(hall)
    goal = math.pi / 2
    while d.exact.yaw < goal - 0.5 * 1.0 ** 2 / 1.5:
        d.step(0.0, 1.0)
        assert d.i < 10 * 240
    d.stop()
    x, y, yaw = hall.robot.base_pose()
    assert yaw == pytest.approx(goal, abs=math.radians(3))
    assert math.hypot(x, y) < 0.01  # turned on the spot
    assert d.exact.yaw == pytest.approx(yaw, abs=math.radians(1))
    assert d.noisy.yaw == pytest.approx(yaw, abs=math.radians(2))


def test_default_limits_clamp_the_command(hall):
    assert hall.robot.drive(1.85, 3.0) == pytest.approx((hall.robot.limits.v_max, hall.robot.limits.w_max))


def test_stable_at_thesis_speed_with_raised_limits(hall):
    hall.robot.limits = DriveLimits(v_max=1.85, v_min=-1.85, w_max=2.5)
    d = Driver(hall, acc=1.5)
    speeds = []
    for _ in range(int(3.5 / hall.time_step)):
        x0 = hall.robot.base_pose()[0]
        d.step(1.85, 0.0)
        if d.v >= 1.85:
            speeds.append((hall.robot.base_pose()[0] - x0) / hall.time_step)
    assert len(speeds) > 240
    assert np.mean(speeds[-240:]) == pytest.approx(1.85, rel=0.03)
    x, y, yaw = hall.robot.base_pose()
    assert x > 5.0
    assert abs(y) < 0.03 and abs(yaw) < math.radians(1.5)
    assert d.max_tilt < 2.0
    assert abs(hall.base_matrix()[2, 3]) < 0.01
    assert d.exact.x == pytest.approx(x, rel=0.01)
