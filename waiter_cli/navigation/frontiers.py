"""Frontiers of a growing occupancy grid, and the choice of the next one (pure functions).

A *frontier cell* is a known-free cell with a 4-neighbour that is not known (unknown or
uncertain in the trinary grid), leaving out the unknown cells next to an occupied one (the
noisy rim of a wall is not unexplored space). Frontier cells are clustered 8-connected;
fragments up to ``merge_cells`` apart are merged, and clusters smaller than ``min_cells`` are dropped (Yamauchi 1997 keeps "frontier regions"
larger than the robot; here a few cells, since a table column's shadow is small but real).

Choosing (the gain/cost utility of Gonzalez-Banos and Latombe 2002, as in many descendants of
Yamauchi's frontier exploration)::

    U(q) = A(q) * exp(-lambda * L(q))

``q`` is a cluster's *view point*, chosen among up to 16 reachable cells (finite path cost
over the planning costmap, through known free space only) within ``view_radius`` of the
cluster, cheapest by path first and 0.3 m apart; ``L`` the path length there (m), ``A`` the
unknown area (m^2) of the cluster's gain region (unknown cells within ``gain_radius`` of its
cells) that a LiDAR at ``q`` could see, by rays in the map so far (occupied cells block,
unknown ones do not). The candidate of largest ``U`` is the cluster's view point; the cluster
of largest ``U`` is driven to. (Taking the cell nearest by path with a line of sight to the
cluster, as before, put the view point on the far side of the occluder that cast the
frontier: arriving there revealed nothing.) Clusters without a candidate that sees any
unknown are *unreachable* (behind a gap narrower than the robot, or blocked).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from .grid import OccupancyGrid, cast_rays, ray_cells

_CROSS = ndimage.generate_binary_structure(2, 1)
_SQUARE = ndimage.generate_binary_structure(2, 2)


@dataclass
class Frontier:
    cells: np.ndarray  # (K, 2) [row, col]
    centroid: np.ndarray  # (2,) world x, y
    size_m: float  # number of cells x resolution (its length)
    gain_m2: float = 0.0
    view: np.ndarray | None = None  # (2,) world x, y of the view point (None: unreachable)
    path_m: float = float("inf")
    utility: float = 0.0
    look_at: np.ndarray | None = None  # (2,) where the unknown seen from the view point lies
    visible_m2: float = 0.0  # unknown area of the gain region visible from the view point

    @property
    def reachable(self) -> bool:
        return self.view is not None

    def summary(self) -> dict:
        return {"x": round(float(self.centroid[0]), 3), "y": round(float(self.centroid[1]), 3),
                "size_m": round(self.size_m, 2), "gain_m2": round(self.gain_m2, 2)}


def unknown_mask(grid: OccupancyGrid) -> np.ndarray:
    """Cells that are neither known free nor known occupied, without the rim of occupied ones."""
    occ = grid.data >= 65
    return (grid.data < 0) & ~ndimage.binary_dilation(occ, _SQUARE)


def frontier_mask(grid: OccupancyGrid) -> np.ndarray:
    free = grid.data == 0
    return free & ndimage.binary_dilation(unknown_mask(grid), _CROSS)


def find_frontiers(grid: OccupancyGrid, min_cells: int = 4, gain_radius: float = 1.0,
                   merge_cells: int = 2) -> list[Frontier]:
    """The frontier clusters of ``grid`` with their gain (no view points yet)."""
    mask = frontier_mask(grid)
    # fragments within ``merge_cells`` of each other are one frontier (a wall seen at grazing
    # angles leaves a broken line of frontier cells between its sparse hits)
    labels, n = ndimage.label(ndimage.binary_dilation(mask, _SQUARE, iterations=merge_cells), _SQUARE)
    labels = np.where(mask, labels, 0)
    if n == 0:
        return []
    unknown = unknown_mask(grid)
    res = grid.resolution
    g = int(np.ceil(gain_radius / res))
    disk = np.hypot(*np.mgrid[-g:g + 1, -g:g + 1]) <= g
    out = []
    for k, sl in enumerate(ndimage.find_objects(labels), start=1):
        cells = np.argwhere(labels[sl] == k) + (sl[0].start, sl[1].start)
        if len(cells) < min_cells:
            continue
        r0, r1 = max(0, sl[0].start - g), min(grid.height, sl[0].stop + g)
        c0, c1 = max(0, sl[1].start - g), min(grid.width, sl[1].stop + g)
        sub = labels[r0:r1, c0:c1] == k
        near = ndimage.binary_dilation(sub, disk)
        gain = float((near & unknown[r0:r1, c0:c1]).sum()) * res * res
        out.append(Frontier(cells, grid.cell_to_world(cells).mean(axis=0), len(cells) * res, gain))
    return out


def path_distances(passable: np.ndarray, start_rc, resolution: float) -> np.ndarray:
    """Metric 8-connected shortest-path length (m) from ``start_rc`` over ``passable`` cells
    (no corner cutting); inf where unreachable."""
    H, W = passable.shape
    idx = np.arange(H * W).reshape(H, W)
    src, dst, wts = [], [], []
    for dr, dc in ((1, 0), (0, 1), (1, 1), (1, -1)):
        rs = slice(max(0, -dr), H - max(0, dr))
        cs = slice(max(0, -dc), W - max(0, dc))
        rd = slice(max(0, dr), H - max(0, -dr))
        cd = slice(max(0, dc), W - max(0, -dc))
        ok = passable[rs, cs] & passable[rd, cd]
        if dr and dc:
            ok &= passable[rd, cs] & passable[rs, cd]
        src.append(idx[rs, cs][ok])
        dst.append(idx[rd, cd][ok])
        wts.append(np.full(int(ok.sum()), np.hypot(dr, dc) * resolution))
    graph = csr_matrix((np.concatenate(wts), (np.concatenate(src), np.concatenate(dst))), shape=(H * W, H * W))
    r, c = int(start_rc[0]), int(start_rc[1])
    if not (0 <= r < H and 0 <= c < W) or not passable[r, c]:
        return np.full((H, W), np.inf)
    return dijkstra(graph, directed=False, indices=r * W + c).reshape(H, W)


def line_of_sight(blocked: np.ndarray, a_rc, b_rc) -> bool:
    """True if no ``blocked`` cell lies on the straight segment between two cells."""
    a, b = np.asarray(a_rc, float), np.asarray(b_rc, float)
    n = int(np.ceil(np.abs(b - a).max() * 2)) + 1
    pts = np.rint(a + (b - a) * np.linspace(0.0, 1.0, n)[:, None]).astype(np.int64)
    return not bool(blocked[pts[:, 0], pts[:, 1]].any())


@dataclass
class Choice:
    best: Frontier | None
    frontiers: list[Frontier] = field(default_factory=list)

    @property
    def unreachable(self) -> list[Frontier]:
        return [f for f in self.frontiers if not f.reachable]

    @property
    def reachable(self) -> list[Frontier]:
        return [f for f in self.frontiers if f.reachable]


def _crop(grid: OccupancyGrid, r0: int, r1: int, c0: int, c1: int) -> OccupancyGrid:
    res = grid.resolution
    return OccupancyGrid(grid.data[r0:r1, c0:c1], res, (grid.origin[0] + c0 * res, grid.origin[1] + r0 * res, 0.0))


def visible_cells(crop: OccupancyGrid, xy, reach_m: float, beams: int = 360) -> np.ndarray:
    """Bool mask of ``crop``'s cells a LiDAR at ``xy`` could see (all round, up to ``reach_m``;
    occupied cells block, unknown ones do not: what arriving there can reveal at best)."""
    res = crop.resolution
    a = np.linspace(-np.pi, np.pi, beams, endpoint=False)
    pose = (float(xy[0]), float(xy[1]), 0.0)
    r = cast_rays(crop, pose, a, reach_m, occupied_threshold=65, step=0.5 * res)
    seen = np.zeros(crop.data.size, dtype=bool)
    seen[ray_cells(crop.data.shape, crop.origin, res, pose, a, r, 0.5 * res)] = True
    return seen.reshape(crop.data.shape)


def spread(order: np.ndarray, rc: np.ndarray, spacing_cells: float, k: int) -> list[int]:
    """Up to ``k`` indices of ``order`` (cheapest first), each ``spacing_cells`` from those kept."""
    kept: list[int] = []
    for j in order:
        if all(np.hypot(*(rc[j] - rc[i])) >= spacing_cells for i in kept):
            kept.append(int(j))
            if len(kept) == k:
                break
    return kept


def unknown_near(grid: OccupancyGrid, xy, radius: float) -> float:
    """Unknown area (m^2, :func:`unknown_mask`) within ``radius`` of the points ``xy``."""
    res = grid.resolution
    rc = grid.world_to_cell(np.asarray(xy, float).reshape(-1, 2))
    n = int(np.ceil(radius / res))
    r0, r1 = max(0, rc[:, 0].min() - n), min(grid.height, rc[:, 0].max() + n + 1)
    c0, c1 = max(0, rc[:, 1].min() - n), min(grid.width, rc[:, 1].max() + n + 1)
    if r0 >= r1 or c0 >= c1:
        return 0.0
    seed = np.ones((r1 - r0, c1 - c0), dtype=bool)
    ok = (rc[:, 0] >= r0) & (rc[:, 0] < r1) & (rc[:, 1] >= c0) & (rc[:, 1] < c1)
    seed[rc[ok, 0] - r0, rc[ok, 1] - c0] = False
    near = ndimage.distance_transform_edt(seed) <= n
    return float((near & unknown_mask(grid)[r0:r1, c0:c1]).sum()) * res * res


def choose_frontier(grid: OccupancyGrid, passable: np.ndarray, robot_xy, lam: float = 0.2,
                    view_radius: float = 1.5, min_cells: int = 4, gain_radius: float = 1.0,
                    min_gain_m2: float = 0.05, banned=(), ban_radius: float = 0.5, candidates: int = 16,
                    spacing: float = 0.3, view_ok: np.ndarray | None = None) -> Choice:
    """Find the frontiers, their view points and utilities, and the best one.

    View points: up to ``candidates`` reachable cells within ``view_radius`` of the cluster,
    cheapest by path first and ``spacing`` apart; each is scored by the unknown area of the
    cluster's gain region (``gain_radius``) it can see (rays in the map so far: occupied
    blocks, unknown does not), and the one of largest ``visible * exp(-lam * path)`` is the
    cluster's view point (none sees any unknown: the cluster is unreachable). Clusters are
    scored in order of their optimistic utility (all of the gain at the cheapest candidate's
    path): one that cannot beat the best so far keeps its cheapest candidate unscored.

    ``passable``: cells the robot centre may occupy (planning costmap, known free only);
    ``view_ok``: the cells among them a view point may be on (default: all; the explorer leaves
    out the narrow passages' tight cells, where only the slow follower drives);
    ``banned``: world points near which view points failed before (not candidates)."""
    fr = find_frontiers(grid, min_cells, gain_radius)
    live = [f for f in fr if f.gain_m2 >= min_gain_m2]
    if not live:
        return Choice(None, [])
    res = grid.resolution
    dist = path_distances(passable, grid.world_to_cell(np.asarray(robot_xy, float)[:2]), res)
    reach = np.isfinite(dist)
    unknown = unknown_mask(grid)
    v, g = int(np.ceil(view_radius / res)), int(np.ceil(gain_radius / res))
    banned = np.asarray(banned, float).reshape(-1, 2)
    pending = []
    for f in live:
        m = v + g + 2
        r0, r1 = max(0, f.cells[:, 0].min() - m), min(grid.height, f.cells[:, 0].max() + m + 1)
        c0, c1 = max(0, f.cells[:, 1].min() - m), min(grid.width, f.cells[:, 1].max() + m + 1)
        seed = np.ones((r1 - r0, c1 - c0), dtype=bool)
        seed[f.cells[:, 0] - r0, f.cells[:, 1] - c0] = False
        near = ndimage.distance_transform_edt(seed)
        ok = reach[r0:r1, c0:c1] & (near <= v)
        if view_ok is not None:
            ok &= view_ok[r0:r1, c0:c1]
        rc = np.argwhere(ok)
        if len(banned) and len(rc):
            xy = grid.cell_to_world(rc + (r0, c0))
            rc = rc[np.hypot(xy[:, 0, None] - banned[:, 0], xy[:, 1, None] - banned[:, 1]).min(axis=1) >= ban_radius]
        if not len(rc):
            continue
        d = dist[r0:r1, c0:c1][rc[:, 0], rc[:, 1]]
        order = np.argsort(d, kind="stable")
        pending.append((f.gain_m2 * float(np.exp(-lam * d[order[0]])), f, (r0, r1, c0, c1), near, rc, d, order))
    best_u = 0.0
    for bound, f, (r0, r1, c0, c1), near, rc, d, order in sorted(pending, key=lambda t: -t[0]):
        keep = spread(order, rc, spacing / res, candidates)
        if bound <= best_u:  # cannot win this round: reachable, scored when it can
            j = keep[0]
            f.view, f.path_m = grid.cell_to_world(rc[j] + (r0, c0)), float(d[j])
            f.look_at, f.utility = f.centroid.copy(), bound
            continue
        crop = _crop(grid, r0, r1, c0, c1)
        target = (near <= g) & unknown[r0:r1, c0:c1]
        for j in keep:
            xy = grid.cell_to_world(rc[j] + (r0, c0))
            seen = visible_cells(crop, xy, view_radius + gain_radius + 0.5) & target
            area = float(seen.sum()) * res * res
            u = area * float(np.exp(-lam * d[j]))
            if area >= min_gain_m2 and u > f.utility:
                f.view, f.path_m, f.utility, f.visible_m2 = xy, float(d[j]), u, area
                f.look_at = crop.cell_to_world(np.argwhere(seen)).mean(axis=0)
        best_u = max(best_u, f.utility)
    best = max((f for f in live if f.reachable), key=lambda f: f.utility, default=None)
    return Choice(best, live)
