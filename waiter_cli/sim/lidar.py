"""The 2-D laser scanner (Hokuyo class): one ``rayTestBatch`` per scan.

The sensor frame is the ``hokuyo_link`` frame: beams lie in its x-y plane, beam i at angle
-fov/2 + i * fov / (beams - 1) from +x (counter-clockwise, as in a ROS LaserScan). Rays run
from range_min to range_max along each beam. The robot never sees itself: its links are put
in their own collision group (``ROBOT_GROUP``) and the rays' mask leaves that group out.
Ranges where nothing was hit are ``inf``; hits are clipped to [range_min, range_max].
"""

from __future__ import annotations

import time

import numpy as np
import pybullet as p

from waiter_cli.config.scenario import LidarSetup

ROBOT_GROUP = 0x4  # Bullet's DefaultFilter is 1 (dynamic bodies), StaticFilter 2 (mass-0 bodies)
RAY_MASK = 0x7FFF & ~ROBOT_GROUP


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

    def cast(self, T_world_sensor: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exact ranges (inf where no hit), hit body ids (-1 none) and hit links per beam."""
        T = np.asarray(T_world_sensor, dtype=float)
        dirs_w = self._dirs @ T[:3, :3].T
        origin = T[:3, 3]
        rmin, rmax = self.setup.range_min, self.setup.range_max
        starts = origin + rmin * dirs_w
        ends = origin + rmax * dirs_w
        hits = p.rayTestBatch(starts.tolist(), ends.tolist(), numThreads=self.num_threads,
                              collisionFilterMask=RAY_MASK, physicsClientId=self.client)
        n = len(hits)  # each hit: (body, link, fraction, position, normal)
        body = np.fromiter((h[0] for h in hits), np.int64, n)
        link = np.fromiter((h[1] for h in hits), np.int64, n)
        frac = np.fromiter((h[2] for h in hits), np.float64, n)
        ranges = np.where(body >= 0, rmin + frac * (rmax - rmin), np.inf)
        if self.robot_id is not None and np.any(body == self.robot_id):
            raise RuntimeError("lidar: a ray hit the robot itself (collision groups were changed?)")
        return ranges, body, link

    def scan(self, T_world_sensor: np.ndarray, rng: np.random.Generator | None = None) -> np.ndarray:
        """One scan: ranges (beams,) with the scenario's Gaussian noise (``rng`` needed unless
        the noise model is ``none``); inf where nothing is within range_max."""
        t0 = time.perf_counter()
        ranges, _, _ = self.cast(T_world_sensor)
        noise = self.setup.noise
        if noise.model != "none" and noise.sigma > 0:
            if rng is None:
                raise ValueError("Lidar.scan: an rng is needed for a noisy scanner")
            e = rng.standard_normal(ranges.shape) * noise.sigma
            hit = np.isfinite(ranges)
            ranges = np.where(hit, np.clip(ranges + e, self.setup.range_min, self.setup.range_max), ranges)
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
