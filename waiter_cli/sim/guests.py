"""Guests who walk: people in the world, moved kinematically by a social force model.

Each guest is a mass-0 cylinder (``Guests.radius`` x ``Guests.height``, human size by
default: 0.25 m x 1.7 m), so the LiDAR's rays and the depth camera see it and PyBullet
reports its contacts with the robot; it is moved with ``resetBasePositionAndOrientation``
from a pre-step hook of the :class:`~waiter_cli.sim.world.SimWorld` (``pre_step["guests"]``),
so whoever steps the physics (the navigator's control loop) moves the people too. The model
is updated every ``UPDATE_S`` of simulated time (the hook reads the client's time step,
which the navigator changes while driving).

Behaviour: the social force model of Helbing & Molnar (1995), "Social force model for
pedestrian dynamics", Phys. Rev. E 51, 4282, in its circular form (Helbing, Farkas & Vicsek
2000): the acceleration of guest i is

    (v0_i e_i - v_i) / tau                                   (driving to the next waypoint)
  + sum_j A exp((r_i + r_j - d_ij) / B) n_ij w(phi_ij)       (other guests; anisotropy w)
  + A_r exp((r_i - d_ir) / B_r) n_ir w(phi_ir)               (the robot as an agent)
  + U0 / R exp(-(d_iW - r_i) / R) n_iW                       (furniture, walls, the robot's body)

with w(phi) = lam + (1 - lam) (1 + cos phi) / 2 (people react less to what is behind them),
d_ir, d_iW from the guest's centre to the robot's outline (its footprint, with what it carries:
``held``) and to the furniture, speeds capped at 1.3 v0. Parameters: tau 0.5 s, A 2.1 m/s^2,
B 0.3 m, lam 0.35 (HM95's V0 = 2.1 m^2/s^2, sigma = 0.3 m); the robot as an agent A_r 2.66
m/s^2, B_r 0.79 m, lam_r 0.59 (the person-robot interaction fitted by Ferrer, Garrell &
Sanfeliu 2013, "Robot companion: a social-force based approach with human awareness-navigation
in crowded environments", IROS); obstacles U0 10 m^2/s^2, R 0.2 m (HM95's border potential;
the robot's body is one as much as a table is, so nobody brushes past the robot closer than
past a table's edge). A repulsion from someone ahead also pushes sideways (``SIDESTEP`` of its
magnitude, to the side the guest's goal lies on, else right), so two people walking at each
other, or at the robot, pass instead of standing nose to nose (the circular model's deadlock).
Within ``YIELD_M`` of the robot a guest does not walk further towards it, nor does its own
step take it closer (a contact is the robot driving into someone). Overlapping guests are
pushed apart. A guest walks its route's waypoints in order (next within 0.3 m, or when it got
no 0.3 m nearer in 4 s: blocked, it changes its mind), then starts again. The guests react to
the robot's true pose (they are part of the simulated world, not of the navigation stack).

Randomness: only the ``rng`` given (the trial's ``guests`` stream): random guests' starts,
routes and speeds (``Guests.count``), drawn in a fixed order; the dynamics are deterministic.

Scoring (ground truth, read by the campaign only): ``tracks`` (every guest's position at each
update), ``min_clearance`` and ``intrusion_s`` (the robot's footprint against the guests'
cylinders, ``INTRUSION_M``), ``min_approach`` (the smallest clearance while the robot itself
moved towards that guest faster than ``APPROACH_V``: what the robot, not the guests, made),
``contacts`` (PyBullet contact episodes robot-guest, or with what the robot carries).
"""

from __future__ import annotations

import math

import numpy as np
import pybullet as p

