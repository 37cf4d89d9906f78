"""Short, slow base motions on the wheels for aligning in front of a table: turn on the
spot, drive straight (forward or backward), turn on the spot, each closed on the wheel
odometry (``sim.odometry.WheelOdometry``, started at the pose the robot believes), never on
the true pose. Velocity commands go through ``Phoebe.drive`` (unicycle -> wheel speeds);
every segment ends with the robot braked.

``turn_drive_turn(start, goal, backoff=...)`` gives the segments of a motion and
``sample_poses`` the poses along it (for a collision check before driving).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


@dataclass
class Segment:
    kind: str          # "turn" or "drive"
    target: tuple      # turn: (yaw,), drive: (x, y, reverse)


def turn_drive_turn(start, goal, min_move: float = 0.004, backoff: float = 0.0) -> list[Segment]:
    """Segments from ``start`` to ``goal`` (world x, y, yaw): turn to face the goal point
    (or away from it, driving backwards, whichever turns less), drive, turn to its yaw.
    ``backoff`` > 0: do that to the point ``backoff`` m before the goal on its heading and
    drive the rest straight (the turns then happen away from what is in front of the goal)."""
    x0, y0, yaw0 = start
    x, y, yaw = goal
    if backoff > 0:
        pre = (x - backoff * math.cos(yaw), y - backoff * math.sin(yaw), yaw)
        return turn_drive_turn(start, pre, min_move) + [Segment("drive", (x, y, False))]
    dist = math.hypot(x - x0, y - y0)
    segs = []
    if dist > min_move:
        head = math.atan2(y - y0, x - x0)
        reverse = abs(_wrap(head - yaw0)) > math.pi / 2
        if reverse:
            head = _wrap(head + math.pi)
        segs += [Segment("turn", (head,)), Segment("drive", (x, y, reverse))]
    segs.append(Segment("turn", (yaw,)))
    return segs


def sample_poses(start, segments: list[Segment], step: float = 0.02) -> list[tuple[float, float, float]]:
    """Poses along the segments every ``step`` m (or ``step`` rad of turning)."""
    x, y, yaw = start
    out = [(x, y, yaw)]
    for s in segments:
        if s.kind == "turn":
            d = _wrap(s.target[0] - yaw)
            n = max(1, int(math.ceil(abs(d) / step)))
            out += [(x, y, _wrap(yaw + d * i / n)) for i in range(1, n + 1)]
            yaw = s.target[0]
        else:
            gx, gy, _ = s.target
            n = max(1, int(math.ceil(math.hypot(gx - x, gy - y) / step)))
            out += [(x + (gx - x) * i / n, y + (gy - y) * i / n, yaw) for i in range(1, n + 1)]
            x, y = gx, gy
    return out


class BaseDriver:
    """Executes segments on the wheels of ``sim.robot`` with ``odom`` as the only feedback;
    ``time`` is the simulated seconds spent."""

    def __init__(self, sim, odom, params, control_dt: float = 0.02):
        self.sim, self.odom, self.p = sim, odom, params
        self.n = max(1, int(round(control_dt / sim.time_step)))
        self.dt = self.n * sim.time_step
        self.time = 0.0

    def _tick(self, v: float, w: float) -> tuple[float, float, float]:
        self.sim.robot.drive(v, w)
        self.sim.step(self.n)
        self.time += self.dt
        return self.odom.update(*self.sim.robot.wheel_angles())

    def stop(self, max_s: float = 3.0) -> None:
        t = 0.0
        while not self.sim.robot.braked and t < max_s:
            self._tick(0.0, 0.0)
            t += self.dt
        if not self.sim.robot.braked:
            self.sim.robot.brake()

    def turn(self, yaw: float, timeout: float) -> bool:
        p, t = self.p, 0.0
        tol = math.radians(p.yaw_tol_deg)
        while t < timeout:
            e = _wrap(yaw - self.odom.yaw)
            if abs(e) < tol:
                break
            w = float(np.clip(p.k_ang * e, -p.w_max, p.w_max))
            if abs(w) < 0.05:
                w = math.copysign(0.05, e)
            self._tick(0.0, w)
            t += self.dt
        self.stop()
        return abs(_wrap(yaw - self.odom.yaw)) < 2 * tol

    def drive(self, x: float, y: float, reverse: bool, timeout: float) -> bool:
        p, t = self.p, 0.0
        sign = -1.0 if reverse else 1.0
        while t < timeout:
            ox, oy, oyaw = self.odom.pose
            ex, ey = x - ox, y - oy
            along = sign * (math.cos(oyaw) * ex + math.sin(oyaw) * ey)  # remaining distance along the travel
            if abs(along) < p.pos_tol_m:
                break
            v = sign * float(np.clip(p.k_lin * along, -p.v_max, p.v_max))
            if abs(v) < 0.01:
                v = math.copysign(0.01, v)
            w = 0.0
            if math.hypot(ex, ey) > 0.03:  # steer towards the goal point while far from it
                head = math.atan2(ey, ex) if not reverse else _wrap(math.atan2(ey, ex) + math.pi)
                w = float(np.clip(p.k_ang * _wrap(head - oyaw), -p.w_max, p.w_max))
            self._tick(v, w)
            t += self.dt
        self.stop()
        ox, oy, _ = self.odom.pose
        return math.hypot(x - ox, y - oy) < 3 * p.pos_tol_m + 0.005

    def run(self, segments: list[Segment]) -> str:
        """Drive the segments; '' when done, else which segment did not converge."""
        for s in segments:
            ok = self.turn(s.target[0], self.p.segment_timeout_s) if s.kind == "turn" else \
                self.drive(*s.target, self.p.segment_timeout_s)
            if not ok:
                return f"{s.kind} did not converge within {self.p.segment_timeout_s:.0f} s (odometry)"
        return ""
