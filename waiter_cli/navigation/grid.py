"""Occupancy grids (ROS ``nav_msgs/OccupancyGrid`` convention), log-odds mapping, ray casting.

Convention: ``data[row, col]`` is an int8 array, -1 unknown / 0 free / 100 occupied
(values in between are probabilities in percent). ``origin = (x, y, yaw)`` is the world
pose of the outer corner of cell (0, 0); row index grows with y, column index with x
(ROS map convention; the PGM image is the vertical flip, see :mod:`.mapio`). Cell
``(r, c)`` covers ``x in [ox + c*res, ox + (c+1)*res)`` (for yaw 0).

Vectorised helpers take/return ``(..., 2)`` arrays: world points as ``[x, y]`` and
cells as ``[row, col]``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

UNKNOWN, FREE, OCCUPIED = -1, 0, 100


@dataclass
class OccupancyGrid:
    data: np.ndarray  # int8 (H, W)
    resolution: float
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self):
        self.data = np.asarray(self.data, dtype=np.int8)
        if self.data.ndim != 2:
            raise ValueError(f"occupancy data must be 2-D, got shape {self.data.shape}")
        if not self.resolution > 0:
            raise ValueError(f"resolution must be > 0, got {self.resolution}")
        o = tuple(float(v) for v in self.origin)
        self.origin = (o + (0.0,))[:3] if len(o) == 2 else o

    @property
    def height(self) -> int:
        return self.data.shape[0]

    @property
    def width(self) -> int:
        return self.data.shape[1]

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of the grid (for yaw 0)."""
        ox, oy, _ = self.origin
        return ox, oy, ox + self.width * self.resolution, oy + self.height * self.resolution

    def world_to_cell(self, xy) -> np.ndarray:
        return world_to_cell(xy, self.origin, self.resolution)

    def cell_to_world(self, rc) -> np.ndarray:
        return cell_to_world(rc, self.origin, self.resolution)

    def in_bounds(self, rc) -> np.ndarray:
        rc = np.asarray(rc)
        return (rc[..., 0] >= 0) & (rc[..., 0] < self.height) & (rc[..., 1] >= 0) & (rc[..., 1] < self.width)

    def occupied(self, threshold: int = 65) -> np.ndarray:
        return self.data >= threshold

    def copy(self) -> "OccupancyGrid":
        return OccupancyGrid(self.data.copy(), self.resolution, self.origin)


def world_to_cell(xy, origin, resolution) -> np.ndarray:
    """World ``[x, y]`` -> integer ``[row, col]`` (floor; may be out of bounds)."""
    xy = np.asarray(xy, dtype=float)
    ox, oy = origin[0], origin[1]
    yaw = origin[2] if len(origin) > 2 else 0.0
    dx, dy = xy[..., 0] - ox, xy[..., 1] - oy
    if yaw:
        c, s = np.cos(yaw), np.sin(yaw)
        dx, dy = c * dx + s * dy, -s * dx + c * dy
    return np.stack([np.floor(dy / resolution), np.floor(dx / resolution)], axis=-1).astype(np.int64)


def cell_to_world(rc, origin, resolution) -> np.ndarray:
    """Integer ``[row, col]`` -> world ``[x, y]`` of the cell centre."""
    rc = np.asarray(rc, dtype=float)
    lx, ly = (rc[..., 1] + 0.5) * resolution, (rc[..., 0] + 0.5) * resolution
    yaw = origin[2] if len(origin) > 2 else 0.0
    if yaw:
        c, s = np.cos(yaw), np.sin(yaw)
        lx, ly = c * lx - s * ly, s * lx + c * ly
    return np.stack([lx + origin[0], ly + origin[1]], axis=-1)


