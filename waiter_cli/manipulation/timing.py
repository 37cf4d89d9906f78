"""Time parameterisation of joint paths (pure numpy).

Each segment gets the shortest duration that keeps every joint within ``qd_max`` (rad/s)
and the end effector(s) within ``v_lin`` (m/s); the resulting "full-speed clock" tau is
then traversed with a trapezoidal rate profile (rate <= 1, ramps of ``ramp_s``), so the
limits hold everywhere and the motion starts and ends at rest.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Trajectory:
    t: np.ndarray        # (n,) time stamps, t[0] = 0
    q: np.ndarray        # (n, d) waypoints
    tau: np.ndarray      # (n,) full-speed clock at each waypoint

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    def sample(self, t: float) -> np.ndarray:
        """Joint values at time ``t`` (linear between waypoints of the full-speed clock)."""
        s = _tau_of_t(t, self._T, self.tau[-1], self._ramp)
        k = int(np.clip(np.searchsorted(self.tau, s, side="right") - 1, 0, len(self.tau) - 2)) if len(self.tau) > 1 else 0
        if len(self.tau) == 1:
            return self.q[0].copy()
        span = self.tau[k + 1] - self.tau[k]
        f = 0.0 if span <= 0 else min(1.0, max(0.0, (s - self.tau[k]) / span))
        return self.q[k] + f * (self.q[k + 1] - self.q[k])

    _T: float = 0.0
    _ramp: float = 0.0


def _tau_of_t(t: float, T: float, tau_end: float, ramp: float) -> float:
    """Position along the full-speed clock of a trapezoidal rate profile (0 -> 1 -> 0)."""
    if tau_end <= 0.0:
        return 0.0
    t = min(max(t, 0.0), T)
    if t < ramp:
        return 0.5 * t * t / ramp
    if t > T - ramp:
        d = T - t
        return tau_end - 0.5 * d * d / ramp
    return 0.5 * ramp + (t - ramp)


def parameterise(q, ee_points=None, qd_max: float = 1.0, v_lin: float = 0.45,
                 ramp_s: float = 0.3, speed_scale: float = 1.0) -> Trajectory:
    """``q``: (n, d) waypoints; ``ee_points``: optional list of (n, 3) ee position arrays
    (one per arm) for the linear-speed limit. ``speed_scale`` <= 1 slows everything."""
    q = np.asarray(q, dtype=float)
    dq = np.abs(np.diff(q, axis=0))
    seg = dq.max(axis=1) / (qd_max * speed_scale) if len(q) > 1 else np.zeros(0)
    for pts in ee_points or ():
        d = np.linalg.norm(np.diff(np.asarray(pts, float), axis=0), axis=1)
        seg = np.maximum(seg, d / (v_lin * speed_scale))
    tau = np.concatenate([[0.0], np.cumsum(seg)])
    tau_end = float(tau[-1])
    ramp = ramp_s if tau_end > 0 else 0.0
    # trapezoid with rate 1 in the middle: T = tau_end + ramp (ramps cover ramp/2 each)
    if tau_end < ramp:  # short motion: triangular profile, peak rate < 1
        ramp = tau_end
    T = tau_end + ramp
    t = np.array([_t_of_tau(s, T, tau_end, ramp) for s in tau])
    traj = Trajectory(t, q, tau)
    traj._T, traj._ramp = T, ramp
    return traj


def _t_of_tau(s: float, T: float, tau_end: float, ramp: float) -> float:
    if ramp <= 0.0:
        return s
    if s < 0.5 * ramp:
        return float(np.sqrt(2.0 * s * ramp))
    if s > tau_end - 0.5 * ramp:
        return float(T - np.sqrt(max(0.0, 2.0 * (tau_end - s) * ramp)))
    return s - 0.5 * ramp + ramp


def max_rates(traj: Trajectory, dt: float = 0.005) -> float:
    """Largest joint speed (rad/s) of the sampled trajectory (for tests)."""
    ts = np.arange(0.0, traj.duration + dt, dt)
    qs = np.array([traj.sample(t) for t in ts])
    return float(np.max(np.abs(np.diff(qs, axis=0))) / dt) if len(qs) > 1 else 0.0
