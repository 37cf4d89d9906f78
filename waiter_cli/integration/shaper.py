"""A smooth carry: the base's commands shaped so they do not ring the drinks' slosh mode.

An input shaper (Singer & Seering 1990, "Preshaping command inputs to reduce system
vibration"; used for slosh-free transport, e.g. Yano & Terashima 2001) convolves every
velocity command with impulses timed on the mode's damped period ``Td = 2 pi / (omega
sqrt(1 - zeta^2))``: the ZVD shaper's three, ``[1, 2K, K^2] / (1 + K)^2`` at ``0, Td/2, Td``
with ``K = exp(-zeta pi / sqrt(1 - zeta^2))``, cancels the residual oscillation of that mode
whatever the command, and stays robust to a frequency error of about +-20 % (the cups'
modes differ with their fill). It delays a command by ``Td`` (0.3 s for a coffee cup) and
never raises its acceleration: the drive is smoothed, not slowed.

``Shaper`` replaces ``robot.drive`` of one SimWorld (the navigator's and the straight
drives' commands are stored as targets, their clamped values returned as before) and, after
every physics step while ``active()`` (the tray is carried), sends the shaped command to the
wheels; otherwise commands pass straight through.
"""

from __future__ import annotations

import math
from collections import deque


def zvd(omega: float, zeta: float) -> list[tuple[float, float]]:
    """The ZVD shaper's (delay s, amplitude) impulses for a mode of ``omega`` rad/s, ``zeta``."""
    wd = omega * math.sqrt(1 - zeta * zeta)
    k = math.exp(-zeta * math.pi / math.sqrt(1 - zeta * zeta))
    td = 2 * math.pi / wd
    s = (1 + k) ** 2
    return [(0.0, 1 / s), (td / 2, 2 * k / s), (td, k * k / s)]


class Shaper:
    """Shapes ``sim.robot.drive`` commands while ``active()`` (see the module docstring)."""

    def __init__(self, sim, impulses: list[tuple[float, float]], active):
        self.sim, self.impulses, self.active = sim, impulses, active
        self.horizon = max(d for d, _ in impulses)
        self.t = 0.0
        self.history: deque = deque()  # (time, v, w) of the targets
        self.target = self.before = (0.0, 0.0)
        self._drive = None

    def attach(self) -> Shaper:
        robot = self.sim.robot
        self._drive = robot.drive  # the class's bound method
        robot.drive = self.command
        self.sim.post_step["shaper"] = self.tick
        return self

    def detach(self) -> None:
        robot = self.sim.robot
        if "drive" in vars(robot):
            del robot.drive
        self.sim.post_step.pop("shaper", None)

    def command(self, v: float, w: float) -> tuple[float, float]:
        lim = self.sim.robot.limits
        v, w = min(max(float(v), lim.v_min), lim.v_max), min(max(float(w), -lim.w_max), lim.w_max)
        if self.active() and not self.history:
            self.before = self.target  # in force until the first shaped command
        self.target = (v, w)
        if not self.active():
            self.history.clear()
            return self._drive(v, w)
        self.history.append((self.t, v, w))
        return v, w

    def _at(self, t: float) -> tuple[float, float]:
        """The target in force at time ``t`` (the oldest kept one before the history)."""
        out = None
        for ti, v, w in self.history:
            if ti > t + 1e-12:
                break
            out = (v, w)
        return out if out is not None else self.before

    def tick(self) -> None:
        self.t += float(self.sim.dt)  # this physics step's (SimWorld.step)
        if not self.active() or not self.history:
            return
        while len(self.history) > 1 and self.history[1][0] <= self.t - self.horizon:
            self.history.popleft()  # keep the one in force at t - horizon
        v = w = 0.0
        for delay, amp in self.impulses:
            tv, tw = self._at(self.t - delay)
            v, w = v + amp * tv, w + amp * tw
        self._drive(v, w)
