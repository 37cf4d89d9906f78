"""Narrow passages: a slow path follower for the bands DWA cannot drive (see :mod:`.explore`).

Where the robot fits with a few cm to either side (the flat: Phoebe is 0.92 m wide, the gaps
1.04 m and 1.14 m: the band of centre positions that keep the 0.5 m planning clearance is 5
and 15 cm wide), DWA's 1.7 s constant-velocity arcs all leave the band and only turning in
place stays legal. The planning costmap makes such passages passable as ``TIGHT`` cells
(:func:`.explore.costmaps`: ``narrow_inscribed`` from every surface point) and plans through
them only when there is no other way (:func:`plan_around_tight`). *Narrow cells* are the tight
cells and the passable cells that no disk of radius ``narrow_margin`` inside the passable set
covers (the bottlenecks the old ``play`` rule closed). While the path within
``narrow_ahead_m`` crosses one, the robot stands on one (or inside the keep-out, where the
estimate's noise can put it in a 1-cell band), or DWA has not moved forward for
``narrow_stall_s`` away from its goal, the drive loop uses :class:`NarrowDrive` instead of DWA:

* the path's points in narrow cells are moved sideways (up to 4 cm, sub-cell) to where the
  nearest surface point or table top is farthest: the middle of the passage in metres;
* pure pursuit (lookahead ``narrow_lookahead_m``) at ``narrow_v``; the robot first turns in
  place when the lookahead point is more than ``narrow_align_rad`` off its heading, so it
  enters a passage aligned with its axis;
* every command is checked over the next ``narrow_horizon_s`` (the velocities ramped at the
  acceleration limits, as the drive does) against the map: the exact footprint polygon must
  keep ``narrow_pad`` from every surface point (:func:`.explore.surface_hits`) and from a table
  top of ``table_top_radius`` round every column centre (:func:`.explore.columns`). A command
  that would come closer is replaced by the same turn at half speed, then by the turn in place;
  none legal is *blocked* (the caller replans and eventually gives up). A pose already closer
  than ``narrow_pad`` may move if it does not get closer.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from .costmap import INSCRIBED, PHOEBE_FOOTPRINT, points_in_polygon
from .dwa import Command


def narrow_mask(cm, known_free: np.ndarray, margin: float) -> np.ndarray:
    """Passable cells (cost below inscribed, known free) that are tight (cost ``TIGHT``: only
    the narrow clearance allows them) or where a disk of ``margin`` inside the passable set
    does not fit: the bottlenecks (the old ``play`` rule closed these)."""
    from .explore import TIGHT

    ok = (cm.costs < INSCRIBED) & known_free
    n = int(round(margin / cm.resolution))
    out = ok & (cm.costs == TIGHT)
    if n <= 0:
        return out
    disk = np.hypot(*np.mgrid[-n:n + 1, -n:n + 1]) <= n
    return out | (ok & ~ndimage.binary_opening(ok, disk))


def obstacles(grid, p, points, centre, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """(surface points of the occupied cells that are not columns, column centres) within
    ``radius`` of ``centre``: the map the footprint is checked against (:func:`.explore.columns`,
    :func:`.explore.surface_hits`)."""
    from .explore import columns, surface_hits

    occ, small, centres, _ = columns(grid, p, points)
    pts = surface_hits(grid, occ & ~small, points)
    pts = pts[np.hypot(*(pts - np.asarray(centre)[:2]).T) <= radius]
    cols = grid.cell_to_world(centres).reshape(-1, 2) if len(centres) else np.zeros((0, 2))
    cols = cols[np.hypot(*(cols - np.asarray(centre)[:2]).T) <= radius]
    return pts, cols


def polygon_distance(pts_local: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Distance (m) of points (robot frame, (..., 2)) to the polygon; 0 inside."""
    a, b = polygon, np.roll(polygon, -1, axis=0)
    ab = b - a
    p = pts_local[..., None, :]  # (..., 1, 2)
    t = np.clip(((p - a) * ab).sum(-1) / (ab * ab).sum(-1), 0.0, 1.0)
    d = np.hypot(*np.moveaxis(p - (a + t[..., None] * ab), -1, 0)).min(axis=-1)
    inside = points_in_polygon(pts_local.reshape(-1, 2), polygon).reshape(pts_local.shape[:-1])
    return np.where(inside, 0.0, d)


def clearance(poses: np.ndarray, pts: np.ndarray, cols: np.ndarray, top_r: float,
              polygon: np.ndarray = PHOEBE_FOOTPRINT) -> np.ndarray:
    """Per pose (K, 3): the least distance from the footprint to an obstacle point or a
    column's table-top disk (negative: inside a top)."""
    out = np.full(len(poses), np.inf)
    for src, r in ((pts, 0.0), (cols, top_r)):
        if not len(src):
            continue
        c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
        dx, dy = src[None, :, 0] - poses[:, None, 0], src[None, :, 1] - poses[:, None, 1]
        local = np.stack([c * dx + s * dy, -s * dx + c * dy], -1)  # (K, M, 2)
        out = np.minimum(out, polygon_distance(local, polygon).min(axis=1) - r)
    return out