UPDATE_S = 0.1  # model update period (s of simulated time; the LiDAR scans at 5 Hz)
INTRUSION_M = 0.45  # personal space: time with a guest closer than this to the footprint is intrusion
TAU, A, B, LAM = 0.5, 2.1, 0.3, 0.35
A_ROBOT, B_ROBOT, LAM_ROBOT = 2.66, 0.79, 0.59
SIDESTEP = 0.5
YIELD_M = 0.15  # a guest this close to the robot does not walk further towards it
APPROACH_V = 0.05  # m/s: the robot drives towards a guest (its own velocity's component)
STUCK_M, STUCK_S = 0.3, 4.0  # a guest not 0.3 m nearer its waypoint for 4 s walks to the next one
U0, R_OBST = 10.0, 0.2
WAYPOINT_REACHED = 0.3
FIELD_RES = 0.05  # m: the furniture's distance field the guests look up
GUEST_RGBA = (0.85, 0.45, 0.2, 1.0)


def obstacles_of(world) -> tuple[np.ndarray, np.ndarray, tuple]:
    """The world's furniture as circles ``(n, 3)`` (x, y, r) and rectangles ``(m, 5)``
    (x, y, half x, half y, yaw), and the interior bounds ((x0, x1), (y0, y1))."""
    from waiter_cli.config.world import Box, Cylinder, Table

    circles, rects = [], []
    for o in world.objects:
        if isinstance(o, Table):
            tt = world.table_types[o.type]
            if tt.top == "round":
                circles.append((o.pose.x, o.pose.y, tt.top_size[0] / 2))
            else:
                rects.append((o.pose.x, o.pose.y, tt.top_size[0] / 2, tt.top_size[1] / 2, o.pose.yaw))
        elif isinstance(o, Box):
            rects.append((o.pose.x, o.pose.y, o.size[0] / 2, o.size[1] / 2, o.pose.yaw))
        elif isinstance(o, Cylinder):
            circles.append((o.pose.x, o.pose.y, o.radius))
    return (np.array(circles, float).reshape(-1, 3), np.array(rects, float).reshape(-1, 5),
            (tuple(world.interior.x), tuple(world.interior.y)))


def obstacle_distance(pts: np.ndarray, circles, rects, bounds) -> tuple[np.ndarray, np.ndarray]:
    """Distance ``(N,)`` from each point to the nearest furniture surface or wall, and the
    unit vector ``(N, 2)`` pointing from it to the point."""
    pts = np.atleast_2d(pts)
    cands_d, cands_n = [], []
    if len(circles):
        dv = pts[:, None, :] - circles[None, :, :2]
        r = np.hypot(dv[..., 0], dv[..., 1])
        cands_d.append(r - circles[None, :, 2])
        cands_n.append(dv / np.maximum(r, 1e-9)[..., None])
    if len(rects):
        c, s = np.cos(rects[:, 4]), np.sin(rects[:, 4])
        dx, dy = pts[:, None, 0] - rects[None, :, 0], pts[:, None, 1] - rects[None, :, 1]
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        qx, qy = np.clip(lx, -rects[:, 2], rects[:, 2]), np.clip(ly, -rects[:, 3], rects[:, 3])
        ex, ey = lx - qx, ly - qy
        d = np.hypot(ex, ey)
        nx, ny = ex / np.maximum(d, 1e-9), ey / np.maximum(d, 1e-9)
        cands_d.append(d)
        cands_n.append(np.stack([c * nx - s * ny, s * nx + c * ny], -1))
    (x0, x1), (y0, y1) = bounds
    walls_d = np.stack([pts[:, 0] - x0, x1 - pts[:, 0], pts[:, 1] - y0, y1 - pts[:, 1]], -1)
    walls_n = np.broadcast_to(np.array([[1.0, 0], [-1, 0], [0, 1], [0, -1]]), (len(pts), 4, 2))
    cands_d.append(walls_d)
    cands_n.append(walls_n)
    d, n = np.concatenate(cands_d, axis=1), np.concatenate(cands_n, axis=1)
    k = np.argmin(d, axis=1)
    return d[np.arange(len(pts)), k], n[np.arange(len(pts)), k]


