"""Dynamic Window Approach local planner after ROS ``dwa_local_planner`` (Kinetic).

Each control cycle: the dynamic window is the velocities reachable within one period
(``1 / controller_frequency``) under the acceleration limits; ``vx_samples x vth_samples``
(plus zero) constant-velocity unicycle rollouts of ``sim_time`` are integrated exactly
(arcs) every ``sim_granularity`` metres / ``angular_sim_granularity`` radians. Samples
slower than ``min_trans_vel`` that also turn slower than ``min_rot`` are dropped (ROS). A
rollout is illegal if at any step the footprint outline (padded by ``footprint_padding``;
its cells looked up in a table, see :mod:`.footprint`) touches a lethal or unknown cell (ROS ``CostmapModel``) or, a
little stricter than ROS, the robot centre is on an inscribed cell. Legal rollouts are
scored like ROS, distances in metres::

    0.5 * path_bias * (d_path(end) + d_path(nose)) + 0.5 * goal_bias * (d_goal(end) +
    d_front_goal(nose)) + occdist_bias * max footprint cost along the rollout

where the nose is ``forward_point_distance`` ahead of the end pose, the goal is the last
point of the global path inside the local window and the front goal is that point moved
``forward_point_distance`` along the path's last direction (alignment is switched off
within ``forward_point_distance`` of the goal, as in ROS). Differences from ROS: the
nose's path distance is measured to the path extended to the front goal (otherwise a nose
passing the end of the path is penalised and the robot crawls into the goal); within
``min_trans_vel * sim_time`` of the goal slower samples are allowed (so it can stop on a
5 cm tolerance without circling); distances are Euclidean, not a grid BFS, so a path
through a new obstacle is not routed around here: the robot stops, reports ``blocked``
and the caller replans / recovers.

Within ``xy_goal_tolerance`` (latched) the robot stops and then rotates in place to the
goal yaw (ROS ``LatchedStopRotateController``); the rotation slows down to
``final_min_rot`` within 0.2 rad of the goal yaw (ROS's ``min_rot`` would overshoot a
tight yaw tolerance by up to ``min_rot / controller_frequency``) and the goal counts as
reached only once the rotation stopped inside the tolerance.

Default ``sim_time`` is 1.7 s, not the thesis's 4.0 s: with constant-velocity rollouts
and the max-over-rollout obstacle cost, 4 s arcs (2.4 m at 0.6 m/s) make the robot slow
down long before every table it passes and approach the goal slowly; in the synthetic
cafe the start-to-serving-table drive (14.3 m) took 55 s with 4.0 s and 40 s with 1.7 s
(same success, no contact). 1.7 s is the usual ROS choice and still looks ahead > 1 m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from .costmap import INSCRIBED, LETHAL, PHOEBE_FOOTPRINT, Costmap, circumscribed_radius, pad_polygon
from .footprint import outline_table


@dataclass
class DWAParams:
    max_vel_x: float = 0.6
    min_vel_x: float = 0.0  # 0: forward only
    max_rot: float = 2.0
    min_rot: float = 0.3  # minimum |w| of an in-place rotation
    final_min_rot: float = 0.05  # minimum |w| of the final rotation to the goal yaw (fine alignment)
    min_trans_vel: float = 0.1  # below this (and |w| < min_rot) a sample is "not moving" (ROS);
    # lowered to distance-to-goal / sim_time in the final approach
    acc_x: float = 2.0
    acc_theta: float = 4.0
    sim_time: float = 1.7
    sim_granularity: float = 0.025
    angular_sim_granularity: float = 0.1
    vx_samples: int = 20
    vth_samples: int = 40
    path_bias: float = 32.0
    goal_bias: float = 20.0
    occdist_bias: float = 0.55
    forward_point_distance: float = 0.325
    xy_goal_tolerance: float = 0.05
    yaw_goal_tolerance: float = 0.05
    controller_frequency: float = 10.0
    local_window: float = 5.0  # side of the rolling local costmap (path beyond it ignored)
    stopped_vel: float = 0.01  # |v| and |w| below these count as stopped
    footprint: np.ndarray = field(default_factory=lambda: PHOEBE_FOOTPRINT.copy())
    footprint_padding: float = 0.01  # ROS default: the outline is checked 1 cm further out
    personal_space: float = 0.45  # people (compute's ``people``): clearance below which a rollout costs
    people_hard_margin: float = 0.15  # ... below which (and closing in) it is illegal
    people_bias: float = 30.0  # ... weight of the personal-space cost


_EXT_STEPS = np.linspace(0.0, 1.0, 14)[1:, None]  # where the nose's path extension to the front goal is sampled
# circles covering PHOEBE_FOOTPRINT (x, y, r; base frame): the body and the two arm tips
FOOTPRINT_CIRCLES = np.array([[0.0, 0.0, 0.355], [0.045, 0.33, 0.17], [0.045, -0.33, 0.17]])


@dataclass
class Command:
    v: float
    w: float
    ok: bool
    reason: str
    goal_reached: bool = False
    blocked: bool = False
    score: float = math.inf
    trajectory: np.ndarray | None = None  # (n, 3) best rollout


def angle_diff(a, b):
    """a - b wrapped to [-pi, pi)."""
    return (np.asarray(a) - b + np.pi) % (2 * np.pi) - np.pi


def rollout(pose, v, w, times, dtype=np.float64) -> np.ndarray:
    """Exact unicycle poses ``(S, n, 3)`` for constant ``v, w`` (arrays ``(S,)``) at ``times``
    (straight lines for ``|w| < 1e-4``: off by < 0.1 mm over 2 s at 1 m/s, where the arc
    formula's cancellation in float32 would be worse)."""
    x0, y0, th0 = (dtype(c) for c in pose[:3])
    v, w, t = np.asarray(v, dtype)[:, None], np.asarray(w, dtype)[:, None], np.asarray(times, dtype)[None, :]
    th = th0 + w * t
    straight = np.abs(w[:, 0]) < 1e-4
    k = v / (np.where(straight[:, None], 1.0, w) if straight.any() else w)
    out = np.empty(th.shape + (3,), dtype=th.dtype)
    out[..., 0] = x0 + k * (np.sin(th) - np.sin(th0))
    out[..., 1] = y0 - k * (np.cos(th) - np.cos(th0))
    out[..., 2] = th
    if straight.any():  # (the arc formula is computed for these rows too, then overwritten)
        out[straight, :, 0] = x0 + v[straight] * t * np.cos(th0)
        out[straight, :, 1] = y0 + v[straight] * t * np.sin(th0)
    return out


class DWAPlanner:
    def __init__(self, params: DWAParams | None = None):
        self.p = params or DWAParams()
        self._footprint = pad_polygon(self.p.footprint, self.p.footprint_padding)
        self._r_circ = circumscribed_radius(self._footprint)
        self._latched_goal: tuple[float, float] | None = None
        self._dense: tuple | None = None  # (global path key, the path densified)
        self.people_circles = FOOTPRINT_CIRCLES  # the robot's shape the people terms measure from

    def carrying(self, circles: np.ndarray) -> None:
        """Add circles (x, y, r; base frame) covering what the robot carries to its shape in the
        people terms (a held tray reaching beyond the footprint keeps its distance from people too)."""
        self.people_circles = np.vstack([FOOTPRINT_CIRCLES, np.asarray(circles, float).reshape(-1, 3)])

    def reset(self) -> None:
        self._latched_goal = None

    @property
    def latched(self) -> bool:
        """True once the robot reached the goal position (stopping / rotating to the goal yaw)."""
        return self._latched_goal is not None

    # ---- costmap lookups ----------------------------------------------------------------
    def _prepare(self, cm: Costmap) -> dict:
        """Flat costs/distances padded with unknown (255 / 0 m): lookups need no bounds test."""
        cached = getattr(cm, "_dwa_prep", None)
        if cached is not None and cached[0] is cm.costs and cached[1] is cm.distance:
            return cached[2]  # the same costmap as last cycle (the navigator caches unchanged windows)
        table = outline_table(self._footprint, cm.resolution)
        pad = max(int(np.ceil((self._r_circ + 0.1) / cm.resolution)) + 2, table.reach + 1)
        H, W = cm.costs.shape
        costs = np.full((H + 2 * pad, W + 2 * pad), 255, dtype=np.uint8)  # (np.pad is ~10x slower)
        costs[pad:pad + H, pad:pad + W] = cm.costs
        dist = np.zeros(costs.shape, dtype=np.float32)
        dist[pad:pad + H, pad:pad + W] = cm.distance
        prep = {"pad": pad, "inv": 1.0 / cm.resolution, "ox": cm.origin[0], "oy": cm.origin[1],
                "shape": costs.shape, "costs": costs.ravel(), "dist": dist.ravel(),
                "near": self._r_circ + cm.inflation_radius + 2 * cm.resolution,
                "table": table, "offsets": table.flat_offsets(costs.shape[1])}
        cm._dwa_prep = (cm.costs, cm.distance, prep)
        return prep

    @staticmethod
    def _cells(prep: dict, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Fractional (column, row) coordinates in the padded grid."""
        inv = np.float32(prep["inv"])
        fx = (x - np.float32(prep["ox"])) * inv + np.float32(prep["pad"])
        fy = (y - np.float32(prep["oy"])) * inv + np.float32(prep["pad"])
        return fx, fy

    @classmethod
    def _flat(cls, prep: dict, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return cls._flat_of(prep, *cls._cells(prep, x, y))

    @staticmethod
    def _flat_of(prep: dict, fx: np.ndarray, fy: np.ndarray) -> np.ndarray:
        Hp, Wp = prep["shape"]
        c, r = fx.astype(np.int32), fy.astype(np.int32)
        np.minimum(np.maximum(c, 0, out=c), Wp - 1, out=c)  # (np.clip has a larger call overhead)
        np.minimum(np.maximum(r, 0, out=r), Hp - 1, out=r)
        return r * Wp + c

    def evaluate(self, poses: np.ndarray, cm: Costmap | dict) -> tuple[np.ndarray, np.ndarray]:
        """Per pose ``(..., 3)``: legal flag and footprint cost (max of the centre cell and
        the outline cells, from the outline table)."""
        prep = cm if isinstance(cm, dict) else self._prepare(cm)
        flat = poses.reshape(-1, 3).astype(np.float32)
        fx, fy = self._cells(prep, flat[:, 0], flat[:, 1])
        i = self._flat_of(prep, fx, fy)
        cost = prep["costs"].take(i).astype(np.int32)
        legal = cost < INSCRIBED
        near = np.flatnonzero(legal & (prep["dist"].take(i) <= prep["near"]))
        if len(near):  # legal centres are inside the window: the outline stays inside the padding
            rows = prep["table"].codes(fx[near], fy[near], flat[near, 2])
            j = prep["offsets"][rows] + i[near, None]
            oc = prep["costs"].take(j).max(axis=1).astype(np.int32)
            legal[near[oc >= LETHAL]] = False
            cost[near] = np.maximum(cost[near], oc)
        return legal.reshape(poses.shape[:-1]), cost.reshape(poses.shape[:-1])

    # ---- main entry ---------------------------------------------------------------------
    def compute(self, pose, velocity, global_path, costmap: Costmap, goal_yaw: float | None = None,
                people: np.ndarray | None = None) -> Command:
        """One control cycle. ``velocity = (v, w)`` is the robot's current velocity; ``people``
        ``(K, 5)`` (x, y, vx, vy, radius) are moving people, predicted at constant velocity
        over each rollout (:meth:`people_terms`)."""
        p = self.p
        pose = np.asarray(pose, dtype=float)
        v0, w0 = float(velocity[0]), float(velocity[1])
        path = np.asarray(global_path, dtype=float).reshape(-1, 2)
        if len(path) == 0:
            return Command(0.0, 0.0, False, "empty path")
        goal = path[-1]
        if self._latched_goal is not None and np.hypot(*(goal - self._latched_goal)) > 1e-6:
            self._latched_goal = None
        if self._latched_goal is not None or np.hypot(*(goal - pose[:2])) <= p.xy_goal_tolerance:
            self._latched_goal = (float(goal[0]), float(goal[1]))
            return self._at_goal(pose, v0, w0, costmap, goal_yaw)
        local = self._local_path(pose, path)
        dt = 1.0 / p.controller_frequency
        vlo, vhi = max(p.min_vel_x, v0 - p.acc_x * dt), min(p.max_vel_x, v0 + p.acc_x * dt)
        if people is not None and len(people):
            vhi = max(vlo, min(vhi, self.people_speed_cap(pose, people)))
        vs = np.linspace(vlo, vhi, p.vx_samples)
        wlo, whi = max(-p.max_rot, w0 - p.acc_theta * dt), min(p.max_rot, w0 + p.acc_theta * dt)
        ws = np.linspace(wlo, whi, p.vth_samples)
        if wlo <= 0.0 <= whi and not (ws == 0.0).any():
            ws = np.sort(np.append(ws, 0.0))
        V, Wv = np.tile(vs, len(ws)), np.repeat(ws, len(vs))  # (np.meshgrid order)
        # near the goal slower samples are allowed, so that one can stop on the goal
        min_v = min(p.min_trans_vel, max(0.01, float(np.hypot(*(goal - pose[:2]))) / p.sim_time))
        keep = (np.abs(V) >= min_v) | (np.abs(Wv) >= p.min_rot)
        V, Wv = V[keep], Wv[keep]
        if len(V) == 0:
            return Command(0.0, 0.0, False, "blocked: no velocity sample in the dynamic window", blocked=True)
        n = int(np.ceil(max(np.abs(V).max() * p.sim_time / p.sim_granularity,
                            np.abs(Wv).max() * p.sim_time / p.angular_sim_granularity, 1.0)))
        times = np.arange(1, n + 1) * (p.sim_time / n)
        traj = rollout(pose, V, Wv, times, np.float32)  # (float32: cm-level poses, half the cost)
        # Exact branch and bound: the obstacle term is >= 0, so candidates are checked in
        # order of their path + goal score and the search stops once none can win.
        prep = self._prepare(costmap)
        centre = prep["costs"].take(self._flat(prep, traj[..., 0], traj[..., 1]))
        centre_ok = (centre < INSCRIBED).all(axis=1)  # cheap first cut
        partial = np.full(len(V), math.inf)
        scored = np.flatnonzero(centre_ok)  # (the path and goal terms only where the centre is free)
        if len(scored):
            partial[scored] = self._score(pose, traj[scored], local)
        if people is not None and len(people):
            cost, illegal = self.people_terms(pose, traj, times, people)
            centre_ok &= ~illegal
            partial = np.where(centre_ok, partial + cost, math.inf)
        order = np.argsort(partial, kind="stable")[: int(centre_ok.sum())]
        best, best_i = math.inf, -1
        b, size = 0, 8  # batches grow (8, 16, 32, 64...): the winner is usually among the first few
        while b < len(order):
            idx = order[b : b + size]
            b, size = b + size, min(2 * size, 64)
            if partial[idx[0]] >= best:
                break
            legal, cost = self.evaluate(traj[idx], prep)
            full = np.where(legal.all(axis=1), partial[idx] + p.occdist_bias * cost.max(axis=1), math.inf)
            k = int(np.argmin(full))
            if full[k] < best:
                best, best_i = float(full[k]), int(idx[k])
        if best_i < 0:
            return Command(0.0, 0.0, False, "blocked: no valid trajectory", blocked=True)
        return Command(float(V[best_i]), float(Wv[best_i]), True, "following path", score=best,
                       trajectory=traj[best_i])

    def people_speed_cap(self, pose, people: np.ndarray) -> float:
        """The forward speed allowed with people ahead (robot frame x > 0): ``max_vel_x`` at a
        clearance of ``personal_space + 0.5`` m or more, falling linearly to a fifth of it at
        ``people_hard_margin`` (a polite robot slows down when it comes close to someone)."""
        p = self.p
        P = np.asarray(people, dtype=float)
        c, s = math.cos(pose[2]), math.sin(pose[2])
        ahead = c * (P[:, 0] - pose[0]) + s * (P[:, 1] - pose[1]) > 0.0
        if not ahead.any():
            return p.max_vel_x
        ox, oy, orad = self.people_circles.T
        cx, cy = pose[0] + c * ox - s * oy, pose[1] + s * ox + c * oy
        d = np.hypot(cx[None] - P[ahead, 0, None], cy[None] - P[ahead, 1, None]) - orad[None]
        clear = float((d.min(axis=1) - P[ahead, 4]).min())
        far = p.personal_space + 0.5
        f = np.clip((clear - p.people_hard_margin) / max(far - p.people_hard_margin, 1e-6), 0.0, 1.0)
        return p.max_vel_x * (0.2 + 0.8 * f)

    def people_terms(self, pose, traj: np.ndarray, times: np.ndarray, people: np.ndarray):
        """Per rollout: the personal-space cost and whether it is illegal. Each person moves at
        constant velocity; the clearance is from the person's circle to the footprint's covering
        circles (``people_circles``) at every ~0.2 s of the rollout. A rollout is illegal if it
        comes closer than ``people_hard_margin`` to a person and closer than the robot is now
        (moving away from someone already near stays allowed); else it costs
        ``people_bias * max_t (personal_space - clearance)+ / personal_space / (1 + t)``."""
        p = self.p
        P = np.asarray(people, dtype=float)
        reach = (p.max_vel_x + np.hypot(P[:, 2], P[:, 3])) * p.sim_time + p.personal_space + 1.0
        P = P[np.hypot(P[:, 0] - pose[0], P[:, 1] - pose[1]) < reach]
        S = traj.shape[0]
        if len(P) == 0 or p.personal_space <= 0 and p.people_hard_margin <= 0:
            return np.zeros(S), np.zeros(S, dtype=bool)
        k = max(1, int(round(0.2 / (times[1] - times[0]))) if len(times) > 1 else 1)
        idx = np.arange(k - 1, len(times), k)
        t = np.concatenate([[0.0], times[idx]])
        T = np.concatenate([np.broadcast_to(np.asarray(pose, np.float32)[None, None], (S, 1, 3)), traj[:, idx]], 1)
        c, s = np.cos(T[..., 2])[..., None], np.sin(T[..., 2])[..., None]
        ox, oy, orad = self.people_circles.T
        cx, cy = T[..., 0, None] + c * ox - s * oy, T[..., 1, None] + s * ox + c * oy  # (S, m, 3)
        px = P[:, 0][None] + P[:, 2][None] * t[:, None]  # (m, K)
        py = P[:, 1][None] + P[:, 3][None] * t[:, None]
        d = np.hypot(cx[..., None] - px[None, :, None, :], cy[..., None] - py[None, :, None, :])
        clear = (d - orad[None, None, :, None]).min(axis=2) - P[:, 4][None, None]  # (S, m, K)
        now = clear[0, 0]  # (K,) the clearance at the current pose
        illegal = (clear[:, 1:] < np.minimum(p.people_hard_margin, now - 0.02)[None, None]).any(axis=(1, 2))
        if p.personal_space > 0:
            intr = np.maximum(0.0, p.personal_space - clear[:, 1:].min(axis=2)) / p.personal_space
            cost = p.people_bias * (intr / (1.0 + t[None, 1:])).max(axis=1)
        else:
            cost = np.zeros(S)
        return cost, illegal

    def _local_path(self, pose, path: np.ndarray) -> np.ndarray:
        """The path densified to 2.5 cm, from the point nearest the robot up to where it
        first leaves the local window."""
        key = (path.shape, path.tobytes())
        if self._dense is not None and self._dense[0] == key:
            path = self._dense[1]  # the same global path as last cycle
        elif len(path) > 1:
            seg = np.diff(path, axis=0)
            m = np.maximum(1, np.ceil(np.hypot(*seg.T) / 0.025).astype(int))
            j = np.repeat(np.arange(len(seg)), m)
            f = (np.arange(m.sum()) - np.repeat(np.cumsum(m) - m, m)) / np.repeat(m, m)
            path = np.concatenate([path[j] + seg[j] * f[:, None], path[-1:]])
            self._dense = (key, path)
        i = int(np.argmin(np.hypot(*(path - pose[:2]).T)))
        rest = path[i:]
        out = np.flatnonzero((np.abs(rest - pose[:2]) > 0.5 * self.p.local_window).any(axis=1))
        return rest[: out[0]] if len(out) and out[0] > 0 else rest

    def _score(self, pose, traj, local) -> np.ndarray:
        """Path and goal terms of the score (the obstacle term is added by the caller)."""
        p = self.p
        end = traj[:, -1]
        nose = end[:, :2] + p.forward_point_distance * np.stack([np.cos(end[:, 2]), np.sin(end[:, 2])], -1)
        goal = local[-1]
        far = np.flatnonzero(np.hypot(*(local - goal).T) >= p.forward_point_distance)
        direction = goal - (local[far[-1]] if len(far) else pose[:2])  # over >= one nose length
        nrm = np.hypot(*direction)
        front_goal = goal + (p.forward_point_distance * direction / nrm if nrm > 1e-9 else 0.0)
        tree = cKDTree(local)
        align = np.hypot(*(goal - pose[:2])) > p.forward_point_distance
        if align:  # the nose's path is the local path extended to the front goal
            d, _ = tree.query(np.concatenate([end[:, :2], nose]))
            d_end, d_nose = d[: len(end)], d[len(end):]
            ext = goal + (front_goal - goal) * _EXT_STEPS
            dx, dy = nose[:, 0, None] - ext[None, :, 0], nose[:, 1, None] - ext[None, :, 1]
            d_ext = np.sqrt((dx * dx + dy * dy).min(axis=1))
            d_nose = np.minimum(d_nose, d_ext)
        else:
            d_end, _ = tree.query(end[:, :2])
            d_nose = 0.0
        g_end = np.hypot(*(end[:, :2] - goal).T)
        g_nose = np.hypot(*(nose - front_goal).T)
        return 0.5 * p.path_bias * (d_end + d_nose) + 0.5 * p.goal_bias * (g_end + g_nose)

    def _at_goal(self, pose, v0, w0, cm: Costmap, goal_yaw) -> Command:
        p = self.p
        dt = 1.0 / p.controller_frequency
        if abs(v0) > p.stopped_vel:  # stop first, within the acceleration limits
            v = math.copysign(max(0.0, abs(v0) - p.acc_x * dt), v0)
            w = math.copysign(max(0.0, abs(w0) - p.acc_theta * dt), w0)
            return self._checked(pose, v, w, cm, "stopping at the goal")
        if goal_yaw is None:
            return Command(0.0, 0.0, True, "goal reached", goal_reached=True)
        err = float(angle_diff(goal_yaw, pose[2]))
        if abs(err) <= p.yaw_goal_tolerance:
            if abs(w0) > p.stopped_vel:  # still turning: stop the rotation, then check again
                return Command(0.0, 0.0, True, "stopping the rotation")
            return Command(0.0, 0.0, True, "goal reached", goal_reached=True)
        # a velocity from which the robot stops within the remaining angle (the command is
        # ramped at acc_theta and held for one period), and that covers at most half of the
        # remaining error per period near the goal yaw, so it converges without overshoot
        w = min(p.max_rot, math.sqrt(2.0 * p.acc_theta * abs(err)), 0.5 * abs(err) / dt,
                abs(w0) + p.acc_theta * dt)
        w = max(w, min(p.min_rot, p.final_min_rot if abs(err) < 0.2 else p.min_rot))
        return self._checked(pose, 0.0, math.copysign(w, err), cm, "rotating to the goal yaw")

    def _checked(self, pose, v, w, cm, reason) -> Command:
        p = self.p
        n = max(2, int(np.ceil(abs(w) * (1.0 / p.controller_frequency) / 0.02)))
        traj = rollout(pose, [v], [w], np.linspace(0.0, 1.0 / p.controller_frequency, n))
        legal, _ = self.evaluate(traj, cm)
        if not legal.all():
            return Command(0.0, 0.0, False, f"blocked: {reason} would collide", blocked=True)
        return Command(v, w, True, reason, trajectory=traj[0])
