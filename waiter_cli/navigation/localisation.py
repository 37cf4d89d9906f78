"""AMCL-like particle filter: odometry motion model, likelihood-field sensor model.

* Motion: ``sample_motion_model_odometry`` (Thrun et al., Probabilistic Robotics,
  Table 5.6) with AMCL's tweaks (``rot1 = 0`` for tiny translations; noise of a backwards
  move measured against the reversed heading). ``alpha = (a1, a2, a3, a4)``: rotation
  noise from rotation / translation, translation noise from translation / rotation.
* Sensor: AMCL's ``likelihood_field`` model. The distance field of the map's occupied
  cells (``distance_transform_edt``, capped at ``max_occ_dist``) is precomputed; for each
  of ``max_beams`` evenly picked beams with ``range < range_max`` the end point's
  distance ``z`` gives ``pz = z_hit * exp(-z^2 / (2 sigma_hit^2)) + z_rand / range_max``
  and a particle's weight is multiplied by ``1 + sum(pz^3)`` (AMCL's ad-hoc combination,
  far less over-confident than a product over beams). End points off the map use
  ``max_occ_dist``.
* Resampling: low-variance (systematic) whenever the effective sample size falls below
  ``resample_threshold * n``.
* :meth:`ParticleFilter.step` applies AMCL's gating: a filter update only after the
  odometry moved ``update_min_d`` metres or ``update_min_a`` radians.

Everything random comes from the ``numpy.random.Generator`` passed in.
"""

from __future__ import annotations

import math

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from .grid import OccupancyGrid


def wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


@dataclass
class PoseEstimate:
    mean: np.ndarray  # (3,) x, y, yaw (circular mean)
    cov: np.ndarray  # (3, 3), yaw deviations wrapped around the mean
    n_eff: float


