"""Frontier exploration on the robot's own sensors: the map in the frame of the start pose.

``explore_drive.explore(sim, params, rngs)`` knows nothing of the world file: it reads the LiDAR, the wheel
odometry and the contacts (reported, never used to steer), and builds a 0.05 m log-odds grid
that grows as the scans reach beyond it. The map frame is where the robot stood when it
started (the initial estimate is the origin); the pose is odometry corrected by point-to-line
ICP of each scan against the map so far (``reference_every_s``), as in the old coverage mapper.

The loop (Yamauchi 1997 frontier exploration, with the gain/cost utility of Gonzalez-Banos
and Latombe 2002, see :mod:`.frontiers`):

1. one turn in place (a first look round);
2. costmap of the map so far: occupied cells lethal, *small* occupied blobs (at most
   ``column_max_m`` across: a table column cut by the LiDAR plane at 0.30 m, whose top the
   LiDAR cannot see) grown so that the robot centre keeps ``column_keepout`` from them; inscribed radius ``inscribed``, unknown
   cells not traversable. If the robot stands inside that keep-out (a start next to a table),
   it first drives out on a costmap with the footprint's own inscribed radius;
3. frontiers, their view points and utilities; none reachable -> done;
4. A* (the global planner) to the best view point, DWA to follow it (replanned every
   ``replan_s``, the frontiers re-checked every ``reselect_s``: a frontier that vanished on
   the way is dropped and the next chosen), then a turn to face the frontier. Passages only a
   few cm wider than the robot (``TIGHT`` cells: inside the keep-out but ``narrow_inscribed``
   from every surface; planned through only when there is no other way) and bottlenecks are
   driven by the slow footprint-checked path follower of :mod:`.narrow` instead of DWA;
5. a view point that cannot be reached (no path, blocked, ``goal_timeout_s``) or whose
   frontier is still there after arriving is banned; its frontier is then unreachable.

It ends when no reachable frontier is left or the simulated-time ``budget_s`` is spent;
``ExploreResult.stop_reason`` says which. Ground truth (the simulator's base pose) is
logged for scoring only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from pydantic import Field
from scipy import ndimage

from waiter_cli.config.base import Strict

from .costmap import INSCRIBED, Costmap
from .frontiers import frontier_mask
from .grid import LogOddsMap, OccupancyGrid

TIGHT = 252  # cost of the cells only a narrow passage's clearance allows (inflation never gives 252)


class ExploreParams(Strict):
    resolution: float = Field(0.05, gt=0)
    max_vel_x: float = Field(0.5, gt=0)
    max_rot: float = Field(1.0, gt=0)
    acc_x: float = Field(1.5, gt=0, description="as the navigator's: from rest one period allows DWA's min_rot")
    acc_theta: float = Field(3.0, gt=0)
    controller_hz: float = Field(10.0, gt=0)
    scan_hz: float = Field(5.0, gt=0)
    inscribed: float = Field(0.5, gt=0, description="robot centre to any obstacle seen (m): the footprint's "
                             "circumscribed radius 0.46 + 0.04")
    column_keepout: float = Field(0.95, ge=0, description="robot centre to a column (m): a table top up to 0.46 m in "
                                  "radius over it + the footprint's 0.46 + 0.03")
    column_max_m: float = Field(0.25, gt=0, description="occupied blobs at most this across count as columns")
    inflation: float = Field(1.1, ge=0, description="path costs decay up to this distance (m)")
    play: float = Field(0.0, ge=0, description="lateral play (m) a passage must leave the centre on either "
                        "side to be planned through (drivable); 0: none, narrow passages are driven by narrow.py")
    narrow_inscribed: float = Field(0.475, gt=0, description="robot centre to anything seen (and, + "
                                    "table_top_radius, to a column centre) in a narrow passage: the footprint's "
                                    "circumscribed 0.462 + 0.013; cells between this and inscribed cost TIGHT")
    narrow_margin: float = Field(0.1, gt=0, description="passable cells no disk of this radius inside the "
                                 "passable set covers are narrow: driven by the narrow-passage follower, not DWA")
    narrow_ahead_m: float = Field(0.8, gt=0, description="the follower takes over this far before a narrow cell")
    narrow_v: float = Field(0.15, gt=0)
    narrow_lookahead_m: float = Field(0.25, gt=0)
    narrow_align_rad: float = Field(0.25, gt=0, description="turn in place first when the lookahead point is "
                                    "further off the heading")
    narrow_pad: float = Field(0.01, ge=0, description="the footprint keeps this from occupied cell centres and "
                              "table tops along every narrow-passage command")
    narrow_horizon_s: float = Field(0.6, gt=0)
    narrow_stall_s: float = Field(4.0, gt=0, description="DWA commanding no forward speed this long (not at "
                                  "the goal): the follower drives (up to 0.5 m or twice this long)")
    table_top_radius: float = Field(0.46, gt=0, description="the top assumed over a column (column_keepout = "
                                    "this + the footprint's 0.46 + 0.03)")
    lam: float = Field(0.2, ge=0, description="utility A exp(-lam L): 1/m")
    view_radius: float = Field(1.5, gt=0)
    gain_radius: float = Field(1.0, gt=0)
    min_frontier_cells: int = Field(4, ge=1)
    min_progress_m2: float = Field(0.05, ge=0, description="a view point whose frontier stays open is banned unless "
                                   "arriving there revealed this much (or a quarter of what it was chosen to see)")
    goal_tolerance: float = Field(0.25, gt=0)
    goal_timeout_s: float = Field(60.0, gt=0)
    no_progress_s: float = Field(15.0, gt=0, description="a drive that gets no 0.1 m closer to its goal in "
                                 "this long has failed")
    replan_s: float = Field(1.0, gt=0)
    reselect_s: float = Field(3.0, gt=0)
    blocked_s: float = Field(3.0, gt=0)
    reference_every_s: float = Field(1.0, gt=0)
    budget_s: float = Field(900.0, gt=0, description="simulated time budget of the whole exploration")
    max_free_range: float = Field(12.0, gt=0, description="no-return beams clear free space up to this (m)")
    initial_size_m: float = Field(10.0, gt=0)
    grow_margin_m: float = Field(2.0, ge=0)
    grow_step_m: float = Field(4.0, gt=0)


@dataclass
class ExploreResult:
    grid: OccupancyGrid  # map frame (the start pose)
    trajectory_est: np.ndarray  # (N, 3) map frame
    trajectory_truth: np.ndarray  # (N, 3) world frame (scoring only)
    odometry_only: np.ndarray  # (N, 3) map frame
    points: np.ndarray = None  # (M, 2) the scan points' voxel means (map frame): the ICP reference
    goals: list = field(default_factory=list)  # view points driven to (map frame)
    unreachable: list = field(default_factory=list)  # frontier summaries, map frame
    reachable_left: list = field(default_factory=list)  # frontiers still reachable at the end
    stop_reason: str = ""
    sim_s: float = 0.0
    collisions: int = 0
    collided_with: list = field(default_factory=list)
    events: list = field(default_factory=list)
    timings: dict = field(default_factory=dict)

    @property
    def explored_m2(self) -> float:
        return float((self.grid.data >= 0).sum()) * self.grid.resolution**2


class GrowingMap:
    """A LogOddsMap whose array grows (in ``step`` chunks, keeping its cell alignment) when a
    scan reaches within ``margin`` of its edge. The first cell centre is the map origin."""

    def __init__(self, resolution: float, size_m: float, margin: float, step: float):
        n = int(math.ceil(size_m / resolution / 2))
        self.res, self.margin, self.step = resolution, margin, step
        self.lmap = LogOddsMap((2 * n + 1, 2 * n + 1), resolution, (-(n + 0.5) * resolution, -(n + 0.5) * resolution))

    def ensure(self, xmin: float, ymin: float, xmax: float, ymax: float) -> None:
        lm, res = self.lmap, self.res
        ox, oy = lm.origin[0], lm.origin[1]
        H, W = lm.shape
        k = int(math.ceil(self.step / res))

        def cells(extent):
            return 0 if extent <= 0 else max(k, int(math.ceil(extent / res)))

        left = cells(ox - (xmin - self.margin))
        bottom = cells(oy - (ymin - self.margin))
        right = cells(xmax + self.margin - (ox + W * res))
        top = cells(ymax + self.margin - (oy + H * res))
        if left or bottom or right or top:
            lm.logodds = np.pad(lm.logodds, ((bottom, top), (left, right)))
            lm.shape = lm.logodds.shape
            lm.origin = (ox - left * res, oy - bottom * res, 0.0)

    def clear_footprint(self, pose, polygon) -> None:
        """The cells under the robot are free (it stands there): the LiDAR, ahead of the base
        centre, never sees the floor right behind it."""
        from .costmap import points_in_polygon, transform_points

        lm = self.lmap
        poly = transform_points(np.asarray(polygon, float), pose)
        lo, hi = lm_cells(lm, poly.min(axis=0)), lm_cells(lm, poly.max(axis=0))
        rr, cc = np.mgrid[max(0, lo[0]):min(lm.shape[0], hi[0] + 1), max(0, lo[1]):min(lm.shape[1], hi[1] + 1)]
        rc = np.stack([rr.ravel(), cc.ravel()], -1)
        centres = (rc[:, ::-1] + 0.5) * lm.resolution + np.asarray(lm.origin[:2])
        rc = rc[points_in_polygon(centres, poly)]
        lm.logodds[rc[:, 0], rc[:, 1]] = np.minimum(lm.logodds[rc[:, 0], rc[:, 1]], lm.l_min)

    def integrate(self, sensor, ranges, angles, range_max, range_min, max_free_range) -> None:
        r = np.asarray(ranges, float)
        ok = ~np.isnan(r) & (r >= range_min)
        reach = np.where(np.isfinite(r) & (r < range_max), r, min(range_max, max_free_range))[ok]
        a = sensor[2] + np.asarray(angles)[ok]
        xs, ys = sensor[0] + reach * np.cos(a), sensor[1] + reach * np.sin(a)
        if len(xs):
            self.ensure(min(xs.min(), sensor[0]), min(ys.min(), sensor[1]), max(xs.max(), sensor[0]),
                        max(ys.max(), sensor[1]))
        self.lmap.integrate_scan(sensor, r, angles, range_max, range_min=range_min, max_free_range=max_free_range)


def lm_cells(lm: LogOddsMap, xy) -> np.ndarray:
    from .grid import world_to_cell

    return world_to_cell(np.asarray(xy, float), lm.origin, lm.resolution)


def costmaps(grid: OccupancyGrid, p: ExploreParams, points=None) -> tuple[Costmap, Costmap]:
    """(planning costmap, escape costmap). Planning: small blobs grown to ``column_keepout``,
    inscribed ``inscribed``, unknown not traversable; cells that only the narrow passages'
    clearance allows cost ``TIGHT``. Escape: the occupied cells as they are, the footprint's own
    inscribed radius (to drive out of a start inside the keep-out). ``points``: the scan points'
    :class:`.scanmatch.PointMap` (column centres, see :func:`columns`)."""
    occ, small, centres, extra = columns(grid, p, points)
    lethal = occ.copy()
    margin = p.column_keepout - p.inscribed
    if len(centres) and margin > 0:
        lethal |= column_disks(occ.shape, centres, extra + margin / grid.resolution)
    unknown = grid.data < 0
    main = Costmap(lethal, grid.resolution, grid.origin[:2], unknown=unknown & ~lethal, inscribed_radius=p.inscribed,
                   inflation_radius=max(p.inflation, p.inscribed), cost_scaling=3.0)
    if p.narrow_inscribed < p.inscribed:  # narrow passages: passable at the highest cost (see narrow.py)
        from scipy.spatial import cKDTree

        cand = np.argwhere((main.costs == INSCRIBED) & ~lethal & ~unknown)
        hits = surface_hits(grid, occ & ~small, points)
        if len(cand) and len(hits):
            xy = grid.cell_to_world(cand)
            ok = cKDTree(hits).query(xy, distance_upper_bound=p.narrow_inscribed + 0.01)[0] > p.narrow_inscribed
            for c, e in zip(grid.cell_to_world(centres) if len(centres) else (), extra):
                ok &= np.hypot(*(xy - c).T) > p.table_top_radius + e * grid.resolution + p.narrow_inscribed
            main.costs[cand[ok, 0], cand[ok, 1]] = TIGHT
    if p.play > 0:  # passages where the centre would have less than ``play`` either side are closed
        ok = main.distance > p.inscribed
        main.costs[ok & ~drivable(ok, p.play, grid.resolution)] = INSCRIBED
    escape = Costmap(occ, grid.resolution, grid.origin[:2], unknown=unknown & ~occ,
                     inscribed_radius=0.22, inflation_radius=0.9, cost_scaling=5.0)
    return main, escape


def columns(grid: OccupancyGrid, p: ExploreParams, points=None):
    """(occupied cells, those in small blobs, blob centres (K, 2) in fractional [row, col],
    extra radius (K,) in cells). Small blobs: 8-connected occupied blobs at most
    ``column_max_m`` across (table columns). Centre: the mean of every scan hit (``points``, a
    PointMap) in the blob's cells and their neighbours, else the mean cell: a 4 cm column fills
    1 to 4 noisy cells, and a keep-out measured from each of them closed the flat's 5 cm band.
    Blobs wider than 3 cells keep their extent beyond 1.5 cells as extra radius."""
    occ = grid.data >= 65
    labels, _ = ndimage.label(occ, ndimage.generate_binary_structure(2, 2))
    small = np.zeros_like(occ)
    lim = int(round(p.column_max_m / grid.resolution))
    ks, centres, extra = [], [], []
    for k, sl in enumerate(ndimage.find_objects(labels), start=1):
        if sl[0].stop - sl[0].start <= lim and sl[1].stop - sl[1].start <= lim:
            mine = labels[sl] == k
            small[sl] |= mine
            cells = np.argwhere(mine) + (sl[0].start, sl[1].start)
            c = cells.mean(axis=0)
            ks.append(k)
            centres.append(c)
            extra.append(max(0.0, float(np.hypot(*(cells - c).T).max()) - 1.5))
    if points is not None and ks and len(points.counts):
        near = ndimage.grey_dilation(np.where(small, labels, 0), size=(3, 3))
        mean = points.sums / points.counts[:, None]
        rc = grid.world_to_cell(mean)
        ok = grid.in_bounds(rc)
        lab = np.zeros(len(rc), dtype=np.int64)
        lab[ok] = near[rc[ok, 0], rc[ok, 1]]
        for j, k in enumerate(ks):
            m = lab == k
            n = points.counts[m].sum()
            if n >= 5:
                xy = points.sums[m].sum(axis=0) / n
                centres[j] = (xy[::-1] - np.asarray(grid.origin[1::-1])) / grid.resolution - 0.5
    return occ, small, np.asarray(centres, float).reshape(-1, 2), np.asarray(extra, float)


def surface_hits(grid: OccupancyGrid, mask: np.ndarray, points=None, radius: float = 0.06) -> np.ndarray:
    """(M, 2) points on the surfaces of the ``mask`` cells, else their cell centres (a cell
    centre is up to 3.5 cm off the surface in a grid at 45 deg to a wall). From ``points`` (a
    PointMap): every voxel mean (>= 2 hits) on a ``mask`` cell, replaced by the mean of all the
    hits within ``radius`` of it: the voxels in front of a surface that caught only the range
    noise's tail (30-60 hits next to 1600, 5 cm in front of the flat's sofa) are pulled back
    onto the surface instead of standing 5 cm in front of it."""
    if points is None or not len(points.counts):
        return grid.cell_to_world(np.argwhere(mask)).reshape(-1, 2)
    from scipy.spatial import cKDTree

    keep = points.counts >= 2
    sums, counts = points.sums[keep], points.counts[keep].astype(float)
    mean = sums / counts[:, None]
    rc = grid.world_to_cell(mean)
    ok = grid.in_bounds(rc)
    ok[ok] = mask[rc[ok, 0], rc[ok, 1]]
    if not ok.any():
        return np.zeros((0, 2))
    pairs = cKDTree(mean[ok]).sparse_distance_matrix(cKDTree(mean), radius, output_type="coo_matrix")
    rows = np.concatenate([pairs.row, np.arange(int(ok.sum()))])
    cols = np.concatenate([pairs.col, np.flatnonzero(ok)])  # each voxel itself (distance 0 is dropped)
    uniq = np.unique(rows * len(mean) + cols)
    rows, cols = uniq // len(mean), uniq % len(mean)
    n = np.bincount(rows, weights=counts[cols], minlength=int(ok.sum()))
    sx = np.bincount(rows, weights=sums[cols, 0], minlength=len(n))
    sy = np.bincount(rows, weights=sums[cols, 1], minlength=len(n))
    return np.stack([sx / n, sy / n], -1)


def column_disks(shape, centres: np.ndarray, radius_cells: np.ndarray) -> np.ndarray:
    """Cells whose centre lies within ``radius_cells[k]`` of ``centres[k]`` (fractional [row, col])."""
    out = np.zeros(shape, dtype=bool)
    H, W = shape
    for c, rad in zip(centres, np.broadcast_to(radius_cells, len(centres))):
        n = int(math.ceil(rad)) + 1
        r0, r1 = max(0, int(c[0]) - n), min(H, int(c[0]) + n + 2)
        c0, c1 = max(0, int(c[1]) - n), min(W, int(c[1]) + n + 2)
        if r0 < r1 and c0 < c1:
            rr, cc = np.mgrid[r0:r1, c0:c1]
            out[r0:r1, c0:c1] |= np.hypot(rr - c[0], cc - c[1]) <= rad
    return out


def drivable(centre_ok: np.ndarray, play: float, resolution: float) -> np.ndarray:
    """The cells of ``centre_ok`` (where the robot centre clears everything) that lie on a disk
    of radius ``play`` inside it (morphological opening): the centre can move ``play`` to either
    side there. Bands narrower than ``2 play`` (a gap a few cm wider than the robot) go. The
    explorer's ``play`` is 0 now (DWA's rollouts cannot follow such bands, measured: it turned
    in place for a minute in front of the flat's 5 cm band; :mod:`.narrow` drives them)."""
    n = int(round(play / resolution))
    if n <= 0:
        return centre_ok
    disk = np.hypot(*np.mgrid[-n:n + 1, -n:n + 1]) <= n
    return ndimage.binary_opening(centre_ok, disk)


def frontier_cells_near(grid: OccupancyGrid, xy, radius: float) -> bool:
    """True if a frontier cell lies within ``radius`` of ``xy`` (is that frontier still open?)."""
    res = grid.resolution
    rc = grid.world_to_cell(np.asarray(xy, float))
    n = int(math.ceil(radius / res))
    r0, r1 = max(0, rc[0] - n), min(grid.height, rc[0] + n + 1)
    c0, c1 = max(0, rc[1] - n), min(grid.width, rc[1] + n + 1)
    if r0 >= r1 or c0 >= c1:
        return False
    return bool(frontier_mask(OccupancyGrid(grid.data[max(0, r0 - 1):r1 + 1, max(0, c0 - 1):c1 + 1],
                                            res)).any())