def ramped(pose, v0: float, w0: float, v: float, w: float, acc_x: float, acc_th: float, horizon: float,
           dt: float = 0.05) -> np.ndarray:
    """Poses over ``horizon`` when the command (v, w) is ramped in from (v0, w0)."""
    x, y, th = (float(c) for c in pose[:3])
    out = []
    for _ in range(max(1, int(round(horizon / dt)))):
        v0 = min(v, v0 + acc_x * dt) if v >= v0 else max(v, v0 - acc_x * dt)
        w0 = min(w, w0 + acc_th * dt) if w >= w0 else max(w, w0 - acc_th * dt)
        x, y, th = x + v0 * dt * math.cos(th + 0.5 * w0 * dt), y + v0 * dt * math.sin(th + 0.5 * w0 * dt), th + w0 * dt
        out.append((x, y, th))
    return np.array(out)


def centre_path(path: np.ndarray, flags: np.ndarray, pts: np.ndarray, cols: np.ndarray, top_r: float,
                shift: float = 0.04) -> np.ndarray:
    """The path with its ``flags`` points moved sideways (up to ``shift``) to where the nearest
    obstacle point / table top is farthest (the passage's middle), then smoothed."""
    if not flags.any() or len(path) < 3:
        return path
    from scipy.spatial import cKDTree

    out = path.copy()
    tang = np.gradient(path, axis=0)
    tang /= np.maximum(np.hypot(*tang.T), 1e-9)[:, None]
    normal = np.stack([-tang[:, 1], tang[:, 0]], -1)
    offs = np.linspace(-shift, shift, 17)
    idx = np.flatnonzero(flags)
    cand = path[idx, None, :] + offs[None, :, None] * normal[idx, None, :]  # (F, 17, 2)
    d = np.full(cand.shape[:2], np.inf)
    if len(pts):
        d = np.minimum(d, cKDTree(pts).query(cand.reshape(-1, 2))[0].reshape(d.shape))
    for c in cols:
        d = np.minimum(d, np.hypot(*(cand - c).transpose(2, 0, 1)) - top_r)
    best = np.argmax(d + 1e-6 * (shift - np.abs(offs)), axis=1)  # ties: the least shift
    out[idx] = cand[np.arange(len(idx)), best]
    sm = out.copy()  # a 3-point moving average over the moved points (no new kinks)
    inner = idx[(idx > 0) & (idx < len(out) - 1)]
    sm[inner] = (out[inner - 1] + out[inner] + out[inner + 1]) / 3.0
    return sm


