"""Wheel odometry of the differential drive, with multiplicative wheel-slip noise and a
systematic wheel-radius error.

Each update integrates the wheel angle changes since the previous one; each wheel's travel
is scaled by (1 + b) (1 + e): e ~ N(0, slip_sigma) drawn per update and per wheel (slip),
b ~ N(0, radius_sigma) drawn once, per wheel, when the odometry is made (the radius the
odometry assumes is off by a fixed fraction for the whole trial: a distance scale error and,
from the left/right difference, a steady heading drift). The pose is integrated with the
midpoint heading (exact for constant-curvature segments up to O(dtheta^3)).
"""

from __future__ import annotations

import math

import numpy as np


class WheelOdometry:
    def __init__(self, radius: float = 0.095, separation: float = 0.36, slip_sigma: float = 0.0,
                 rng: np.random.Generator | None = None, start: tuple[float, float, float] = (0.0, 0.0, 0.0),
                 wheel_angles: tuple[float, float] | None = None, radius_sigma: float = 0.0):
        if (slip_sigma > 0 or radius_sigma > 0) and rng is None:
            raise ValueError("WheelOdometry: an rng is needed when slip_sigma or radius_sigma > 0")
        self.radius = radius
        self.separation = separation
        self.slip_sigma = slip_sigma
        self.rng = rng
        # the systematic error of each wheel's radius (drawn first, once: a fixed draw order)
        self.radius_error = (tuple(float(b) for b in rng.standard_normal(2) * radius_sigma)
                             if radius_sigma > 0 else (0.0, 0.0))
        self.reset(start, wheel_angles)

    @classmethod
    def from_noise(cls, noise, rng: np.random.Generator | None, start=(0.0, 0.0, 0.0), wheel_angles=None,
                   radius: float | None = None, separation: float | None = None) -> "WheelOdometry":
        """The odometry of a scenario's ``sensors.odometry`` (an ``OdometryNoise``), with the
        robot's wheel radius and separation unless given."""
        from waiter_cli.sim.robot import WHEEL_RADIUS, WHEEL_SEPARATION

        return cls(WHEEL_RADIUS if radius is None else radius, WHEEL_SEPARATION if separation is None else separation,
                   noise.slip_sigma, rng, start=start, wheel_angles=wheel_angles, radius_sigma=noise.radius_sigma)

    def reset(self, pose: tuple[float, float, float], wheel_angles: tuple[float, float] | None = None) -> None:
        """Restart at ``pose``; the next update's angles are the reference unless given here."""
        self.x, self.y, self.yaw = (float(v) for v in pose)
        self._last = None if wheel_angles is None else (float(wheel_angles[0]), float(wheel_angles[1]))
        self.distance = 0.0

    @property
    def pose(self) -> tuple[float, float, float]:
        return (self.x, self.y, self.yaw)

    def update(self, left_wheel_angle: float, right_wheel_angle: float) -> tuple[float, float, float]:
        """Integrate to the given wheel angles (rad, as read from the joints); returns (x, y, yaw)."""
        left, right = float(left_wheel_angle), float(right_wheel_angle)
        if self._last is None:
            self._last = (left, right)
            return self.pose
        dl = (left - self._last[0]) * self.radius * (1.0 + self.radius_error[0])
        dr = (right - self._last[1]) * self.radius * (1.0 + self.radius_error[1])
        self._last = (left, right)
        if self.slip_sigma > 0:
            el, er = self.rng.standard_normal(2) * self.slip_sigma
            dl *= 1.0 + el
            dr *= 1.0 + er
        ds = 0.5 * (dl + dr)
        dth = (dr - dl) / self.separation
        mid = self.yaw + 0.5 * dth
        self.x += ds * math.cos(mid)
        self.y += ds * math.sin(mid)
        self.yaw = math.atan2(math.sin(self.yaw + dth), math.cos(self.yaw + dth))
        self.distance += abs(ds)
        return self.pose