def polygon_distance(pts: np.ndarray, poly: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance from points ``(N, 2)`` to a convex polygon's outline (0 inside) and the unit
    vector from the polygon to each point."""
    a = poly
    ab = np.concatenate([poly[1:], poly[:1]]) - a
    t = np.clip(((pts[:, None, :] - a[None]) * ab[None]).sum(-1) / (ab ** 2).sum(-1)[None], 0.0, 1.0)
    q = a[None] + t[..., None] * ab[None]
    dv = pts[:, None, :] - q
    d = np.hypot(dv[..., 0], dv[..., 1])
    k = np.argmin(d, axis=1)
    i = np.arange(len(pts))
    dist, vec = d[i, k], dv[i, k]
    cross = ab[None, :, 0] * (pts[:, None, 1] - a[None, :, 1]) - ab[None, :, 1] * (pts[:, None, 0] - a[None, :, 0])
    inside = (cross >= 0).all(axis=1) | (cross <= 0).all(axis=1)
    dist = np.where(inside, 0.0, dist)
    vec = np.where(inside[:, None], pts - poly.mean(axis=0), vec)  # inside: away from the centre
    return dist, vec / np.maximum(np.hypot(vec[:, 0], vec[:, 1]), 1e-9)[:, None]


def random_guests(setup, world, rng: np.random.Generator, avoid=()) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """``setup.count`` random guests on the free floor of ``world``: (start, route (k, 2), speed)
    each; starts and waypoints ``setup.clearance`` from the ``avoid`` points, legs clear of the
    furniture by the radius + 0.25 m (rejection sampling, a fixed number of draws per attempt)."""
    circles, rects, bounds = obstacles_of(world)
    (x0, x1), (y0, y1) = bounds
    margin = setup.radius + 0.25
    avoid = np.array([a[:2] for a in avoid], float).reshape(-1, 2)

    def free(pts) -> np.ndarray:
        d, _ = obstacle_distance(pts, circles, rects, bounds)
        ok = d > margin
        if len(avoid):
            ok &= (np.hypot(*(pts[:, None, :] - avoid[None]).transpose(2, 0, 1)) > setup.clearance).all(axis=1)
        return ok

    def leg_clear(a, b) -> bool:
        n = max(2, int(math.ceil(np.hypot(*(b - a)) / 0.1)))
        seg = a + np.linspace(0, 1, n)[:, None] * (b - a)
        d, _ = obstacle_distance(seg, circles, rects, bounds)
        return bool((d > margin).all())

    def draw() -> np.ndarray:
        for _ in range(200):
            q = np.array([rng.uniform(x0, x1), rng.uniform(y0, y1)])
            if free(q[None])[0]:
                return q
        raise RuntimeError("guests: no free floor found for a random guest")

    out = []
    for _ in range(setup.count):
        start = draw()
        route, prev = [], start
        for _ in range(setup.waypoints):
            for _ in range(50):
                q = draw()
                if np.hypot(*(q - prev)) > 2.0 and leg_clear(prev, q):
                    break
            route.append(q)
            prev = q
        out.append((start, np.array(route), float(rng.uniform(*setup.speed))))
    return out


class GuestCrowd:
    def __init__(self, sim, setup, rng: np.random.Generator, robot_outline: np.ndarray, avoid=()):
        """People of ``setup`` (a :class:`~waiter_cli.config.scenario.Guests`) in ``sim``;
        ``robot_outline``: the robot's footprint (base frame) the guests keep away from and the
        clearance is scored against; ``avoid``: points random guests keep away from. Registers
        ``sim.pre_step["guests"]``; the bodies are ``guest_0``... in ``sim.bodies``."""
        self.sim, self.setup, self.client = sim, setup, sim.client
        self.outline = np.asarray(robot_outline, float)
        self.circles, self.rects, self.bounds = obstacles_of(sim.world)
        self._field = self._obstacle_field()
        given = [(np.array([g.start.x, g.start.y]), np.array([[w.x, w.y] for w in g.route]), g.speed)
                 for g in setup.people]
        people = given + random_guests(setup, sim.world, rng, avoid)
        self.n = len(people)
        self.pos = np.array([g[0] for g in people], float).reshape(-1, 2)
        self.routes = [g[1] for g in people]
        self.v0 = np.array([g[2] for g in people], float)
        self.vel = np.zeros_like(self.pos)
        self.target = np.zeros(self.n, dtype=int)
        self._best = np.full(self.n, math.inf)  # closest to the current waypoint so far
        self._since = np.zeros(self.n)  # when that last improved by STUCK_M
        r, h = setup.radius, setup.height
        col = p.createCollisionShape(p.GEOM_CYLINDER, radius=r, height=h, physicsClientId=self.client)
        vis = p.createVisualShape(p.GEOM_CYLINDER, radius=r, length=h, rgbaColor=list(GUEST_RGBA),
                                  physicsClientId=self.client)
        self.bodies = []
        for i in range(self.n):
            b = p.createMultiBody(0.0, col, vis, basePosition=[*self.pos[i], h / 2], physicsClientId=self.client)
            self.bodies.append(b)
            sim.bodies[f"guest_{i}"] = b
            sim.names[b] = f"guest_{i}"
        self.t = 0.0
        self._acc = 0.0
        self.tracks: list[np.ndarray] = [self.pos.copy()]
        self.times: list[float] = [0.0]
        self.robot_track: list[tuple[float, float, float]] = [tuple(sim.robot.base_pose())]
        self.min_clearance = math.inf
        self.min_approach = math.inf  # the closest the robot itself drove up to a guest
        self.intrusion_s = 0.0
        self.contacts = 0
        self._touching: set[int] = set()
        self.contact_with: list[str] = []
        self.held = lambda: ()  # what the robot carries now: (body, outline (k, 2) in its frame) pairs
        sim.pre_step["guests"] = self._hook

    def _obstacle_field(self, res: float = FIELD_RES):
        """Distance and direction to the nearest furniture or wall at every ``res`` cell of the
        interior, computed once (:func:`obstacle_distance` at the cell centres)."""
        (x0, x1), (y0, y1) = self.bounds
        xs, ys = np.arange(x0, x1 + res, res), np.arange(y0, y1 + res, res)
        X, Y = np.meshgrid(xs, ys)
        d, n = obstacle_distance(np.stack([X.ravel(), Y.ravel()], -1), self.circles, self.rects, self.bounds)
        return (x0, y0, res, d.reshape(X.shape), n.reshape(X.shape + (2,)))

    def obstacles_near(self, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Distance and unit vector from the nearest furniture or wall (looked up in the field)."""
        x0, y0, res, d, n = self._field
        c = np.clip(np.rint((pts[:, 0] - x0) / res).astype(int), 0, d.shape[1] - 1)
        r = np.clip(np.rint((pts[:, 1] - y0) / res).astype(int), 0, d.shape[0] - 1)
        return d[r, c], n[r, c]

    # ------------------------------------------------------------------ stepping
    def _hook(self) -> None:
        self._acc += self.sim.dt  # this physics step's (SimWorld.step)
        if self._acc >= UPDATE_S - 1e-9:
            self.update(self._acc)
            self._acc = 0.0

    def robot_pose(self) -> tuple[float, float, float]:
        return tuple(self.sim.robot.base_pose())

    def _robot_outline_world(self, pose) -> np.ndarray:
        """The footprint at ``pose``; with what it carries (``held``): the convex hull of both."""
        c, s = math.cos(pose[2]), math.sin(pose[2])
        pts = self.outline @ np.array([[c, s], [-s, c]]) + np.array(pose[:2])
        for body, local in self.held():
            (x, y, _), q = p.getBasePositionAndOrientation(body, physicsClientId=self.client)
            c, s = math.cos(yaw := p.getEulerFromQuaternion(q)[2]), math.sin(yaw)
            pts = np.vstack([pts, np.asarray(local, float) @ np.array([[c, s], [-s, c]]) + (x, y)])
        if len(pts) == len(self.outline):
            return pts
        from scipy.spatial import ConvexHull

        return pts[ConvexHull(pts).vertices]  # counter-clockwise

    def forces(self, d_r: np.ndarray, n_r: np.ndarray) -> np.ndarray:
        """The social force (acceleration) on every guest; ``d_r``, ``n_r``: each guest's
        centre distance to the robot's footprint and the unit vector from it."""
        r = self.setup.radius
        goals = np.array([route[k] for route, k in zip(self.routes, self.target)]).reshape(-1, 2)
        to_goal = goals - self.pos
        dist = np.hypot(*to_goal.T)
        e = to_goal / np.maximum(dist, 1e-9)[:, None]
        f = (self.v0[:, None] * e - self.vel) / TAU
        speed = np.hypot(*self.vel.T)
        heading = np.where(speed[:, None] > 0.05, self.vel / np.maximum(speed, 1e-9)[:, None], e)

        def repulsion(mag, n, lam):
            """mag (N, M), n (N, M, 2) unit vectors from the others to the guests: the weighted
            repulsion plus the sidestep from those ahead, summed over the others."""
            cos_phi = -(heading[:, None, :] * n).sum(-1)
            mag = mag * (lam + (1 - lam) * (1 + cos_phi) / 2)
            side = np.stack([n[..., 1], -n[..., 0]], -1)  # n turned clockwise
            goal_side = np.sign((side * e[:, None, :]).sum(-1))
            side = side * np.where(goal_side == 0, 1.0, goal_side)[..., None]
            ahead = np.maximum(cos_phi, 0.0)
            return ((mag[..., None] * (n + SIDESTEP * ahead[..., None] * side)).sum(axis=1))

        if self.n > 1:
            dv = self.pos[:, None, :] - self.pos[None]
            d = np.hypot(dv[..., 0], dv[..., 1])
            np.fill_diagonal(d, np.inf)
            n = dv / np.maximum(d, 1e-9)[..., None]
            f += repulsion(A * np.exp((2 * r - d) / B), n, LAM)
        f += repulsion((A_ROBOT * np.exp((r - d_r) / B_ROBOT))[:, None], n_r[:, None, :], LAM_ROBOT)
        f += (U0 / R_OBST * np.exp(-(d_r - r) / R_OBST))[:, None] * n_r  # the robot's body: an obstacle too
        d_o, n_o = self.obstacles_near(self.pos)
        f += (U0 / R_OBST * np.exp(-(d_o - r) / R_OBST))[:, None] * n_o
        return f

    def update(self, dt: float) -> None:
        """Advance the model by ``dt``, move the bodies, record what scoring needs."""
        if self.n == 0:
            return
        pose = self.robot_pose()
        outline = self._robot_outline_world(pose)
        d_r, n_r = polygon_distance(self.pos, outline)
        acc = self.forces(d_r, n_r)
        self.vel = self.vel + acc * dt
        speed = np.hypot(*self.vel.T)
        cap = 1.3 * self.v0
        self.vel *= np.minimum(1.0, cap / np.maximum(speed, 1e-9))[:, None]
        self.vel = self._not_into_robot(self.vel, d_r, n_r)
        self.pos, d_now = self._kept_off_robot(self.pos, self._separated(self.pos + self.vel * dt), outline, d_r, n_r)
        for i in range(self.n):
            d = float(np.hypot(*(self.routes[i][self.target[i]] - self.pos[i])))
            if d < self._best[i] - STUCK_M:
                self._best[i], self._since[i] = d, self.t
            if d < WAYPOINT_REACHED or self.t - self._since[i] > STUCK_S:  # reached, or blocked: go on
                self.target[i] = (self.target[i] + 1) % len(self.routes[i])
                self._best[i], self._since[i] = math.inf, self.t
            p.resetBasePositionAndOrientation(self.bodies[i], [*self.pos[i], self.setup.height / 2], [0, 0, 0, 1],
                                              physicsClientId=self.client)
        self.t += dt
        self.tracks.append(self.pos.copy())
        self.times.append(self.t)
        self.robot_track.append(pose)
        clear = d_now - self.setup.radius
        m = float(clear.min())
        self.min_clearance = min(self.min_clearance, m)
        prev = self.robot_track[-2]
        rv = np.array([pose[0] - prev[0], pose[1] - prev[1]]) / dt  # the robot's own velocity
        to = self.pos - np.array(pose[:2])
        closing = (to @ rv) / np.maximum(np.hypot(*to.T), 1e-9) > APPROACH_V
        if closing.any():
            self.min_approach = min(self.min_approach, float(clear[closing].min()))
        if m < INTRUSION_M:
            self.intrusion_s += dt
        self._count_contacts()

    def _not_into_robot(self, vel: np.ndarray, d: np.ndarray, n: np.ndarray) -> np.ndarray:
        """A guest within ``YIELD_M`` of the robot does not walk further towards it (the velocity
        component towards the outline is removed); a robot that drives into a guest still touches them."""
        near = d - self.setup.radius < YIELD_M
        towards = np.minimum(0.0, (vel * n).sum(-1))  # negative: towards the robot
        return vel - np.where(near, towards, 0.0)[:, None] * n

    def _kept_off_robot(self, old, new, outline, d_old, n_old) -> tuple[np.ndarray, np.ndarray]:
        """No guest's own step takes it closer than ``YIELD_M`` to the robot as it stands now: it slides
        along the outline, or is not taken. Returns the positions and their distances to the outline."""
        r = self.setup.radius
        d_new, _ = polygon_distance(new, outline)
        bad = (d_new - r < YIELD_M) & (d_new < d_old)
        if not bad.any():
            return new, d_new
        step = new - old
        slide = old + step - np.minimum(0.0, (step * n_old).sum(-1))[:, None] * n_old
        d_slide, _ = polygon_distance(slide, outline)
        ok = (d_slide - r >= YIELD_M) | (d_slide >= d_old)
        pos = np.where(bad[:, None], np.where(ok[:, None], slide, old), new)
        return pos, np.where(bad, np.where(ok, d_slide, d_old), d_new)

    def _separated(self, pos: np.ndarray) -> np.ndarray:
        """Overlapping guests pushed apart symmetrically (a position projection, three passes)."""
        r2 = 2 * self.setup.radius
        for _ in range(3):
            dv = pos[:, None, :] - pos[None]
            d = np.hypot(dv[..., 0], dv[..., 1])
            np.fill_diagonal(d, np.inf)
            over = np.maximum(0.0, r2 - d)
            if not over.any():
                break
            n = dv / np.maximum(d, 1e-9)[..., None]
            pos = pos + 0.5 * (over[..., None] * n).sum(axis=1)
        return pos

    def clearances(self, robot_pose) -> np.ndarray:
        """Each guest's cylinder to the robot's footprint (m; negative: overlapping)."""
        d, _ = polygon_distance(self.pos, self._robot_outline_world(robot_pose))
        return d - self.setup.radius

    def _count_contacts(self) -> None:
        """Contact episodes of a guest with the robot or what it carries (``held``)."""
        touching_now = {c[2] for b in (self.sim.robot.body, *(h for h, _ in self.held()))
                        for c in p.getContactPoints(bodyA=b, physicsClientId=self.client)}
        for i, b in enumerate(self.bodies):
            touching = b in touching_now
            if touching and i not in self._touching:
                self.contacts += 1
                if f"guest_{i}" not in self.contact_with:
                    self.contact_with.append(f"guest_{i}")
            (self._touching.add if touching else self._touching.discard)(i)

    def detach(self) -> None:
        self.sim.pre_step.pop("guests", None)

    def track_array(self, every: int = 2) -> np.ndarray:
        """(T, n, 2) guest positions every ``every`` updates (for plots)."""
        return np.array(self.tracks[::every], dtype=np.float32).reshape(len(self.tracks[::every]), self.n, 2)