def ray_samples(start, ends, step: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points every ``step`` from ``start`` towards each end, excluding the end itself.

    Returns ``(points (S, 2), beam index (S,), distance along the beam (S,))``, ordered by
    beam, then distance. Ragged (no padding), so the cost is proportional to total length.
    """
    start = np.asarray(start, dtype=float)[:2]
    ends = np.asarray(ends, dtype=float).reshape(-1, 2)
    d = ends - start
    length = np.hypot(d[:, 0], d[:, 1])
    n = np.ceil(length / step).astype(np.int64)
    total = int(n.sum())
    beam = np.repeat(np.arange(len(ends)), n)
    k = np.arange(total) - np.repeat(np.cumsum(n) - n, n)
    t = k * step
    unit = d / np.maximum(length, 1e-12)[:, None]
    pts = start + unit[beam] * t[:, None]
    return pts, beam, t


def ray_cells(shape, origin, resolution: float, pose, angles, lengths, step: float) -> np.ndarray:
    """Flat indices of the cells sampled every ``step`` along beams from ``pose[:2]`` (the
    end point excluded), clipped to the grid. Works in cell units and float32 for speed
    (a 1081-beam scan over a 200 x 440 grid takes a few ms). Needs an origin yaw of 0."""
    if len(origin) > 2 and origin[2]:
        raise ValueError("fast ray casting needs a grid with origin yaw 0")
    H, W = shape
    inv = 1.0 / resolution
    sx, sy = (float(pose[0]) - origin[0]) * inv, (float(pose[1]) - origin[1]) * inv
    ux, uy = np.cos(angles + float(pose[2])), np.sin(angles + float(pose[2]))
    L = np.asarray(lengths, dtype=float) * inv
    inside = 0.0 <= sx < W and 0.0 <= sy < H
    if inside:  # cut every beam where it leaves the grid: no per-sample bounds test needed
        with np.errstate(divide="ignore", invalid="ignore"):
            tx = np.where(ux > 1e-12, (W - sx) / ux, np.where(ux < -1e-12, -sx / ux, np.inf))
            ty = np.where(uy > 1e-12, (H - sy) / uy, np.where(uy < -1e-12, -sy / uy, np.inf))
        L = np.minimum(L, np.minimum(tx, ty) - 1e-4)
    sc = step * inv
    n = np.ceil(np.maximum(L, 0.0) / sc).astype(np.int64)
    total = int(n.sum())
    k = np.arange(total, dtype=np.int32) - np.repeat((np.cumsum(n) - n).astype(np.int32), n)
    t = k.astype(np.float32) * np.float32(sc)
    cx = np.float32(sx) + np.repeat(ux.astype(np.float32), n) * t
    cy = np.float32(sy) + np.repeat(uy.astype(np.float32), n) * t
    if inside:  # (the clip only guards against float32 rounding at the far edge)
        ix = np.clip(cx.astype(np.int32), 0, W - 1)
        iy = np.clip(cy.astype(np.int32), 0, H - 1)
        return iy.astype(np.int64) * W + ix if H * W >= 2**31 else iy * np.int32(W) + ix
    cx, cy = np.floor(cx).astype(np.int64), np.floor(cy).astype(np.int64)
    ok = (cx >= 0) & (cx < W) & (cy >= 0) & (cy < H)
    return cy[ok] * W + cx[ok]


def _flat_in_bounds(rc: np.ndarray, shape) -> np.ndarray:
    ok = (rc[:, 0] >= 0) & (rc[:, 0] < shape[0]) & (rc[:, 1] >= 0) & (rc[:, 1] < shape[1])
    rc = rc[ok]
    return rc[:, 0] * shape[1] + rc[:, 1]


def beam_endpoints(pose, ranges, angles) -> np.ndarray:
    """World end points of beams from a sensor pose ``(x, y, yaw)``."""
    x, y, th = (float(v) for v in pose[:3])
    a = th + np.asarray(angles, dtype=float)
    r = np.asarray(ranges, dtype=float)
    return np.stack([x + r * np.cos(a), y + r * np.sin(a)], axis=-1)


@dataclass
class LogOddsMap:
    """Log-odds occupancy mapping by ray casting (sampled rays, hit cells win over misses)."""

    shape: tuple[int, int]
    resolution: float
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    l_hit: float = 0.85  # p = 0.70
    l_miss: float = -0.4  # p = 0.40
    l_min: float = -2.0
    l_max: float = 3.5
    logodds: np.ndarray = field(default=None, repr=False)

    def __post_init__(self):
        self.shape = (int(self.shape[0]), int(self.shape[1]))
        o = tuple(float(v) for v in self.origin)
        self.origin = (o + (0.0,))[:3] if len(o) == 2 else o
        if self.logodds is None:
            self.logodds = np.zeros(self.shape, dtype=np.float32)

    @classmethod
    def from_bounds(cls, bounds, resolution: float, **kw) -> "LogOddsMap":
        """``bounds = (xmin, ymin, xmax, ymax)``."""
        xmin, ymin, xmax, ymax = bounds
        w = int(np.ceil((xmax - xmin) / resolution - 1e-9))
        h = int(np.ceil((ymax - ymin) / resolution - 1e-9))
        return cls((h, w), resolution, (xmin, ymin, 0.0), **kw)

    def integrate_scan(self, pose, ranges, angles, range_max: float, range_min: float = 0.0,
                       max_free_range: float | None = None, step: float | None = None) -> None:
        """Add one scan taken from the *sensor* pose ``(x, y, yaw)`` in the world.

        Beams with ``range_min <= r < range_max`` mark their end cell as hit and the cells
        before it as free; beams at/over ``range_max`` (or +inf) are no-returns and clear up
        to ``min(range_max, max_free_range)``; NaN and too-short beams are ignored. A cell
        gets at most one update per scan (a hit wins over a miss). Free cells are sampled
        every ``step`` (default one cell) along each beam.
        """
        r = np.asarray(ranges, dtype=float).ravel()
        a = np.asarray(angles, dtype=float).ravel()
        if r.shape != a.shape:
            raise ValueError(f"ranges {r.shape} and angles {a.shape} differ")
        valid = ~np.isnan(r) & (r >= range_min)
        hit = valid & (r < range_max)
        free_len = np.where(hit, r, range_max if max_free_range is None else min(range_max, max_free_range))
        free_len = free_len[valid]
        H, W = self.shape
        miss = np.zeros(H * W, dtype=bool)
        miss[ray_cells(self.shape, self.origin, self.resolution, pose, a[valid], free_len,
                       step or self.resolution)] = True
        hit_idx = _flat_in_bounds(world_to_cell(beam_endpoints(pose, r[hit], a[hit]), self.origin,
                                                self.resolution), self.shape)
        hits = np.zeros(H * W, dtype=bool)
        hits[hit_idx] = True
        miss &= ~hits
        flat = self.logodds.reshape(-1)
        flat[miss] += self.l_miss
        flat[hits] += self.l_hit
        np.clip(flat, self.l_min, self.l_max, out=flat)

    def probability(self) -> np.ndarray:
        return 1.0 - 1.0 / (1.0 + np.exp(self.logodds.astype(float)))

    def to_occupancy(self, occupied_thresh: float = 0.65, free_thresh: float = 0.196) -> OccupancyGrid:
        """Trinary grid: p > occupied_thresh -> 100, p < free_thresh -> 0, else -1."""
        p = self.probability()
        data = np.full(self.shape, UNKNOWN, dtype=np.int8)
        data[p < free_thresh] = FREE
        data[p > occupied_thresh] = OCCUPIED
        return OccupancyGrid(data, self.resolution, self.origin)


def cast_rays(grid: OccupancyGrid, pose, angles, range_max: float, occupied_threshold: int = 50,
              step: float | None = None, block: int = 64) -> np.ndarray:
    """Simulated ranges from ``pose`` (sensor x, y, yaw): distance to the first occupied cell.

    Sampled march (``step`` default resolution/4, so errors are below a quarter cell), done
    in blocks of ``block`` samples for the beams still travelling; beams that leave the
    grid or reach ``range_max`` return ``range_max``. Unknown cells are transparent.
    """
    if grid.origin[2]:
        raise ValueError("cast_rays needs a grid with origin yaw 0")
    a = np.asarray(angles, dtype=float).ravel()
    H, W = grid.data.shape
    inv = 1.0 / grid.resolution
    sc = (step or 0.25 * grid.resolution) * inv  # step in cells
    occ = (grid.data >= occupied_threshold).ravel()
    sx, sy = (float(pose[0]) - grid.origin[0]) * inv, (float(pose[1]) - grid.origin[1]) * inv
    ux, uy = np.cos(float(pose[2]) + a), np.sin(float(pose[2]) + a)
    with np.errstate(divide="ignore", invalid="ignore"):  # where each beam leaves the grid
        tx = np.where(np.abs(ux) > 1e-12, np.maximum(-sx / ux, (W - sx) / ux), np.inf)
        ty = np.where(np.abs(uy) > 1e-12, np.maximum(-sy / uy, (H - sy) / uy), np.inf)
    lim = np.minimum(np.minimum(tx, ty), float(range_max) * inv)
    out = np.full(a.shape, float(range_max))
    alive = np.arange(len(a))
    k = np.arange(block, dtype=np.float32) * np.float32(sc)
    t0 = 0.0
    while len(alive) and t0 < lim.max():
        t = np.float32(t0) + k[None, :]
        cx = np.floor(np.float32(sx) + ux[alive, None].astype(np.float32) * t).astype(np.int64)
        cy = np.floor(np.float32(sy) + uy[alive, None].astype(np.float32) * t).astype(np.int64)
        inb = (cx >= 0) & (cx < W) & (cy >= 0) & (cy < H) & (t < lim[alive, None])
        hit = np.zeros(cx.shape, dtype=bool)
        hit[inb] = occ[cy[inb] * W + cx[inb]]
        any_hit = hit.any(axis=1)
        first = hit.argmax(axis=1)
        out[alive[any_hit]] = (t0 + first[any_hit] * sc) * grid.resolution
        t0 += block * sc
        alive = alive[~any_hit & (t0 < lim[alive])]
    return out


def _mark_samples(data: np.ndarray, pts: np.ndarray, origin, res: float) -> None:
    rc = world_to_cell(pts, origin, res)
    ok = (rc[:, 0] >= 0) & (rc[:, 0] < data.shape[0]) & (rc[:, 1] >= 0) & (rc[:, 1] < data.shape[1])
    data[rc[ok, 0], rc[ok, 1]] = OCCUPIED


def rasterise_world(boxes=(), circles=(), bounds=(0.0, 0.0, 1.0, 1.0), resolution: float = 0.05) -> OccupancyGrid:
    """Ground-truth grid from footprints: every cell a footprint touches is occupied.

    ``boxes``: ``(cx, cy, sx, sy, yaw)`` with full side lengths ``sx, sy``; ``circles``:
    ``(cx, cy, r)``; ``bounds = (xmin, ymin, xmax, ymax)``; everything else is free.
    Footprints are sampled every ``resolution/2`` (edges included).
    """
    xmin, ymin, xmax, ymax = bounds
    w = int(np.ceil((xmax - xmin) / resolution - 1e-9))
    h = int(np.ceil((ymax - ymin) / resolution - 1e-9))
    data = np.zeros((h, w), dtype=np.int8)
    origin = (float(xmin), float(ymin), 0.0)
    step = 0.5 * resolution
    for cx, cy, sx, sy, yaw in boxes:
        u = np.linspace(-sx / 2, sx / 2, int(np.ceil(sx / step)) + 1)
        v = np.linspace(-sy / 2, sy / 2, int(np.ceil(sy / step)) + 1)
        U, V = (m.ravel() for m in np.meshgrid(u, v))
        c, s = np.cos(yaw), np.sin(yaw)
        _mark_samples(data, np.stack([cx + c * U - s * V, cy + s * U + c * V], -1), origin, resolution)
    for cx, cy, r in circles:
        g = np.linspace(-r, r, int(np.ceil(2 * r / step)) + 1)
        U, V = (m.ravel() for m in np.meshgrid(g, g))
        inside = U**2 + V**2 <= r * r
        ang = np.linspace(0, 2 * np.pi, max(8, int(np.ceil(2 * np.pi * r / step))), endpoint=False)
        pts = np.concatenate([np.stack([U[inside], V[inside]], -1),
                              np.stack([r * np.cos(ang), r * np.sin(ang)], -1)]) + (cx, cy)
        _mark_samples(data, pts, origin, resolution)
    return OccupancyGrid(data, resolution, origin)


@dataclass
class F1Score:
    precision: float
    recall: float
    f1: float
    n_map: int
    n_truth: int


def occupied_f1(map_grid: OccupancyGrid, truth: OccupancyGrid, tolerance_cells: int = 1,
                occupied_threshold: int = 65, observed_only: bool = False) -> F1Score:
    """Precision / recall / F1 of occupied cells within a square tolerance (Chebyshev).

    A map occupied cell is correct if a truth occupied cell lies within ``tolerance_cells``
    (map cells are projected into the truth grid by their centres; outside it they are
    wrong); a truth occupied cell is found if a map occupied cell lies within tolerance.
    ``observed_only`` drops from recall the truth cells with no known (free or occupied)
    map cell within tolerance (the unseen inside of thick walls, the outer side of walls).
    """
    shape = truth.data.shape
    t_occ = truth.data >= occupied_threshold
    m_cells = np.argwhere(map_grid.data >= occupied_threshold)
    m_rc = truth.world_to_cell(map_grid.cell_to_world(m_cells))
    inb = truth.in_bounds(m_rc)
    m_occ = np.zeros(shape, dtype=bool)
    m_occ[m_rc[inb, 0], m_rc[inb, 1]] = True
    k = 2 * int(tolerance_cells) + 1
    struct = np.ones((k, k), dtype=bool)
    t_near = ndimage.binary_dilation(t_occ, struct) if tolerance_cells > 0 else t_occ
    m_near = ndimage.binary_dilation(m_occ, struct) if tolerance_cells > 0 else m_occ
    good = np.zeros(len(m_cells), dtype=bool)
    good[inb] = t_near[m_rc[inb, 0], m_rc[inb, 1]]
    precision = float(good.mean()) if len(good) else 0.0
    t_eval = t_occ
    if observed_only:
        k_cells = np.argwhere(map_grid.data >= 0)
        k_rc = truth.world_to_cell(map_grid.cell_to_world(k_cells))
        kin = truth.in_bounds(k_rc)
        known = np.zeros(shape, dtype=bool)
        known[k_rc[kin, 0], k_rc[kin, 1]] = True
        t_eval = t_occ & (ndimage.binary_dilation(known, struct) if tolerance_cells > 0 else known)
    n_truth = int(t_eval.sum())
    recall = float((m_near & t_eval).sum() / n_truth) if n_truth else 0.0
    f1 = 2 * precision * recall / (precision + recall) if precision + recall > 0 else 0.0
    return F1Score(precision, recall, f1, int(len(m_cells)), n_truth)
