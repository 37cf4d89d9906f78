"""2-D costmap in the ROS ``costmap_2d`` style: static + obstacle layers, inflation.

Costs (uint8): 254 lethal (an obstacle in the cell), 253 inscribed (the cell centre is
within the robot's inscribed radius of an obstacle: the robot there is certainly in
collision), 252..1 decaying as ``252 * exp(-cost_scaling * (d - inscribed_radius))`` up to
``inflation_radius``, 0 beyond, 255 unknown (only with ``track_unknown``). ``d`` is the
distance between cell centres (``distance_transform_edt`` times the resolution), as in
ROS's inflation layer.

Layers: ``static`` (lethal cells of the map, never cleared), ``obstacles`` (marked from
LiDAR points or a height-filtered depth cloud, cleared by ray tracing). ``inflate``
recombines them into ``costs`` and the metric ``distance`` field (to the nearest lethal).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from .grid import OccupancyGrid, beam_endpoints, ray_samples, world_to_cell

LETHAL, INSCRIBED, NO_INFO, FREE_SPACE = 254, 253, 255, 0
# Phoebe's footprint with the arms folded (from the original setup).
PHOEBE_FOOTPRINT = np.array([[0.045, -0.46], [-0.278, -0.218], [-0.278, 0.218],
                             [0.045, 0.46], [0.278, 0.218], [0.278, -0.218]])


def inscribed_radius(polygon) -> float:
    """Smallest distance from the origin (robot centre) to the polygon's edges."""
    p = np.asarray(polygon, dtype=float)
    a, b = p, np.roll(p, -1, axis=0)
    d = b - a
    t = np.clip(np.einsum("ij,ij->i", -a, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
    return float(np.min(np.hypot(*(a + t[:, None] * d).T)))


def circumscribed_radius(polygon) -> float:
    return float(np.max(np.hypot(*np.asarray(polygon, dtype=float).T)))


def pad_polygon(polygon, padding: float) -> np.ndarray:
    """Move every edge of a convex polygon ``padding`` metres outwards (ROS footprint_padding)."""
    p = np.asarray(polygon, dtype=float)
    if padding == 0:
        return p.copy()
    prev, nxt = np.roll(p, 1, axis=0), np.roll(p, -1, axis=0)
    sign = 1.0 if np.sum(p[:, 0] * nxt[:, 1] - nxt[:, 0] * p[:, 1]) > 0 else -1.0  # CCW: outward = right
    n_in = np.stack([(p - prev)[:, 1], -(p - prev)[:, 0]], -1) * sign  # outward normal of edge prev->p
    n_out = np.stack([(nxt - p)[:, 1], -(nxt - p)[:, 0]], -1) * sign
    n_in /= np.linalg.norm(n_in, axis=1, keepdims=True)
    n_out /= np.linalg.norm(n_out, axis=1, keepdims=True)
    bis = n_in + n_out
    return p + bis * (padding / np.einsum("ij,ij->i", bis, n_out))[:, None]


def polygon_outline(polygon, spacing: float) -> np.ndarray:
    """Points along the closed polygon outline, at most ``spacing`` apart (vertices included)."""
    p = np.asarray(polygon, dtype=float)
    out = []
    for a, b in zip(p, np.roll(p, -1, axis=0)):
        n = max(1, int(np.ceil(np.hypot(*(b - a)) / spacing)))
        out.append(a + (b - a) * (np.arange(n)[:, None] / n))
    return np.concatenate(out)


def points_in_polygon(pts: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Even-odd rule, vectorised over points."""
    x, y = pts[:, 0], pts[:, 1]
    inside = np.zeros(len(pts), dtype=bool)
    for (x1, y1), (x2, y2) in zip(polygon, np.roll(polygon, -1, axis=0)):
        cross = (y1 > y) != (y2 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xi = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
        inside ^= cross & (x < xi)
    return inside


def transform_points(pts: np.ndarray, pose) -> np.ndarray:
    c, s = np.cos(pose[2]), np.sin(pose[2])
    return np.stack([pose[0] + c * pts[:, 0] - s * pts[:, 1], pose[1] + s * pts[:, 0] + c * pts[:, 1]], -1)


_inscribed = inscribed_radius


@dataclass
class Costmap:
    static: np.ndarray  # bool (H, W): lethal cells of the static map
    resolution: float
    origin: tuple[float, float] = (0.0, 0.0)
    unknown: np.ndarray | None = None  # bool (H, W) or None (unknown treated as free)
    obstacles: np.ndarray = field(default=None)  # bool (H, W): marked obstacle layer
    costs: np.ndarray = field(default=None)  # uint8 (H, W), valid after inflate()
    distance: np.ndarray = field(default=None)  # float (H, W): metres to the nearest lethal
    inscribed_radius: float = 0.0
    inflation_radius: float = 0.0
    cost_scaling: float = 0.0

    def __post_init__(self):
        self.static = np.asarray(self.static, dtype=bool)
        self.origin = (float(self.origin[0]), float(self.origin[1]))
        if self.obstacles is None:
            self.obstacles = np.zeros_like(self.static)
        if self.costs is None:
            self.inflate(self.inscribed_radius, self.inflation_radius, self.cost_scaling)

    # ---- construction -------------------------------------------------------------------
    @classmethod
    def from_grid(cls, grid: OccupancyGrid, occupied_threshold: int = 65, track_unknown: bool = False,
                  inscribed_radius: float | None = None, inflation_radius: float = 0.35,
                  cost_scaling: float = 5.0) -> "Costmap":
        """Static layer from a map; inflated at once (inscribed radius default: Phoebe's)."""
        if grid.origin[2]:
            raise ValueError("costmaps need a map with origin yaw 0")
        ins = inscribed_radius if inscribed_radius is not None else _inscribed(PHOEBE_FOOTPRINT)
        return cls(grid.data >= occupied_threshold, grid.resolution, grid.origin[:2],
                   unknown=(grid.data < 0) if track_unknown else None,
                   inscribed_radius=ins, inflation_radius=inflation_radius, cost_scaling=cost_scaling)

    @classmethod
    def empty(cls, shape, resolution: float, origin=(0.0, 0.0), **kw) -> "Costmap":
        return cls(np.zeros(shape, dtype=bool), resolution, origin, **kw)

    def copy(self) -> "Costmap":
        return Costmap(self.static.copy(), self.resolution, self.origin,
                       None if self.unknown is None else self.unknown.copy(), self.obstacles.copy(),
                       self.costs.copy(), self.distance.copy(), self.inscribed_radius,
                       self.inflation_radius, self.cost_scaling)

    @property
    def shape(self) -> tuple[int, int]:
        return self.static.shape

    def world_to_cell(self, xy) -> np.ndarray:
        return world_to_cell(xy, self.origin, self.resolution)

    def _inb(self, rc) -> np.ndarray:
        return (rc[..., 0] >= 0) & (rc[..., 0] < self.shape[0]) & (rc[..., 1] >= 0) & (rc[..., 1] < self.shape[1])

    # ---- obstacle layer -----------------------------------------------------------------
    def mark_points(self, points, origin=None, max_range: float | None = None) -> int:
        """Mark world points ``(N, 2+)`` lethal (optionally only within ``max_range`` of the
        sensor ``origin``, ROS ``obstacle_range``). Returns the number of points marked.
        Call :meth:`inflate` afterwards."""
        pts = np.atleast_2d(np.asarray(points, dtype=float))[:, :2]
        if pts.size == 0:
            return 0
        pts = pts[np.isfinite(pts).all(axis=1)]
        if origin is not None and max_range is not None:
            pts = pts[np.hypot(pts[:, 0] - origin[0], pts[:, 1] - origin[1]) <= max_range]
        rc = self.world_to_cell(pts)
        ok = self._inb(rc)
        self.obstacles[rc[ok, 0], rc[ok, 1]] = True
        return int(ok.sum())

    def mark_cloud(self, points_xyz, min_z: float, max_z: float, origin=None, max_range: float | None = None) -> int:
        """Depth-cloud source: mark world points whose height is in ``[min_z, max_z]``
        (e.g. just above the floor up to the robot's height, so table tops count)."""
        p = np.asarray(points_xyz, dtype=float).reshape(-1, 3)
        return self.mark_points(p[(p[:, 2] >= min_z) & (p[:, 2] <= max_z)], origin, max_range)

    def clear_rays(self, origin, endpoints, max_range: float | None = None) -> None:
        """Ray-trace clearing of the obstacle layer from ``origin`` towards each end point
        (the end cell itself is kept; rays are cut at ``max_range``, ROS ``raytrace_range``)."""
        o = np.asarray(origin, dtype=float)[:2]
        e = np.atleast_2d(np.asarray(endpoints, dtype=float))[:, :2]
        if e.size == 0:
            return
        e = e[np.isfinite(e).all(axis=1)]
        if max_range is not None:
            d = e - o
            n = np.hypot(d[:, 0], d[:, 1])
            e = o + d * (np.minimum(n, max_range) / np.maximum(n, 1e-12))[:, None]
        pts, _, _ = ray_samples(o, e, 0.5 * self.resolution)
        rc = self.world_to_cell(pts)
        ok = self._inb(rc)
        clear = np.zeros(self.shape, dtype=bool)
        clear[rc[ok, 0], rc[ok, 1]] = True
        end_rc = self.world_to_cell(e)
        eok = self._inb(end_rc)
        clear[end_rc[eok, 0], end_rc[eok, 1]] = False
        self.obstacles &= ~clear

    def update_from_scan(self, sensor_pose, ranges, angles, range_max: float, obstacle_range: float = 3.5,
                         raytrace_range: float = 3.65, inflate: bool = True) -> None:
        """LiDAR source: clear along every beam, mark returns within ``obstacle_range``."""
        r = np.asarray(ranges, dtype=float)
        a = np.asarray(angles, dtype=float)
        valid = ~np.isnan(r)
        r_clear = np.where(np.isfinite(r[valid]), np.minimum(r[valid], range_max), range_max)
        self.clear_rays(sensor_pose[:2], beam_endpoints(sensor_pose, r_clear, a[valid]), raytrace_range)
        hit = valid & (r < range_max)
        self.mark_points(beam_endpoints(sensor_pose, r[hit], a[hit]), sensor_pose[:2], obstacle_range)
        if inflate:
            self.inflate()

    def clear_obstacles(self) -> None:
        self.obstacles[:] = False

    # ---- inflation ----------------------------------------------------------------------
    def inflate(self, inscribed_radius: float | None = None, inflation_radius: float | None = None,
                cost_scaling: float | None = None) -> "Costmap":
        """Recompute ``costs`` and ``distance`` from the static and obstacle layers."""
        if inscribed_radius is not None:
            self.inscribed_radius = float(inscribed_radius)
        if inflation_radius is not None:
            self.inflation_radius = float(inflation_radius)
        if cost_scaling is not None:
            self.cost_scaling = float(cost_scaling)
        lethal = self.static | self.obstacles
        if lethal.any():
            d = ndimage.distance_transform_edt(~lethal) * self.resolution
        else:
            d = np.full(self.shape, np.inf)
        self.distance = d
        costs = np.zeros(self.shape, dtype=np.uint8)
        decay = (d > self.inscribed_radius) & (d <= self.inflation_radius)
        costs[decay] = (252.0 * np.exp(-self.cost_scaling * (d[decay] - self.inscribed_radius))).astype(np.uint8)
        costs[d <= self.inscribed_radius] = INSCRIBED
        costs[lethal] = LETHAL
        if self.unknown is not None:
            costs[self.unknown & ~lethal & (costs == 0)] = NO_INFO
        self.costs = costs
        return self

    # ---- queries ------------------------------------------------------------------------
    def cost_at(self, xy, outside: int = NO_INFO) -> np.ndarray:
        """Cost at world points (``outside`` for points off the map)."""
        rc = self.world_to_cell(xy)
        ok = self._inb(rc)
        out = np.full(rc.shape[:-1], outside, dtype=np.uint8)
        out[ok] = self.costs[rc[ok, 0], rc[ok, 1]]
        return out

    def distance_at(self, xy, outside: float = 0.0) -> np.ndarray:
        rc = self.world_to_cell(xy)
        ok = self._inb(rc)
        out = np.full(rc.shape[:-1], outside, dtype=float)
        out[ok] = self.distance[rc[ok, 0], rc[ok, 1]]
        return out

    def footprint_cost(self, pose, polygon=PHOEBE_FOOTPRINT) -> int:
        """Max cost of the cells under the robot polygon at ``pose`` (cells whose centre is
        inside, plus every cell its outline crosses); 255 if any part is off the map."""
        poly = transform_points(np.asarray(polygon, dtype=float), pose)
        lo = self.world_to_cell(poly.min(axis=0))
        hi = self.world_to_cell(poly.max(axis=0))
        rr, cc = np.mgrid[lo[0] : hi[0] + 1, lo[1] : hi[1] + 1]
        rc = np.stack([rr.ravel(), cc.ravel()], -1)
        centres = (rc[:, ::-1] + 0.5) * self.resolution + self.origin
        rc = np.concatenate([rc[points_in_polygon(centres, poly)],
                             self.world_to_cell(polygon_outline(poly, 0.25 * self.resolution))])
        ok = self._inb(rc)
        if not ok.all():
            return NO_INFO
        return int(self.costs[rc[:, 0], rc[:, 1]].max())

    def window(self, center, size) -> "Costmap":
        """Rolling window (ROS local costmap) of ``size`` metres (scalar or (w, h)) around
        ``center``, aligned to this map's cells; off-map cells are lethal-unknown (255)."""
        w, h = (size, size) if np.isscalar(size) else size
        nw, nh = int(round(w / self.resolution)), int(round(h / self.resolution))
        c0 = self.world_to_cell(np.asarray(center, dtype=float)[:2])
        r0, q0 = c0[0] - nh // 2, c0[1] - nw // 2
        rows, cols = np.arange(r0, r0 + nh), np.arange(q0, q0 + nw)
        rin = (rows >= 0) & (rows < self.shape[0])
        cin = (cols >= 0) & (cols < self.shape[1])
        R, C = np.ix_(rows[rin], cols[cin])
        dst = np.ix_(np.flatnonzero(rin), np.flatnonzero(cin))

        def cut(a, fill):
            out = np.full((nh, nw), fill, dtype=a.dtype)
            out[dst] = a[R, C]
            return out

        origin = (self.origin[0] + q0 * self.resolution, self.origin[1] + r0 * self.resolution)
        off = np.ones((nh, nw), dtype=bool)
        off[dst] = False
        unknown = cut(self.unknown, True) if self.unknown is not None else off
        return Costmap(cut(self.static, False), self.resolution, origin, unknown, cut(self.obstacles, False),
                       cut(self.costs, NO_INFO), cut(self.distance, 0.0), self.inscribed_radius,
                       self.inflation_radius, self.cost_scaling)
