"""2-D scan matching for mapping: point-to-line ICP against reference points.

The reference (points of the map built so far, or of an earlier scan) gets a KD-tree and
a normal per point (PCA of its ``k`` nearest neighbours). Each ICP iteration pairs every
scan point with its nearest reference point within ``max_corr_dist`` (the distance shrinks
over the iterations), minimises the point-to-line error with one Gauss-Newton step of the
linearised rotation, and stops when the step is tiny. Correspondences farther than
``2.5 x`` the median residual are dropped (robust to new, unmapped structure).

The correction is a rigid transform of the world about the world origin::

    p_aligned = R(dyaw) @ p + [dx, dy]

:func:`correct_pose` applies it to a pose estimate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from .grid import LogOddsMap, OccupancyGrid, beam_endpoints, cell_to_world


@dataclass
class MatchResult:
    dx: float
    dy: float
    dyaw: float
    ok: bool
    rmse: float = float("inf")
    inlier_fraction: float = 0.0
    iterations: int = 0
    reason: str = ""

    def __iter__(self):  # allows ``dx, dy, dyaw, ok = match(...)``
        return iter((self.dx, self.dy, self.dyaw, self.ok))


class ScanReference:
    """Reference points with a KD-tree and per-point normals (reusable across scans)."""

    def __init__(self, points, k: int = 6):
        self.points = np.asarray(points, dtype=float).reshape(-1, 2)
        self.tree = cKDTree(self.points)
        k = min(k, len(self.points))
        _, nn = self.tree.query(self.points, k=k)
        nb = self.points[nn.reshape(len(self.points), -1)]
        d = nb - nb.mean(axis=1, keepdims=True)
        cov = np.einsum("nki,nkj->nij", d, d)
        _, vecs = np.linalg.eigh(cov)
        self.normals = vecs[:, :, 0]  # eigenvector of the smallest eigenvalue


def _median(x: np.ndarray) -> float:
    """``np.median`` of a 1-D finite array, by one partition (its value exactly: the middle
    element, or the two middle ones' sum halved), without its generic-axis overhead."""
    h = len(x) // 2
    if len(x) % 2:
        return np.partition(x, h)[h]
    q = np.partition(x, (h - 1, h))
    return (q[h - 1] + q[h]) / 2.0


def scan_points(pose, ranges, angles, range_max: float, range_min: float = 0.0) -> np.ndarray:
    """World end points of the valid returns (``range_min <= r < range_max``) of a scan
    taken from the sensor pose ``(x, y, yaw)``."""
    r = np.asarray(ranges, dtype=float)
    a = np.asarray(angles, dtype=float)
    ok = np.isfinite(r) & (r >= range_min) & (r < range_max)
    return beam_endpoints(pose, r[ok], a[ok])


def map_points(grid: OccupancyGrid | LogOddsMap, occupied_threshold: int = 65) -> np.ndarray:
    """Centres of the occupied cells of a grid (or of a log-odds map's occupied cells)."""
    if isinstance(grid, LogOddsMap):
        grid = grid.to_occupancy()
    return cell_to_world(np.argwhere(grid.data >= occupied_threshold), grid.origin, grid.resolution)


def match(scan_points_world_guess, reference, max_iter: int = 40, max_corr_dist: float = 0.5,
          min_corr_dist: float = 0.1, min_inlier_fraction: float = 0.5, max_rmse: float = 0.05,
          max_correction: tuple[float, float] = (0.5, 0.5), tol: float = 1e-5,
          min_constraint: float = 0.0) -> MatchResult:
    """Align scan points (world frame, at the guessed pose) to ``reference`` (an (M, 2)
    array or a :class:`ScanReference`). ``ok`` needs enough inliers, a small residual and a
    correction within ``max_correction`` (metres, radians).

    ``min_constraint`` > 0: degeneracy-aware (Zhang, Kaess & Singh, "On degeneracy of
    optimization-based state estimation problems", ICRA 2016): each step is solved in the
    eigenbasis of the normal equations and left at zero along every direction whose
    eigenvalue is below it (for a translation: the sum of (n.d)^2 over the matched points,
    i.e. how many points' worth of surface faces that way). A scan that only sees surfaces
    parallel to one direction (a long room, its far walls out of range) then keeps the guess
    along it instead of a correction made of noise and unmapped clutter."""
    src = np.asarray(scan_points_world_guess, dtype=float).reshape(-1, 2)
    ref = reference if isinstance(reference, ScanReference) else ScanReference(reference)
    if len(src) < 10 or len(ref.points) < 10:
        return MatchResult(0.0, 0.0, 0.0, False, reason="too few points")
    R, t = np.eye(2), np.zeros(2)
    corr = max_corr_dist
    it, rmse, frac = 0, np.inf, 0.0
    for it in range(1, max_iter + 1):
        cur = src @ R.T + t
        d, j = ref.tree.query(cur, distance_upper_bound=corr)
        m = np.isfinite(d)
        if m.sum() < 10:
            return MatchResult(0.0, 0.0, 0.0, False, iterations=it, reason="too few correspondences")
        med = _median(d[m])
        m &= d <= max(2.5 * med, 0.5 * min_corr_dist)
        p, q, nrm = cur[m], ref.points[j[m]], ref.normals[j[m]]
        # point-to-line residual n.(p' - q), p' = R_d (p - c) + c + tau, linearised in
        # (dth, tau); the rotation pivots at the centroid c for conditioning
        res = np.einsum("ij,ij->i", nrm, q - p)
        c = p.mean(axis=0)
        jac_c = np.column_stack([nrm[:, 1] * (p[:, 0] - c[0]) - nrm[:, 0] * (p[:, 1] - c[1]), nrm[:, 0], nrm[:, 1]])
        A, b = jac_c.T @ jac_c, jac_c.T @ res
        w, V = np.linalg.eigh(A) if min_constraint > 0 else (None, None)
        if w is not None and w[0] < min_constraint:  # some direction unobserved: no step along it
            keep = w >= min_constraint
            dth, tx, ty = V[:, keep] @ ((V[:, keep].T @ b) / w[keep])
        else:  # (the plain solve otherwise: a well-constrained match is the same to the last bit)
            dth, tx, ty = np.linalg.solve(A + 1e-9 * np.eye(3), b)
        Rd = np.array([[np.cos(dth), -np.sin(dth)], [np.sin(dth), np.cos(dth)]])
        td = c + np.array([tx, ty]) - Rd @ c  # rotation about c, then translation
        R, t = Rd @ R, Rd @ t + td
        rmse = float(np.sqrt(np.mean(res**2)))
        frac = float(m.mean())
        corr = max(min_corr_dist, 0.7 * corr)
        if abs(dth) < tol and np.hypot(tx, ty) < tol:
            break
    cur = src @ R.T + t
    d, _ = ref.tree.query(cur, distance_upper_bound=min_corr_dist)
    inl = np.isfinite(d)
    frac = float(inl.mean())
    rmse = float(np.sqrt(np.mean(d[inl] ** 2))) if inl.any() else np.inf
    dyaw = float(np.arctan2(R[1, 0], R[0, 0]))
    ok, reason = True, ""
    if frac < min_inlier_fraction:
        ok, reason = False, f"inlier fraction {frac:.2f} < {min_inlier_fraction}"
    elif rmse > max_rmse:
        ok, reason = False, f"rmse {rmse:.3f} m > {max_rmse}"
    elif np.hypot(*t) > max_correction[0] or abs(dyaw) > max_correction[1]:
        ok, reason = False, "correction too large"
    return MatchResult(float(t[0]), float(t[1]), dyaw, ok, rmse, frac, it, reason)


def correct_pose(pose, result: MatchResult) -> np.ndarray:
    """Apply a match correction to a pose ``(x, y, yaw)`` (unchanged if not ok)."""
    pose = np.asarray(pose, dtype=float).copy()
    if not result.ok:
        return pose
    c, s = np.cos(result.dyaw), np.sin(result.dyaw)
    x, y = pose[0], pose[1]
    pose[0], pose[1] = c * x - s * y + result.dx, s * x + c * y + result.dy
    pose[2] = (pose[2] + result.dyaw + np.pi) % (2 * np.pi) - np.pi
    return pose


def match_scan_to_map(reference, pose_guess, ranges, angles, range_max: float, laser_pose=(0.0, 0.0, 0.0),
                      **kw) -> tuple[np.ndarray, MatchResult]:
    """Mapping helper: correct an odometry pose guess of the *base* by matching the scan
    (taken by a laser at ``laser_pose`` on the base) against ``reference`` (points, a
    :class:`ScanReference`, a grid or a log-odds map). Returns (corrected base pose, result)."""
    if isinstance(reference, (OccupancyGrid, LogOddsMap)):
        reference = map_points(reference)
    base = np.asarray(pose_guess, dtype=float)
    lx, ly, lt = laser_pose
    c, s = np.cos(base[2]), np.sin(base[2])
    sensor = (base[0] + c * lx - s * ly, base[1] + s * lx + c * ly, base[2] + lt)
    res = match(scan_points(sensor, ranges, angles, range_max), reference, **kw)
    return correct_pose(base, res), res


def surface_points(grid: OccupancyGrid, occupied_threshold: int = 65) -> np.ndarray:
    """Centres of the occupied cells next to a known-free cell (4-neighbourhood): the
    surfaces the LiDAR sees. Matching against the inside of thick walls would let a scan
    that is one cell too deep fit just as well."""
    occ = grid.data >= occupied_threshold
    free = (grid.data >= 0) & ~occ
    pad = np.pad(free, 1)
    near_free = pad[:-2, 1:-1] | pad[2:, 1:-1] | pad[1:-1, :-2] | pad[1:-1, 2:]
    return grid.cell_to_world(np.argwhere(occ & near_free))


class PointMap:
    """Scan end points accumulated in the map frame per voxel (``voxel`` m; ``keys``, hit
    ``sums`` and ``counts``): the reference of scan-to-map ICP while mapping, as surface points.

    A voxel's plain mean is biased: the voxel's edges cut the range noise (sigma 2 cm on a 5 cm
    voxel) of the wall crossing it, so a wall becomes two or three parallel rows of truncated
    means, each pulled towards its voxel's centre, at offsets fixed by where the wall falls in the
    map frame's voxel lattice. ICP against those rows has its equilibrium off the wall (and a
    scan snaps to the lattice), and the estimate walked by 1.5 cm along the start heading on the
    cafe (the walls there sit 2 cm into their voxels in the start pose's frame). :meth:`points`
    therefore moves each voxel's mean along the local surface normal to the mean of all the hits
    in the voxels around it that lie on the same surface (a slab across the rows, so that no
    voxel edge truncates the noise): every row collapses onto the wall. Where the neighbourhood is
    not line-like (corners, table columns) the plain mean is kept. Unlike occupied cell centres,
    neither carries a bias towards the free side of a noisy wall."""

    BLOCK = 2  # neighbourhood: (2 BLOCK + 1)^2 voxels for the normal
    SLAB = 1.5  # half-width (voxels) across the surface of the hits pooled: > 3 sigma of 2 cm noise + a row
    ALONG = 1.0  # half-width (voxels) along the surface
    LINE = 0.1  # largest eigenvalue ratio (across / along) of a line-like neighbourhood

    def __init__(self, voxel: float = 0.05):
        self.voxel = float(voxel)
        self.keys = np.zeros(0, dtype=np.int64)
        self.sums = np.zeros((0, 2))
        self.counts = np.zeros(0, dtype=np.int64)

    def add(self, points) -> None:
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        if not len(pts):
            return
        ij = np.floor(pts / self.voxel).astype(np.int64)
        keys = (ij[:, 0] + (1 << 30)) * (1 << 31) + (ij[:, 1] + (1 << 30))
        all_keys = np.concatenate([self.keys, keys])
        uniq, inv = np.unique(all_keys, return_inverse=True)
        sums = np.zeros((len(uniq), 2))
        np.add.at(sums, inv[: len(self.keys)], self.sums)
        np.add.at(sums, inv[len(self.keys):], pts)
        counts = np.bincount(inv[: len(self.keys)], weights=self.counts, minlength=len(uniq))
        counts += np.bincount(inv[len(self.keys):], minlength=len(uniq))
        self.keys, self.sums, self.counts = uniq, sums, counts.astype(np.int64)

    def means(self, min_count: int = 2) -> np.ndarray:
        """The plain per-voxel means of the voxels with at least ``min_count`` hits."""
        keep = self.counts >= min_count
        return self.sums[keep] / self.counts[keep, None]

    def points(self, min_count: int = 2) -> np.ndarray:
        """One surface point per voxel with at least ``min_count`` hits (see the class)."""
        idx = np.flatnonzero(self.counts >= min_count)
        mean = self.sums / np.maximum(self.counts, 1)[:, None]
        p = mean[idx]
        if len(idx) < 3:
            return p
        b = self.BLOCK
        di, dj = np.meshgrid(np.arange(-b, b + 1), np.arange(-b, b + 1), indexing="ij")
        want = self.keys[idx, None] + (di.ravel() * (1 << 31) + dj.ravel())[None, :]
        nb = np.minimum(np.searchsorted(self.keys, want), len(self.keys) - 1)
        c = np.where(self.keys[nb] == want, self.counts[nb], 0).astype(float)  # (K, 25) hits
        mx, my, sx, sy = mean[nb, 0], mean[nb, 1], self.sums[nb, 0], self.sums[nb, 1]
        # the normal: count-weighted PCA of the block's voxel means (closed-form 2 x 2)
        tot = c.sum(axis=1)  # the voxel itself is in its block: never 0
        ux, uy = (c * mx).sum(axis=1) / tot, (c * my).sum(axis=1) / tot
        dx, dy = mx - ux[:, None], my - uy[:, None]
        cxx, cyy, cxy = (c * dx * dx).sum(axis=1) / tot, (c * dy * dy).sum(axis=1) / tot, (c * dx * dy).sum(axis=1) / tot
        half, rad = (cxx + cyy) / 2, np.hypot((cxx - cyy) / 2, cxy)
        line = half - rad <= self.LINE * (half + rad)
        th = 0.5 * np.arctan2(2 * cxy, cxx - cyy)  # direction along the surface
        tx, ty = np.cos(th)[:, None], np.sin(th)[:, None]
        nx, ny = -ty, tx
        px, py = p[:, :1].copy(), p[:, 1:].copy()
        for _ in range(2):  # re-centred once: an outer row's slab first reaches past the wall
            rx, ry = mx - px, my - py
            sel = ((c > 0) & (np.abs(nx * rx + ny * ry) <= self.SLAB * self.voxel)
                   & (np.abs(tx * rx + ty * ry) <= self.ALONG * self.voxel))
            # the mean offset along n of every hit in the selected voxels (exact, from the sums)
            off = np.where(sel, nx * (sx - c * px) + ny * (sy - c * py), 0.0).sum(axis=1, keepdims=True)
            shift = off / np.maximum(np.where(sel, c, 0.0).sum(axis=1, keepdims=True), 1.0)
            shift[~line] = 0.0
            px, py = px + nx * shift, py + ny * shift
        p = np.concatenate([px, py], axis=1)
        return p

    def __len__(self) -> int:
        return len(self.keys)
