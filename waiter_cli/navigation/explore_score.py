"""Scoring an explored map against the world file (after exploring; ground truth only here).

* **Registration** map -> world: ``from_start`` is the robot's true base pose when the first
  scan was taken (the map frame is that pose by construction); ``best`` is the rigid
  transform that best aligns the map's surface cells with the truth grid's (point-to-line ICP
  of :mod:`.scanmatch`, started at ``from_start``, then refined once with tighter gates). Their
  difference is the map's own frame error (drift folded into the map).
* **F1** of occupied cells (1-cell tolerance, :func:`.grid.occupied_f1`) with the map placed
  by ``best`` and by ``from_start``, against the truth's *surfaces*: its occupied cells next
  to the free space connected to the start (no sensor sees the inside of a sofa or the far
  side of an outer wall). ``f1_all_cells``: against every truth occupied cell (the old
  figure); ``f1_visible``: recall only over the surfaces a robot could see from where it
  fits (below); ``f1_occupied_precision``: recall over the surfaces, precision against every
  truth occupied cell (a map cell inside a wall or sofa is not a false obstacle: in a map frame
  at 45 deg to the walls the noise tail behind a surface lands 2 cells deep, which the strict
  precision counts wrong).
* **Reachable free space**: the truth grid's cells the robot centre can reach (clearance
  ``reach_clearance`` from every truth obstacle, connected to the start) are sampled every
  ``sample_m``; rays cast in the truth grid all round from those samples (LiDAR range) mark
  the free cells they cross (*reachable free space*) and the occupied cells they end on
  (*visible surfaces*). ``coverage`` = the share of reachable free cells the map knows (free
  or occupied there, looked up through the inverse registration).
* **Trajectory error**: the estimate (map frame) placed in the world by each registration
  against the simulator's base pose at every scan.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy import ndimage

from .grid import OccupancyGrid, cast_rays, occupied_f1, ray_cells
from .localisation import compose, relative
from .scanmatch import ScanReference, correct_pose, match, surface_points


@dataclass
class Registration:
    x: float
    y: float
    yaw: float

    @property
    def pose(self) -> np.ndarray:
        return np.array([self.x, self.y, self.yaw])

    def apply(self, pts) -> np.ndarray:
        pts = np.asarray(pts, float).reshape(-1, 2)
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.stack([self.x + c * pts[:, 0] - s * pts[:, 1], self.y + s * pts[:, 0] + c * pts[:, 1]], -1)

    def place(self, grid: OccupancyGrid) -> OccupancyGrid:
        """The grid with its origin moved into the world (origin yaw = the registration's)."""
        return OccupancyGrid(grid.data, grid.resolution, tuple(compose(self.pose, grid.origin)))


def register(map_points, truth_points, start_pose) -> tuple[Registration, object]:
    """The best rigid map -> world transform: point-to-line ICP of the map's points (the scan
    points' voxel means, map frame) against points on the true obstacle outlines, started at
    ``start_pose``; (registration, last match)."""
    src = np.asarray(map_points, float).reshape(-1, 2)
    ref = ScanReference(truth_points)
    pose = np.asarray(start_pose, float)
    res = None
    for corr, gate in ((0.5, 0.2), (0.2, 0.1), (0.1, 0.05)):
        r = match(Registration(*pose).apply(src), ref, max_iter=60, max_corr_dist=corr, min_corr_dist=gate,
                  min_inlier_fraction=0.3, max_rmse=0.1, max_correction=(1.0, 0.5))
        if r.ok:
            pose, res = correct_pose(pose, r), r
    return Registration(*(float(v) for v in pose)), res


def reachable_space(truth: OccupancyGrid, start_xy, reach_clearance: float = 0.5, sample_m: float = 0.5,
                    range_max: float = 30.0, beams: int = 720, sensor_offset: float = 0.1,
                    edge_step: int = 4, body: OccupancyGrid | None = None,
                    play: float = 0.0,
                    narrow_clearance: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(reachable free cells, visible occupied cells, the robot-centre region) of the truth grid.

    The region: cells at least ``reach_clearance`` (the explorer's planning clearance, where its
    view points lie) from every obstacle the robot's body would meet (``body``: the truth cut at
    every height up to the robot's, table tops included; default ``truth``), connected to the
    start through cells at least ``narrow_clearance`` (the explorer's narrow passages; default
    ``reach_clearance``) from them; with ``play`` > 0 only the cells on a disk of radius ``play``
    inside the clearance (:func:`.explore.drivable`; the explorer's old rule, now 0: it drives
    narrow passages with its slow follower, :mod:`.narrow`). The LiDAR can be anywhere within
    ``sensor_offset`` (its mount ahead of the base centre, any heading) of the region; rays
    are cast all round from a lattice every ``sample_m`` over those sensor positions and from
    every ``edge_step``-th cell of their rim (where the robot gets closest to things, and
    sees into pockets and round corners)."""
    from .explore import drivable

    occ = truth.data >= 65
    solid = occ if body is None else occ | (body.data >= 65)
    dist = ndimage.distance_transform_edt(~solid) * truth.resolution
    clear = drivable(dist >= reach_clearance, play, truth.resolution)
    links = clear | (dist >= (reach_clearance if narrow_clearance is None else min(narrow_clearance,
                                                                                  reach_clearance)))
    labels, n = ndimage.label(links)
    region = np.zeros_like(occ)
    if n and clear.any():
        cells = np.argwhere(clear)
        s = truth.world_to_cell(np.asarray(start_xy, float)[:2])
        k = labels[tuple(cells[np.argmin(np.hypot(*(cells - s).T))])]
        region = (labels == k) & clear
    sensor = region
    if sensor_offset > 0 and region.any():
        sensor = (ndimage.distance_transform_edt(~region) * truth.resolution <= sensor_offset) & ~occ
    step = max(1, int(round(sample_m / truth.resolution)))
    pts = np.argwhere(sensor)
    pts = pts[(pts[:, 0] % step == 0) & (pts[:, 1] % step == 0)]
    rim = np.argwhere(sensor & ~ndimage.binary_erosion(sensor))[::max(1, edge_step)]
    pts = np.concatenate([pts, rim])
    angles = np.linspace(-math.pi, math.pi, beams, endpoint=False)
    seen = np.zeros(occ.size, dtype=bool)
    surf = np.zeros(occ.shape, dtype=bool)
    H, W = occ.shape
    for xy in truth.cell_to_world(pts):
        pose = (float(xy[0]), float(xy[1]), 0.0)
        r = cast_rays(truth, pose, angles, range_max, occupied_threshold=65, step=0.5 * truth.resolution)
        seen[ray_cells(occ.shape, truth.origin, truth.resolution, pose, angles, r, truth.resolution)] = True
        hit = r < range_max
        end = truth.world_to_cell(np.stack([xy[0] + (r[hit] + 0.25 * truth.resolution) * np.cos(angles[hit]),
                                            xy[1] + (r[hit] + 0.25 * truth.resolution) * np.sin(angles[hit])], -1))
        ok = (end[:, 0] >= 0) & (end[:, 0] < H) & (end[:, 1] >= 0) & (end[:, 1] < W)
        surf[end[ok, 0], end[ok, 1]] = True
    free = seen.reshape(occ.shape) & ~occ
    return free, surf & occ, region


def free_component(truth: OccupancyGrid, start_xy) -> np.ndarray:
    """The truth grid's free cells 4-connected to the start (the room the robot is in, through
    every opening however narrow; not the outside of the walls)."""
    labels, _ = ndimage.label(truth.data < 65)
    rc = truth.world_to_cell(np.asarray(start_xy, float)[:2])
    return labels == labels[rc[0], rc[1]]


def coverage(grid: OccupancyGrid, reg: Registration, truth: OccupancyGrid, free_mask: np.ndarray) -> float:
    """Share of ``free_mask`` truth cells whose centre falls on a known cell of the map."""
    cells = np.argwhere(free_mask)
    if not len(cells):
        return 0.0
    w = truth.cell_to_world(cells)
    inv = np.array(relative(reg.pose, np.zeros(3)))  # world -> map
    c, s = math.cos(inv[2]), math.sin(inv[2])
    m = np.stack([inv[0] + c * w[:, 0] - s * w[:, 1], inv[1] + s * w[:, 0] + c * w[:, 1]], -1)
    rc = grid.world_to_cell(m)
    ok = grid.in_bounds(rc)
    known = np.zeros(len(cells), dtype=bool)
    known[ok] = grid.data[rc[ok, 0], rc[ok, 1]] >= 0
    return float(known.mean())


def _f1(p: float, r: float) -> float:
    return 2 * p * r / (p + r) if p + r > 0 else 0.0


def trajectory_error(est: np.ndarray, truth: np.ndarray, reg: Registration) -> dict:
    if not len(est):
        return {}
    xy = reg.apply(est[:, :2])
    e = np.hypot(*(xy - truth[:, :2]).T)
    yaw = (est[:, 2] + reg.yaw - truth[:, 2] + math.pi) % (2 * math.pi) - math.pi
    return {"final_mm": round(1000 * float(e[-1]), 1), "rms_mm": round(1000 * float(np.sqrt(np.mean(e**2))), 1),
            "max_mm": round(1000 * float(e.max()), 1), "final_yaw_deg": round(math.degrees(float(yaw[-1])), 3)}


def score(result, truth: OccupancyGrid, reach_clearance: float = 0.5, range_max: float = 30.0,
          truth_points=None, body: OccupancyGrid | None = None, play: float = 0.0,
          narrow_clearance: float | None = None) -> dict:
    """Every score of an :class:`.explore.ExploreResult` against ``truth`` (world frame);
    ``truth_points``: points on the true outlines (default: the truth grid's surface cells);
    ``narrow_clearance`` (default: the explorer's ``narrow_inscribed``): see :func:`reachable_space`."""
    if narrow_clearance is None:
        from .explore import ExploreParams

        narrow_clearance = ExploreParams.model_fields["narrow_inscribed"].default
    start = result.trajectory_truth[0]
    src = result.points if result.points is not None and len(result.points) >= 10 else surface_points(result.grid)
    best, m = register(src, surface_points(truth) if truth_points is None else truth_points, start)
    at_start = Registration(*(float(v) for v in start))
    diff = relative(at_start.pose, best.pose)
    free, surf, _ = reachable_space(truth, start[:2], reach_clearance, range_max=range_max, body=body, play=play,
                                    narrow_clearance=narrow_clearance)
    occ = truth.data >= 65
    ring = np.ones((3, 3), bool)
    surfaces = OccupancyGrid(np.where(occ & ndimage.binary_dilation(free_component(truth, start[:2]), ring), 100, 0),
                             truth.resolution, truth.origin)
    visible = OccupancyGrid(np.where(occ & ndimage.binary_dilation(surf, ring), 100, 0), truth.resolution, truth.origin)
    f1 = {}
    for name, reg in (("best", best), ("from_start", at_start)):
        placed = reg.place(result.grid)
        f, fa, fv = (occupied_f1(placed, t) for t in (surfaces, truth, visible))
        f1[name] = {**{k: round(v, 4) if isinstance(v, float) else v for k, v in asdict(f).items()},
                    "f1_all_cells": round(fa.f1, 4), "recall_all_cells": round(fa.recall, 4),
                    "f1_visible": round(fv.f1, 4), "recall_visible": round(fv.recall, 4),
                    "precision_all_cells": round(fa.precision, 4),
                    "f1_occupied_precision": round(_f1(fa.precision, f.recall), 4)}
    odo = trajectory_error(result.odometry_only, result.trajectory_truth, at_start)
    return {
        "registration": {
            "best": asdict(best) | {"icp_rmse_m": None if m is None else round(m.rmse, 4)},
            "from_start": asdict(at_start),
            "difference": {"dx_m": float(diff[0]), "dy_m": float(diff[1]), "dyaw_rad": float(diff[2]),
                           "translation_mm": round(1000 * float(np.hypot(diff[0], diff[1])), 2),
                           "yaw_deg": round(math.degrees(float(diff[2])), 4)}},
        "f1": f1,
        "coverage": {"reachable_free": round(coverage(result.grid, best, truth, free), 4),
                     "reachable_free_m2": round(float(free.sum()) * truth.resolution**2, 2),
                     "reach_clearance_m": reach_clearance, "narrow_clearance_m": narrow_clearance,
                     "play_m": play},
        "trajectory_error": {"best": trajectory_error(result.trajectory_est, result.trajectory_truth, best),
                             "from_start": trajectory_error(result.trajectory_est, result.trajectory_truth, at_start),
                             "odometry_only": odo},
    }
