"""Moving people tracked from the LiDAR: scan points the static map does not explain,
clustered, associated over time and filtered, so the navigator can predict people instead of
painting them into its costmaps.

One update per scan (:meth:`PeopleTracker.update`, arrays in, arrays out, no simulator):

1. the scan's hits (map frame, from the estimated sensor pose) farther than ``static_gap_m``
   from every occupied cell of the static map are *unexplained*;
2. unexplained hits are clustered in scan order (a new cluster where consecutive hits are
   more than ``cluster_gap_m`` apart or a beam is skipped); clusters of at least
   ``min_points`` hits and at most ``max_width_m`` across are person candidates; a
   candidate's centre is its hits' mean pushed ``0.785 person_radius`` away from the sensor
   (the centroid of the visible half of a circle seen from afar, weighted by the beams'
   uniform angular spacing, lies pi/4 r in front of its centre);
3. association: greedy nearest neighour between candidates and the tracks' predictions
   (constant velocity), within ``gate_m``; an alpha-beta filter (``alpha``, ``beta``) updates a
   matched track's position and velocity; unmatched candidates start tracks; a track not seen
   for ``lost_s`` is dropped;
4. a track is a moving person (``dynamic``) once it has been seen ``min_hits`` times, moves
   faster than ``min_speed`` (the filter's velocity and its mean speed over the last
   ``moving_window_s``) and has travelled ``min_travel_m`` from where it was first seen; a box
   that is not in the map (Table 8), whose cluster centre wanders as the viewpoint changes,
   stays a static track and is marked as before. A person slower than ``still_speed`` on
   average over ``still_window_s`` is static again (marked) until it moves on.

Outputs: the beams explained by moving people (not to be marked in the obstacle layer), the
people's predicted positions and velocities (``people``, for the local planner), and the
places to clear from the obstacle layers (``clear_points``: each moving person's current
position, and the history of a track when it is first found to move, so marks made before it
was recognised do not poison the global plan).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass
class Track:
    id: int
    x: np.ndarray  # position (2,)
    v: np.ndarray  # velocity (2,)
    t: float  # time of the last hit
    first: np.ndarray
    hits: int = 1
    dynamic: bool = False
    history: list = field(default_factory=list)


class PeopleTracker:
    def __init__(self, static_distance: np.ndarray, origin, resolution: float, params):
        """``static_distance``: metres from each cell of the static map to its nearest occupied
        cell (``Costmap.distance`` of the static costmap); ``origin``, ``resolution``: the grid's;
        ``params``: :class:`waiter_cli.navigation.navparams.PeopleParams`."""
        self.dist = np.asarray(static_distance, dtype=np.float32)
        self.origin = (float(origin[0]), float(origin[1]))
        self.res = float(resolution)
        self.p = params
        self.tracks: list[Track] = []
        self._next_id = 0
        self._to_clear: list[np.ndarray] = []
        self.dynamic_ids: set[int] = set()  # every track ever found to move

    # ------------------------------------------------------------------ pieces
    def unexplained(self, pts: np.ndarray) -> np.ndarray:
        """Hits farther than ``static_gap_m`` from the static map (outside the grid: explained)."""
        c = np.floor((pts[:, 0] - self.origin[0]) / self.res).astype(int)
        r = np.floor((pts[:, 1] - self.origin[1]) / self.res).astype(int)
        H, W = self.dist.shape
        inb = (r >= 0) & (r < H) & (c >= 0) & (c < W)
        out = np.zeros(len(pts), dtype=bool)
        out[inb] = self.dist[r[inb], c[inb]] > self.p.static_gap_m
        return out

    def clusters(self, sensor, pts: np.ndarray, beams: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """(centre (2,), beam indices) of each person candidate among unexplained hits ``pts``
        (scan order, beam indices ``beams``)."""
        p = self.p
        if len(pts) == 0:
            return []
        jump = np.hypot(*np.diff(pts, axis=0).T) > p.cluster_gap_m
        jump |= np.diff(beams) > 2
        starts = np.concatenate([[0], np.flatnonzero(jump) + 1, [len(pts)]])
        out = []
        for a, b in zip(starts[:-1], starts[1:]):
            if b - a < p.min_points:
                continue
            seg = pts[a:b]
            if np.hypot(*(seg[-1] - seg[0])) > p.max_width_m:
                continue
            m = seg.mean(axis=0)
            ray = m - np.asarray(sensor[:2])
            m = m + 0.785 * p.person_radius * ray / max(float(np.hypot(*ray)), 1e-9)
            out.append((m, beams[a:b]))
        return out

    # ------------------------------------------------------------------ update
    def update(self, t: float, sensor, ranges: np.ndarray, angles: np.ndarray, max_range: float) -> np.ndarray:
        """One scan from ``sensor`` (x, y, yaw; map frame) at time ``t``; returns the mask of
        beams that hit moving people."""
        p = self.p
        r = np.asarray(ranges, dtype=float)
        hit = np.flatnonzero(np.isfinite(r) & (r < min(max_range, p.max_range_m)))
        a = sensor[2] + np.asarray(angles)[hit]
        pts = np.stack([sensor[0] + r[hit] * np.cos(a), sensor[1] + r[hit] * np.sin(a)], -1)
        keep = self.unexplained(pts)
        cands = self.clusters(sensor, pts[keep], hit[keep])
        assigned = self._associate(t, cands)
        mask = np.zeros(len(r), dtype=bool)
        for track, (_, beams) in assigned:
            if track.dynamic:
                mask[beams] = True
        self.tracks = [tr for tr in self.tracks if t - tr.t <= p.lost_s]
        return mask

    def _associate(self, t: float, cands) -> list[tuple[Track, tuple]]:
        p = self.p
        pred = np.array([tr.x + tr.v * (t - tr.t) for tr in self.tracks]).reshape(-1, 2)
        cen = np.array([c[0] for c in cands]).reshape(-1, 2)
        pairs = []
        if len(pred) and len(cen):
            d = np.hypot(*(cen[:, None, :] - pred[None]).transpose(2, 0, 1))
            for flat in np.argsort(d, axis=None, kind="stable"):
                i, j = divmod(int(flat), d.shape[1])
                if d[i, j] > p.gate_m:
                    break
                if any(i == a or j == b for a, b in pairs):
                    continue
                pairs.append((i, j))
        out, used = [], set()
        for i, j in pairs:
            tr, z = self.tracks[j], cen[i]
            dt = max(t - tr.t, 1e-3)
            x_pred = tr.x + tr.v * dt
            res = z - x_pred
            tr.x = x_pred + p.alpha * res
            tr.v = tr.v + p.beta * res / dt
            sp = float(np.hypot(*tr.v))
            if sp > p.max_speed:
                tr.v *= p.max_speed / sp
            tr.t, tr.hits = t, tr.hits + 1
            tr.history.append((t, *tr.x))
            del tr.history[:-60]
            moving = self._moving(tr, t)
            if not tr.dynamic and tr.hits >= p.min_hits and moving \
                    and float(np.hypot(*(tr.x - tr.first))) > p.min_travel_m:
                tr.dynamic = True
                self.dynamic_ids.add(tr.id)
                self._to_clear.extend(np.array(tr.history)[:, 1:])  # marks made before it was known to move
            elif tr.dynamic and self._still(tr, t):
                tr.dynamic = False  # stood still for long: an obstacle (marked) until it moves again
                tr.first = tr.x.copy()
            if tr.dynamic:
                self._to_clear.append(tr.x.copy())
            out.append((tr, cands[i]))
            used.add(i)
        for i, c in enumerate(cands):
            if i not in used:
                tr = Track(self._next_id, c[0].copy(), np.zeros(2), t, c[0].copy(), history=[(t, *c[0])])
                self._next_id += 1
                self.tracks.append(tr)
                out.append((tr, c))
        return out

    def _mean_speed(self, tr: Track, t: float, window: float) -> float | None:
        """The track's mean speed over the last ``window`` seconds (None: not that long yet)."""
        old = [h for h in tr.history if t - h[0] >= window]
        if not old:
            return None
        t0, x0, y0 = old[-1]
        return float(np.hypot(tr.x[0] - x0, tr.x[1] - y0)) / max(t - t0, 1e-6)

    def _moving(self, tr: Track, t: float) -> bool:
        """Moving on average over ``moving_window_s`` (not a static object whose cluster
        centre wanders as the robot's viewpoint changes) and by the filter's velocity."""
        m = self._mean_speed(tr, t, self.p.moving_window_s)
        return m is not None and m > self.p.min_speed and float(np.hypot(*tr.v)) > self.p.min_speed

    def _still(self, tr: Track, t: float) -> bool:
        m = self._mean_speed(tr, t, self.p.still_window_s)
        return m is not None and m < self.p.still_speed

    # ------------------------------------------------------------------ outputs
    def people(self, t: float) -> np.ndarray:
        """Moving people ``(K, 5)``: x, y, vx, vy (constant velocity predicted to ``t``) and
        the radius assumed (``person_radius``)."""
        rows = [(*(tr.x + tr.v * (t - tr.t)), *tr.v, self.p.person_radius) for tr in self.tracks if tr.dynamic]
        return np.array(rows, dtype=float).reshape(-1, 5)

    def clear_points(self) -> np.ndarray:
        """Positions to clear from the obstacle layers since the last call ``(n, 2)``."""
        out = np.array(self._to_clear, dtype=float).reshape(-1, 2)
        self._to_clear = []
        return out


def disc_cells(points: np.ndarray, radius: float, origin, resolution: float, shape) -> tuple[np.ndarray, np.ndarray]:
    """(rows, cols) of the grid cells whose centres lie within ``radius`` of any point."""
    n = int(math.ceil(radius / resolution))
    off = np.arange(-n, n + 1)
    dr, dc = np.meshgrid(off, off, indexing="ij")
    inside = np.hypot(dr, dc) * resolution <= radius
    dr, dc = dr[inside], dc[inside]
    c0 = np.floor((points[:, 0] - origin[0]) / resolution).astype(int)
    r0 = np.floor((points[:, 1] - origin[1]) / resolution).astype(int)
    rr, cc = (r0[:, None] + dr[None]).ravel(), (c0[:, None] + dc[None]).ravel()
    ok = (rr >= 0) & (rr < shape[0]) & (cc >= 0) & (cc < shape[1])
    return rr[ok], cc[ok]