class ParticleFilter:
    def __init__(self, grid: OccupancyGrid, n_particles: int, rng: np.random.Generator,
                 alpha=(0.05, 0.05, 0.05, 0.05), z_hit: float = 0.9, z_rand: float = 0.5,
                 sigma_hit: float = 0.1, max_beams: int = 180, update_min_d: float = 0.2,
                 update_min_a: float = 0.2, max_occ_dist: float = 2.0, resample_threshold: float = 0.5,
                 laser_pose=(0.0, 0.0, 0.0), occupied_threshold: int = 65, model: str = "amcl"):
        if not isinstance(rng, np.random.Generator):
            raise TypeError("rng must be a numpy.random.Generator")
        if grid.origin[2]:
            raise ValueError("the particle filter needs a map with origin yaw 0")
        self.grid, self.n, self.rng = grid, int(n_particles), rng
        self.alpha = tuple(float(a) for a in alpha)
        self.z_hit, self.z_rand, self.sigma_hit = float(z_hit), float(z_rand), float(sigma_hit)
        self.max_beams = int(max_beams)
        self.update_min_d, self.update_min_a = float(update_min_d), float(update_min_a)
        self.resample_threshold = float(resample_threshold)
        self.laser_pose = np.asarray(laser_pose, dtype=float)
        if model not in ("amcl", "product"):
            raise ValueError(f"unknown sensor model '{model}' (amcl, product)")
        self.model = model
        occ = grid.data >= occupied_threshold
        d = ndimage.distance_transform_edt(~occ) * grid.resolution if occ.any() else np.full(occ.shape, np.inf)
        self.max_occ_dist = float(max_occ_dist)
        self.dist = np.minimum(d, self.max_occ_dist)
        self.particles = np.zeros((self.n, 3))
        self.weights = np.full(self.n, 1.0 / self.n)
        self._last_odom: np.ndarray | None = None

    # ---- initialisation -----------------------------------------------------------------
    def init_pose(self, pose, cov) -> None:
        """Particles from N(pose, cov) (cov (3, 3) or the diagonal (3,))."""
        cov = np.asarray(cov, dtype=float)
        cov = np.diag(cov) if cov.ndim == 1 else cov
        p = self.rng.multivariate_normal(np.asarray(pose, dtype=float)[:3], cov, size=self.n)
        p[:, 2] = wrap(p[:, 2])
        self.particles = p
        self.weights = np.full(self.n, 1.0 / self.n)
        self._last_odom = None

    def init_global(self, occupied_threshold: int = 65) -> None:
        """Particles uniform over the map's free cells, uniform yaw."""
        free = np.argwhere((self.grid.data >= 0) & (self.grid.data < occupied_threshold))
        cells = free[self.rng.integers(0, len(free), self.n)]
        xy = self.grid.cell_to_world(cells) + self.rng.uniform(-0.5, 0.5, (self.n, 2)) * self.grid.resolution
        self.particles = np.column_stack([xy, self.rng.uniform(-np.pi, np.pi, self.n)])
        self.weights = np.full(self.n, 1.0 / self.n)
        self._last_odom = None

    # ---- motion -------------------------------------------------------------------------
    def predict(self, odom_prev, odom_now) -> None:
        x0, y0, t0 = (float(v) for v in odom_prev[:3])
        x1, y1, t1 = (float(v) for v in odom_now[:3])
        a1, a2, a3, a4 = self.alpha
        trans = float(np.hypot(x1 - x0, y1 - y0))
        rot1 = 0.0 if trans < 0.01 else float(wrap(np.arctan2(y1 - y0, x1 - x0) - t0))
        rot2 = float(wrap(t1 - t0 - rot1))
        # noise of a backwards move is measured against the reversed heading (AMCL)
        r1n = min(abs(rot1), abs(wrap(rot1 - np.pi)))
        r2n = min(abs(rot2), abs(wrap(rot2 - np.pi)))
        n = self.n
        sd_r1 = np.sqrt(a1 * r1n**2 + a2 * trans**2)
        sd_tr = np.sqrt(a3 * trans**2 + a4 * (r1n**2 + r2n**2))
        sd_r2 = np.sqrt(a1 * r2n**2 + a2 * trans**2)
        h1 = rot1 - self.rng.normal(0.0, 1.0, n) * sd_r1
        ht = trans - self.rng.normal(0.0, 1.0, n) * sd_tr
        h2 = rot2 - self.rng.normal(0.0, 1.0, n) * sd_r2
        p = self.particles
        p[:, 0] += ht * np.cos(p[:, 2] + h1)
        p[:, 1] += ht * np.sin(p[:, 2] + h1)
        p[:, 2] = wrap(p[:, 2] + h1 + h2)

    # ---- sensor -------------------------------------------------------------------------
    def beam_indices(self, n_beams: int) -> np.ndarray:
        if n_beams <= self.max_beams:
            return np.arange(n_beams)
        return np.round(np.linspace(0, n_beams - 1, self.max_beams)).astype(np.int64)

    def likelihood(self, ranges, angles, range_max: float) -> np.ndarray:
        """AMCL weight factor ``1 + sum(pz^3)`` of every particle."""
        r = np.asarray(ranges, dtype=float).ravel()
        a = np.asarray(angles, dtype=float).ravel()
        k = self.beam_indices(len(r))
        r, a = r[k], a[k]
        ok = np.isfinite(r) & (r < range_max)
        r, a = r[ok], a[ok]
        p = self.particles
        lx, ly, lt = self.laser_pose
        c, s = np.cos(p[:, 2]), np.sin(p[:, 2])
        sx, sy = p[:, 0] + c * lx - s * ly, p[:, 1] + s * lx + c * ly
        ang = p[:, 2:3] + lt + a[None, :]
        ex, ey = sx[:, None] + r * np.cos(ang), sy[:, None] + r * np.sin(ang)
        g = self.grid
        col = np.floor((ex - g.origin[0]) / g.resolution).astype(np.int64)
        row = np.floor((ey - g.origin[1]) / g.resolution).astype(np.int64)
        inb = (row >= 0) & (row < g.height) & (col >= 0) & (col < g.width)
        z = np.full(ex.shape, self.max_occ_dist)
        z[inb] = self.dist.reshape(-1)[row[inb] * self.dist.shape[1] + col[inb]]  # (flat: one index array)
        pz = self.z_hit * np.exp(-(z * z) / (2.0 * self.sigma_hit**2)) + self.z_rand / range_max
        if self.model == "product":
            ll = np.log(pz).sum(axis=1)
            return np.exp(ll - ll.max())
        return 1.0 + (pz**3).sum(axis=1)

    def update(self, ranges, angles, range_max: float) -> bool:
        """Weight the particles by a scan; resamples when needed. Returns True if resampled."""
        w = self.weights * self.likelihood(ranges, angles, range_max)
        total = w.sum()
        self.weights = w / total if total > 0 and np.isfinite(total) else np.full(self.n, 1.0 / self.n)
        if self.n_eff() < self.resample_threshold * self.n:
            self.resample()
            return True
        return False

    def n_eff(self) -> float:
        return float(1.0 / np.sum(self.weights**2))

    def resample(self) -> None:
        """Low-variance (systematic) resampling."""
        u = (self.rng.uniform(0.0, 1.0) + np.arange(self.n)) / self.n
        cdf = np.cumsum(self.weights)
        cdf[-1] = 1.0
        self.particles = self.particles[np.searchsorted(cdf, u, side="left")].copy()
        self.weights = np.full(self.n, 1.0 / self.n)

    # ---- AMCL loop ----------------------------------------------------------------------
    def step(self, odom, ranges, angles, range_max: float, force: bool = False) -> bool:
        """AMCL's cycle: predict + update only once the odometry moved enough since the last
        filter update (the first call just records the odometry, unless ``force``).
        Returns True if the filter was updated."""
        odom = np.asarray(odom, dtype=float)[:3].copy()
        if self._last_odom is None:
            self._last_odom = odom
            if not force:
                return False
        d = np.hypot(*(odom[:2] - self._last_odom[:2]))
        da = abs(float(wrap(odom[2] - self._last_odom[2])))
        if not force and d < self.update_min_d and da < self.update_min_a:
            return False
        self.predict(self._last_odom, odom)
        self.update(ranges, angles, range_max)
        self._last_odom = odom
        return True

    def estimate(self) -> PoseEstimate:
        w, p = self.weights, self.particles
        yaw = float(np.arctan2(np.sum(w * np.sin(p[:, 2])), np.sum(w * np.cos(p[:, 2]))))
        mean = np.array([np.sum(w * p[:, 0]), np.sum(w * p[:, 1]), yaw])
        dev = p - mean
        dev[:, 2] = wrap(dev[:, 2])
        cov = (dev * w[:, None]).T @ dev
        return PoseEstimate(mean, cov, self.n_eff())


def compose(a, b) -> np.ndarray:
    c, s = math.cos(a[2]), math.sin(a[2])
    return np.array([a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], wrap(a[2] + b[2])])


def relative(a, b) -> np.ndarray:
    """a^-1 * b."""
    c, s = math.cos(a[2]), math.sin(a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    return np.array([c * dx + s * dy, -s * dx + c * dy, wrap(b[2] - a[2])])