class NarrowDrive:
    """The narrow-passage follower (module doc). ``update`` at every replan, ``active`` and
    ``command`` every control period."""

    def __init__(self, p):
        self.p = p
        self.mask = None
        self.cm = None
        self.path = None
        self.flags = None
        self.pts = np.zeros((0, 2))
        self.cols = np.zeros((0, 2))
        self.forced = None  # (until time, from xy): DWA stalled, the follower drives for a while

    def update(self, grid, cm, path: np.ndarray, robot_xy, points=None) -> np.ndarray:
        """New costmap and path: the narrow cells, the obstacles round the robot, the path
        centred in its narrow stretches (returned)."""
        p = self.p
        self.cm, self.mask = cm, narrow_mask(cm, grid.data == 0, p.narrow_margin)
        rc = cm.world_to_cell(path)
        ok = cm._inb(rc)
        flags = np.zeros(len(path), dtype=bool)
        flags[ok] = self.mask[rc[ok, 0], rc[ok, 1]]
        self.flags = flags
        self.pts, self.cols = obstacles(grid, p, points, robot_xy, 3.0)
        self.path = centre_path(path, flags, self.pts, self.cols, p.table_top_radius)
        return self.path

    def _own_cell_narrow(self, xy) -> bool:
        rc = self.cm.world_to_cell(np.asarray(xy, float)[:2])
        if not self.cm._inb(rc):
            return False
        return bool(self.mask[rc[0], rc[1]] or self.cm.costs[rc[0], rc[1]] >= INSCRIBED)

    def force(self, until: float, xy) -> None:
        """Drive with the follower until ``until`` or 0.5 m from ``xy`` (DWA stalled)."""
        self.forced = (until, np.asarray(xy, float)[:2].copy())

    def active(self, est, t: float) -> bool:
        if self.path is None or self.mask is None:
            return False
        if self.forced is not None:
            if t < self.forced[0] and np.hypot(*(est[:2] - self.forced[1])) < 0.5:
                return True
            self.forced = None
        if self._own_cell_narrow(est):
            return True
        d = np.hypot(*(self.path - est[:2]).T)
        i = int(np.argmin(d))
        along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(self.path[i:], axis=0).T))])
        return bool(self.flags[i:][along <= self.p.narrow_ahead_m].any())

    def legal(self, est, vel, v: float, w: float, now: float) -> bool:
        p = self.p
        poses = ramped(est, vel[0], vel[1], v, w, p.acc_x, p.acc_theta, p.narrow_horizon_s)
        c = clearance(poses, self._near(est), self.cols, p.table_top_radius).min()
        return bool(c >= min(p.narrow_pad, now - 0.002))

    def _near(self, est) -> np.ndarray:
        return self.pts[np.hypot(*(self.pts - est[:2]).T) < 1.0] if len(self.pts) else self.pts

    def command(self, est, vel, goal, yaw, tolerance: float) -> Command:
        p = self.p
        now = float(clearance(np.asarray(est, float)[None], self._near(est), self.cols, p.table_top_radius)[0])
        if np.hypot(*(np.asarray(goal) - est[:2])) < tolerance:
            err = 0.0 if yaw is None else float((yaw - est[2] + math.pi) % (2 * math.pi) - math.pi)
            if abs(err) < 0.1:
                return Command(0.0, 0.0, True, "goal reached (narrow)", goal_reached=True)
            v, w = 0.0, math.copysign(min(0.5, max(0.15, abs(err))), err)
            cands = [(v, w)]
        else:
            v, w = self._pursue(est)
            cands = [(v, w), (0.5 * v, 0.5 * w)] if v > 0 else [(v, w)]
            if v > 0:
                cands.append((0.0, math.copysign(0.3, w) if abs(w) > 1e-3 else 0.0))
        for cv, cw in cands:
            if self.legal(est, vel, cv, cw, now):
                return Command(cv, cw, True, f"narrow passage (clearance {100 * now:.1f} cm)")
        return Command(0.0, 0.0, False, f"blocked: narrow passage (clearance {100 * now:.1f} cm)", blocked=True)

    def _pursue(self, est) -> tuple[float, float]:
        p, path = self.p, self.path
        d = np.hypot(*(path - est[:2]).T)
        i = int(np.argmin(d))
        ahead = np.flatnonzero(d[i:] >= p.narrow_lookahead_m)
        target = path[i + ahead[0]] if len(ahead) else path[-1]
        dx, dy = target - est[:2]
        L = max(1e-6, math.hypot(dx, dy))
        alpha = float((math.atan2(dy, dx) - est[2] + math.pi) % (2 * math.pi) - math.pi)
        if abs(alpha) > p.narrow_align_rad:  # align with the path before moving on
            return 0.0, math.copysign(min(0.5, max(0.15, 1.2 * abs(alpha))), alpha)
        v = p.narrow_v * max(0.3, math.cos(alpha))
        return v, float(np.clip(2.0 * v * math.sin(alpha) / L, -0.6, 0.6))


def plan_around_tight(cm, start_xy, goal, narrow: bool):
    """(plan result, goal) on ``cm``: first without its tight cells (narrow passages only where
    there is no other way), then with them (``narrow``). A goal that new scans put in the
    keep-out moves to the nearest passable cell within 0.3 m; with ``narrow``, a start in it
    (the estimate's noise in a 1-cell band) plans from the nearest passable cell within 0.1 m."""
    import copy

    from .explore import TIGHT
    from .planner import GOAL_TOO_CLOSE, START_IN_COLLISION, plan

    start_xy = np.asarray(start_xy, float)[:2]
    tight = cm.costs == TIGHT
    strict = cm
    if narrow and tight.any():
        strict = copy.copy(cm)
        strict.costs = np.where(tight, INSCRIBED, cm.costs).astype(cm.costs.dtype)
    for c in (strict, cm) if strict is not cm else (cm,):
        g = goal
        r = plan(c, start_xy, g, "dijkstra")
        if not r.ok and r.reason == GOAL_TOO_CLOSE:
            moved = nearest_passable(c, g, 0.3)
            if moved is not None:
                g = moved
                r = plan(c, start_xy, g, "dijkstra")
        if not r.ok and r.reason == START_IN_COLLISION and narrow:
            s = nearest_passable(c, start_xy, 0.1)
            if s is not None:
                r = plan(c, s, g, "dijkstra")
                r.path = np.concatenate([start_xy[None], r.path]) if r.ok else r.path
        if r.ok:
            return r, g
    return r, goal


def nearest_passable(cm, xy, radius: float):
    """The centre of the passable cell (cost below inscribed) nearest ``xy`` within ``radius``, or None."""
    rc = cm.world_to_cell(np.asarray(xy, float))
    n = int(math.ceil(radius / cm.resolution))
    r0, c0 = max(0, rc[0] - n), max(0, rc[1] - n)
    sub = cm.costs[r0:rc[0] + n + 1, c0:rc[1] + n + 1] < INSCRIBED
    cells = np.argwhere(sub) + (r0, c0)
    if not len(cells):
        return None
    d = np.hypot(*(cells - rc).T)
    if d.min() * cm.resolution > radius:
        return None
    best = cells[int(np.argmin(d))]
    return np.asarray(cm.origin) + (best[::-1] + 0.5) * cm.resolution


