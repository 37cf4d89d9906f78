"""The 2-D laser scanner (Hokuyo class): one ``rayTestBatch`` per scan.

The sensor frame is the ``hokuyo_link`` frame: beams lie in its x-y plane, beam i at angle
-fov/2 + i * fov / (beams - 1) from +x (counter-clockwise, as in a ROS LaserScan). Rays run
from range_min to range_max along each beam. The robot never sees itself: its links are put
in their own collision group (``ROBOT_GROUP``) and the rays' mask leaves that group out.
Ranges where nothing was hit are ``inf``.

Noise models (``LidarSetup.noise``, :class:`waiter_cli.config.scenario.RangeNoise`):

* ``hokuyo`` (default): the thesis's Hokuyo (Table 4: 30 m, 270 deg, 0.25 deg, accuracy
  +-40 mm). Each hit gets independent Gaussian range noise (sigma 0.02 m: +-40 mm as a 95 %
  bound); a beam meeting its surface more than ``max_incidence_deg`` from the surface normal
  (a grazing hit: too little light comes back) or whose noisy range leaves
  [range_min, range_max] is invalid, NaN (ROS REP 117: NaN an erroneous measurement, +inf
  nothing within range); consumers skip NaN beams (they neither mark nor clear).
* ``gaussian``: the same Gaussian noise on every hit, clipped to [range_min, range_max].
* ``none``: exact ranges.
"""

from __future__ import annotations

import time
from itertools import chain
from operator import itemgetter

import numpy as np
import pybullet as p

from waiter_cli.config.scenario import LidarSetup

ROBOT_GROUP = 0x4  # Bullet's DefaultFilter is 1 (dynamic bodies), StaticFilter 2 (mass-0 bodies)
RAY_MASK = 0x7FFF & ~ROBOT_GROUP
_BODY, _LINK, _FRACTION, _NORMAL = itemgetter(0), itemgetter(1), itemgetter(2), itemgetter(4)


def mark_robot(client: int, body_id: int) -> None:
    """Put every link of ``body_id`` in ``ROBOT_GROUP``. Collisions with the world stay as
    they were: other bodies' default masks (AllFilter, or AllFilter^StaticFilter) include it."""
    for link in range(-1, p.getNumJoints(body_id, physicsClientId=client)):
        p.setCollisionFilterGroupMask(body_id, link, ROBOT_GROUP, -1, physicsClientId=client)


class Lidar:
    def __init__(self, client: int, setup: LidarSetup, robot_id: int | None = None, num_threads: int = 1):
        self.client = client
        self.setup = setup
        self.robot_id = robot_id
        self.num_threads = num_threads
        fov = np.deg2rad(setup.fov_deg)
        self.angles = np.linspace(-fov / 2.0, fov / 2.0, setup.beams)
        self._dirs = np.stack([np.cos(self.angles), np.sin(self.angles), np.zeros_like(self.angles)], axis=1)
        self.last_scan_s = 0.0
        if robot_id is not None:
            mark_robot(client, robot_id)

    def _cast(self, T_world_sensor: np.ndarray):
        """Exact ranges (inf where no hit), hit bodies, links, and the cosine of each hit's
        incidence angle (between the beam and the surface normal; 1 where nothing was hit)."""
        T = np.asarray(T_world_sensor, dtype=float)
        dirs_w = self._dirs @ T[:3, :3].T
        origin = T[:3, 3]
        rmin, rmax = self.setup.range_min, self.setup.range_max
        starts = origin + rmin * dirs_w
        ends = origin + rmax * dirs_w
        hits = p.rayTestBatch(starts.tolist(), ends.tolist(), numThreads=self.num_threads,
                              collisionFilterMask=RAY_MASK, physicsClientId=self.client)
        n = len(hits)  # each hit: (body, link, fraction, position, normal); read by C-level maps
        body = np.fromiter(map(_BODY, hits), np.int64, n)
        link = np.fromiter(map(_LINK, hits), np.int64, n)
        frac = np.fromiter(map(_FRACTION, hits), np.float64, n)
        normal = np.fromiter(chain.from_iterable(map(_NORMAL, hits)), np.float64, 3 * n).reshape(n, 3)
        ranges = np.where(body >= 0, rmin + frac * (rmax - rmin), np.inf)
        if self.robot_id is not None and np.any(body == self.robot_id):
            raise RuntimeError("lidar: a ray hit the robot itself (collision groups were changed?)")
        cos_inc = np.where(body >= 0, np.abs(np.einsum("ij,ij->i", normal, dirs_w)), 1.0)
        return ranges, body, link, cos_inc

    def cast(self, T_world_sensor: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exact ranges (inf where no hit), hit body ids (-1 none) and hit links per beam."""
        ranges, body, link, _ = self._cast(T_world_sensor)
        return ranges, body, link

    def scan(self, T_world_sensor: np.ndarray, rng: np.random.Generator | None = None) -> np.ndarray:
        """One scan: ranges (beams,) with the scenario's noise model (``rng`` needed unless it is
        ``none``); inf where nothing is within range_max, NaN for invalid beams (``hokuyo``)."""
        t0 = time.perf_counter()
        ranges, _, _, cos_inc = self._cast(T_world_sensor)
        noise, rmin, rmax = self.setup.noise, self.setup.range_min, self.setup.range_max
        if noise.model != "none" and noise.sigma > 0:
            if rng is None:
                raise ValueError("Lidar.scan: an rng is needed for a noisy scanner")
            e = rng.standard_normal(ranges.shape) * noise.sigma
            hit = np.isfinite(ranges)
            if noise.model == "hokuyo":
                noisy = ranges + e
                bad = hit & ((noisy < rmin) | (noisy >= rmax))
                ranges = np.where(bad, np.nan, np.where(hit, noisy, ranges))
            else:
                ranges = np.where(hit, np.clip(ranges + e, rmin, rmax), ranges)
        if noise.model == "hokuyo":
            grazing = np.isfinite(ranges) & (cos_inc < np.cos(np.deg2rad(noise.max_incidence_deg)))
            ranges = np.where(grazing, np.nan, ranges)
        self.last_scan_s = time.perf_counter() - t0
        return ranges

    def scan_points(self, ranges: np.ndarray) -> np.ndarray:
        """(M, 2) points in the sensor frame of the finite ranges."""
        r = np.asarray(ranges, dtype=float)
        ok = np.isfinite(r)
        return np.stack([r[ok] * np.cos(self.angles[ok]), r[ok] * np.sin(self.angles[ok])], axis=1)


def scan_points(ranges: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """(M, 2) sensor-frame points of the finite ``ranges`` at beam ``angles``."""
    r = np.asarray(ranges, dtype=float)
    ok = np.isfinite(r)
    return np.stack([r[ok] * np.cos(angles[ok]), r[ok] * np.sin(angles[ok])], axis=1)
