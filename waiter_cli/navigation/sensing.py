"""The navigator's sensing, a mixin of :class:`.navigator.Navigator` (steps 1-3 of its
control cycle): wheel odometry and LiDAR scans, the localisation (particle filter, ICP
refinement near the goal), the LiDAR and depth-camera obstacle layers and the rolling local
costmap."""

from __future__ import annotations

import math
import time

import numpy as np

from .costmap import Costmap, points_in_polygon
from .grid import beam_endpoints, ray_cells
from .localisation import compose, relative, wrap
from .scanmatch import match, scan_points


class SensingMixin:
    def pose(self) -> np.ndarray:
        return compose(self.anchor[0], relative(self.anchor[1], np.asarray(self.odom.pose)))

    def _sense(self, cycle: int, goal, force_scan: bool = False) -> np.ndarray:
        p = self.p
        self._cycle = max(self._cycle, cycle)
        self.odom.update(*self.sim.robot.wheel_angles())
        every = max(1, int(round(p.controller_hz / p.lidar_hz)))
        new_scan = force_scan or cycle % every == 0
        self._new_scan = self._new_scan or new_scan
        if new_scan:
            t0 = time.perf_counter()
            self.scan = self.lidar.scan(self.sim.lidar_pose(), self.rngs["lidar"])
            self.timings["lidar_s"] += time.perf_counter() - t0
        t0 = time.perf_counter()
        odom = np.asarray(self.odom.pose)
        if new_scan and self.pf.step(odom, self.scan, self.lidar.angles, self.range_max):
            self.anchor = (self.pf.estimate().mean.copy(), odom.copy())
        est = self.pose()
        if new_scan and goal is not None and np.hypot(*(est[:2] - goal[:2])) < p.refine_radius:
            est = self._refine(est, odom)
        self.timings["localisation_s"] += time.perf_counter() - t0
        self.last_pose = est
        return est

    def _refine(self, est, odom) -> np.ndarray:
        c, s = math.cos(est[2]), math.sin(est[2])
        lx, ly, lt = self.laser
        sensor = (est[0] + c * lx - s * ly, est[1] + s * lx + c * ly, est[2] + lt)
        pts = scan_points(sensor, self.scan, self.lidar.angles, min(self.range_max, 8.0))
        # every other return: half the cost, the same pose to ~1 mm (Table 7 unchanged)
        # a direction fewer than 10 matched points face (as few as ``match`` needs at all) is
        # not corrected: measured, a scan at a table the map lacks, the cafe's far walls out of
        # range, walked the estimate 0.48 m along the room in 0.1 m steps (eigenvalue 0.7 of 258)
        res = match(pts[::2], self.ref, max_corr_dist=0.15, max_correction=(0.12, 0.08), max_iter=15,
                    min_constraint=10.0)
        if not res.ok:
            return est
        cr, sr = math.cos(res.dyaw), math.sin(res.dyaw)
        new = np.array([cr * est[0] - sr * est[1] + res.dx, sr * est[0] + cr * est[1] + res.dy,
                        wrap(est[2] + res.dyaw)])
        self.anchor = (new.copy(), odom.copy())
        return new

    def _update_costmaps(self, cycle: int, est) -> None:
        p = self.p
        t0 = time.perf_counter()
        if self.scan is not None and self._new_scan:  # each scan once, at the pose it was taken from
            self._new_scan = False
            c, s = math.cos(est[2]), math.sin(est[2])
            lx, ly, lt = self.laser
            sensor = (est[0] + c * lx - s * ly, est[1] + s * lx + c * ly, est[2] + lt)
            self._lidar_update(sensor)
        self.timings["costmap_s"] += time.perf_counter() - t0
        every = max(1, int(round(p.controller_hz / p.camera_hz))) if self.cam else 0
        if self.cam and cycle % every == 0:
            t0 = time.perf_counter()
            frame = self.cam.capture(self.sim.camera_pose(), self.rngs["camera"])
            pan, tilt = self.sim.robot.ptu_angles()
            T = self.kin.camera_pose(pan, tilt)
            pts = frame.points @ T[:3, :3].T + T[:3, 3]  # base_footprint frame
            keep = (pts[:, 2] >= p.cloud_min_z) & (pts[:, 2] <= p.cloud_max_z)
            keep &= np.hypot(pts[:, 0], pts[:, 1]) <= p.obstacle_range
            pts = pts[keep]
            pts = pts[~points_in_polygon(pts[:, :2], self.self_filter)]  # self filter (robot model)
            c, s = math.cos(est[2]), math.sin(est[2])
            wx, wy = est[0] + c * pts[:, 0] - s * pts[:, 1], est[1] + s * pts[:, 0] + c * pts[:, 1]
            if self.tracker is not None:  # points on moving people are not marked
                people = self.tracker.people(self.t)
                if len(people):
                    d = np.hypot(wx[:, None] - people[None, :, 0], wy[:, None] - people[None, :, 1])
                    far = (d > self.p.people.clear_radius).all(axis=1)
                    wx, wy = wx[far], wy[far]
            rc = self.static.world_to_cell(np.stack([wx, wy], -1))
            ok = self.static._inb(rc)
            self.cam_layer[rc[ok, 0], rc[ok, 1]] = True
            self.timings["camera_s"] += time.perf_counter() - t0

    def _lidar_update(self, sensor) -> None:
        """The LiDAR obstacle layer (ROS obstacle layer): clear the cells along every beam
        up to ``raytrace_range`` (the end cell kept), mark returns within ``obstacle_range``.
        Invalid beams (NaN: grazing incidence, or the noisy range left the sensor's range)
        say nothing about the space along them and are skipped; no-return beams (+inf)
        clear up to ``raytrace_range``."""
        p, lay = self.p, self.lidar_layer
        r = np.asarray(self.scan, dtype=float)
        a = np.asarray(self.lidar.angles)
        valid = ~np.isnan(r)
        hit = valid & (r < self.range_max)  # NaN compares False: no hit
        lengths = np.minimum(np.where(hit, r, self.range_max), p.raytrace_range)[valid]
        flat = lay.obstacles.reshape(-1)
        cells = ray_cells(lay.shape, (*lay.origin, 0.0), lay.resolution, sensor, a[valid], lengths, lay.resolution)
        flat[cells] = False
        mark = hit & (r <= p.obstacle_range)
        if self.tracker is not None:  # moving people are predicted by the local planner, not marked
            t0 = time.perf_counter()
            mark &= ~self.tracker.update(self.t, sensor, r, a, self.range_max)
            self.timings["people_s"] = self.timings.get("people_s", 0.0) + time.perf_counter() - t0
        lay.mark_points(beam_endpoints(sensor, r[mark], a[mark]))
        if self.tracker is not None:
            self._clear_people(self.tracker.clear_points())

    def _clear_people(self, points) -> None:
        """Clear the obstacle layers (LiDAR and camera) around moving people's positions."""
        if not len(points):
            return
        from .people import disc_cells

        lay = self.lidar_layer
        rr, cc = disc_cells(points, self.p.people.clear_radius, lay.origin, lay.resolution, lay.shape)
        lay.obstacles[rr, cc] = False
        self.cam_layer[rr, cc] = False

    def obstacles(self) -> np.ndarray:
        return self.lidar_layer.obstacles | self.cam_layer

    def local_costmap(self, est) -> Costmap:
        t0 = time.perf_counter()
        res = self.static.resolution
        n = int(round(self.dwa.p.local_window / res))
        ox, oy = self.static.origin  # (world_to_cell's floor, in scalars)
        row, col = math.floor((float(est[1]) - oy) / res), math.floor((float(est[0]) - ox) / res)
        H, W = self.static.shape
        r0, q0 = min(max(row - n // 2, 0), max(0, H - n)), min(max(col - n // 2, 0), max(0, W - n))
        sl = (slice(r0, r0 + n), slice(q0, q0 + n))
        obst = self.lidar_layer.obstacles[sl] | self.cam_layer[sl]
        c = self._local_cache
        if c is not None and c[0] == (r0, q0) and np.array_equal(c[1], obst):
            cm = c[2]  # same window, same obstacles: the same inflated costmap (read-only use)
        else:
            origin = (self.static.origin[0] + q0 * res, self.static.origin[1] + r0 * res)
            cm = Costmap(self.static.static[sl], res, origin, obstacles=obst,
                         inscribed_radius=self.static.inscribed_radius, inflation_radius=self.p.inflation_radius,
                         cost_scaling=self.p.cost_scaling)
            self._local_cache = ((r0, q0), obst, cm)
        self.timings["costmap_s"] += time.perf_counter() - t0
        return cm
