"""The spill model: the liquid in each cup as the equivalent mechanical model of its first
sloshing mode, driven by the cup's simulated motion (PyBullet has no fluids).

Model (Abramson, NASA SP-106, 1966, ch. 6; Ibrahim, *Liquid Sloshing Dynamics*, 2005,
ch. 1-2): in an upright cylinder of inner radius ``R`` filled to depth ``h`` the first
antisymmetric mode has

    omega^2 = (g * 1.841 / R) * tanh(1.841 * h / R)

(1.841: the first zero of J1'), and its viscous damping ratio for a clean wall
``zeta = 0.79 * sqrt(nu / (sqrt(g) * R^1.5))`` (Miles 1958, as in Ibrahim 2005 sec. 2.6;
water nu = 1e-6 m^2/s gives 0.5 % in a coffee cup). The free surface is taken as a plane of
slope ``s`` (a 2-vector, tan of its angle in the cup's frame) that follows the quasi-static
slope of the specific force as a damped oscillator of that frequency (the pendulum
analogue of the mode, as in slosh-suppression control, e.g. Feddema et al. 1997, Yano &
Terashima 2001):

    s'' + 2 zeta omega s' + omega^2 (s - s_eq) = 0,   s_eq = (f_x, f_y) / f_z,
    f = R_cup^T (a - g)  (the specific force in the cup's frame; at rest f = (0, 0, g))

so a still cup keeps a flat surface, a constant acceleration ``a`` tilts it to tan(theta) =
a/g, a tilted cup's surface stays level (s_eq = the tilt), and a sudden change overshoots
up to twice the quasi-static slope, then rings down. The surface at the wall rises to
``fill_height + R * |s|``; a **spill** is when it passes the rim (by more than the 0.5 mm a
meniscus holds; one event per crossing;
the ringing that follows is the same event until the surface has stayed 1 mm below the
rim for two periods of the mode).

``SpillModel`` is the pure core (numpy, one row per cup). ``SpillMonitor`` drives it from
the simulation after every physics step (``sim.post_step``; positions and velocities from
``sim/cups.py``, acceleration by differencing the velocity over the step) and tracks each
cup's slide on the tray (tray frame) and tipping (its axis tilted past its tipping angle
``atan(R / centre-of-mass height)``, or the cup off the tray).

``load_acceleration_limit`` is the quasi-static limit a carry respects: tan(theta) = a/g must
keep the surface below the rim with a margin, ``a_max = g * (rim - fill height) / R * safety``
(the issue's ``g * 2 (rim - fill) / D * safety``), the smallest over the cups.
"""

from __future__ import annotations

import math

import numpy as np

G = 9.81
NU_WATER = 1.0e-6
REARM_M = 0.001
MENISCUS_M = 0.0005  # surface tension holds a brim-full surface this far above the rim


def natural_frequency(radius: float, depth: float, g: float = G) -> float:
    """omega (rad/s) of the first sloshing mode of an upright cylinder (Abramson 1966)."""
    k = 1.841 / radius
    return math.sqrt(g * k * math.tanh(k * max(depth, 1e-4)))


def damping_ratio(radius: float, nu: float = NU_WATER, g: float = G) -> float:
    """Viscous damping ratio of the first mode (Miles 1958; deep fill)."""
    return 0.79 * math.sqrt(nu / (math.sqrt(g) * radius ** 1.5))


def inner_radius(cup) -> float:
    from waiter_cli.sim.cups import WALL  # a constant of the cup bodies (no simulator call)

    return max(cup.radius - WALL, 0.001)


def load_acceleration_limit(load, safety: float = 0.4) -> float:
    """The largest horizontal acceleration (m/s^2) that keeps every cup's quasi-static
    surface below its rim by the margin ``safety`` (inf without a load)."""
    if not load:
        return math.inf
    return min(G * max(c.height - c.fill_height, 0.0) / inner_radius(c) * safety for c in load)


class SpillModel:
    """The surface slopes of ``n`` cups (see the module docstring)."""

    def __init__(self, load, zeta: float | None = None):
        self.R = np.array([inner_radius(c) for c in load])
        self.fill = np.array([c.fill_height for c in load])
        self.rim = np.array([c.height for c in load])
        self.omega = np.array([natural_frequency(r, h) for r, h in zip(self.R, self.fill)])
        self.zeta = np.array([damping_ratio(r) if zeta is None else zeta for r in self.R])
        n = len(load)
        self.s = np.zeros((n, 2))
        self.ds = np.zeros((n, 2))
        self.spilling = np.zeros(n, bool)
        self.spills = np.zeros(n, int)
        self.min_margin = np.full(n, np.inf)  # smallest rim - surface at the wall (m)
        self.calm = np.zeros(n)  # seconds the surface has stayed REARM_M below the rim
        self.calm_s = 2 * 2 * np.pi / self.omega  # one event lasts until two calm periods of the mode

    def step(self, f_cup: np.ndarray, dt: float) -> None:
        """Advance by ``dt`` under the specific force ``f_cup`` (n, 3) in each cup's frame."""
        fz = np.maximum(f_cup[:, 2], 0.5)  # a cup in free fall: no meaningful surface (clipped)
        s_eq = f_cup[:, :2] / fz[:, None]
        w, z = self.omega[:, None], self.zeta[:, None]
        self.ds += dt * (-2 * z * w * self.ds - w * w * (self.s - s_eq))  # semi-implicit Euler
        self.s += dt * self.ds
        margin = self.rim - self.surface_at_wall()
        self.min_margin = np.minimum(self.min_margin, margin)
        new = (margin < -MENISCUS_M) & ~self.spilling
        self.spills += new
        self.calm = np.where(margin < REARM_M, 0.0, self.calm + dt)
        self.spilling = (self.spilling | new) & (self.calm < self.calm_s)

    def surface_at_wall(self) -> np.ndarray:
        return self.fill + self.R * np.linalg.norm(self.s, axis=1)

    def angle_deg(self) -> np.ndarray:
        """Each cup's surface angle to its own base (deg)."""
        return np.degrees(np.arctan(np.linalg.norm(self.s, axis=1)))


class SpillMonitor:
    """Drives a :class:`SpillModel` from the cups of ``sim`` after every physics step, and
    samples (every ``period_s``) the slosh angle, margin, slide and tilt for the artifacts."""

    def __init__(self, sim, zeta: float | None = None, period_s: float = 0.05, tip_off_m: float = 0.05):
        from waiter_cli.config.load import TRAY_INTERIOR
        from waiter_cli.sim.cups import centre_of_mass_z, cup_ids

        self.sim, self.load = sim, list(sim.load)
        self.ids = cup_ids(sim)
        self.tray_id = sim.tray_id  # the tray these cups stand on (a shift restocks the counter)
        self.com = [centre_of_mass_z(c) - c.height / 2 for c in self.load]
        self.model = SpillModel(self.load, zeta)
        self.tip_deg = np.array([math.degrees(math.atan2(c.radius, centre_of_mass_z(c))) for c in self.load])
        self.interior = TRAY_INTERIOR.get(sim.scenario.tray.model, TRAY_INTERIOR["tray1"])
        self.tip_off, self.period = tip_off_m, period_s
        self.t, self._next, self._v = 0.0, 0.0, None
        self.start_rel = None
        self.slide_max = np.zeros(len(self.ids))
        self.tilt_max = np.zeros(len(self.ids))
        self.tipped = np.zeros(len(self.ids), bool)
        self.samples: dict[str, list] = {"t": [], "slosh_deg": [], "margin_mm": [], "slide_mm": [], "tilt_deg": []}
        self.clock = None  # callable giving trial time (s) for the samples; None: the monitor's own

    def attach(self) -> SpillMonitor:
        self.sim.post_step["spill"] = self.update
        return self

    def detach(self) -> None:
        self.sim.post_step.pop("spill", None)

    def update(self) -> None:
        from waiter_cli.sim.cups import cup_tilt_deg, read_cups, tray_relative

        sim = self.sim
        dt = float(sim.dt)  # this physics step's (SimWorld.step)
        pos, rot, vel = read_cups(sim.client, self.ids, self.com)
        self.t += dt
        if self._v is None:
            self._v = vel
            self.start_rel = tray_relative(sim.body_pose(self.tray_id), pos)
            return
        a = (vel - self._v) / dt
        self._v = vel
        f_world = a + np.array([0.0, 0.0, G])
        f_cup = np.einsum("nji,nj->ni", rot, f_world)  # R^T f per cup
        self.model.step(f_cup, dt)
        if self.t + 1e-9 >= self._next:
            self._next = self.t + self.period
            self._score(pos, rot, cup_tilt_deg(rot))

    def _score(self, pos, rot, tilt) -> None:
        from waiter_cli.sim.cups import tray_relative

        rel = tray_relative(self.sim.body_pose(self.tray_id), pos)
        slide = np.linalg.norm(rel[:, :2] - self.start_rel[:, :2], axis=1)
        self.slide_max = np.maximum(self.slide_max, slide)
        self.tilt_max = np.maximum(self.tilt_max, tilt)
        hx, hy, _ = self.interior
        off = (np.abs(rel[:, 2] - self.start_rel[:, 2]) > self.tip_off) | (np.abs(rel[:, 0]) > hx + 0.02) | \
            (np.abs(rel[:, 1]) > hy + 0.02)
        self.tipped |= (tilt > self.tip_deg) | off
        s = self.samples
        s["t"].append(round(self.clock() if self.clock else self.t, 3))
        s["slosh_deg"].append(float(np.max(self.model.angle_deg())))
        s["margin_mm"].append(float(1000 * np.min(self.model.rim - self.model.surface_at_wall())))
        s["slide_mm"].append(float(1000 * np.max(slide)))
        s["tilt_deg"].append(float(np.max(tilt)))

    def metrics(self) -> dict:
        m = self.model
        return {"cups": len(self.ids), "spills": int(m.spills.sum()), "cups_tipped": int(self.tipped.sum()),
                "cup_slide_max_mm": round(float(1000 * self.slide_max.max()), 1) if len(self.ids) else 0.0,
                "cup_tilt_max_deg": round(float(self.tilt_max.max()), 2) if len(self.ids) else 0.0,
                "slosh_max_deg": round(float(max(self.samples["slosh_deg"], default=0.0)), 2),
                "spill_margin_min_mm": round(float(1000 * m.min_margin.min()), 1) if len(self.ids) else 0.0}


EMPTY_METRICS = {"cups": 0, "spills": 0, "cups_tipped": 0, "cup_slide_max_mm": 0.0, "cup_tilt_max_deg": 0.0,
                 "slosh_max_deg": 0.0, "spill_margin_min_mm": float("nan")}


def drink_limits(p, load):
    """(params with the carry's accelerations capped by the load, the linear limit used):
    the navigator's ``acc_x`` (also the straight drives' ramp) at most
    :func:`load_acceleration_limit`, its ``acc_theta`` at most that over ``drinks.lever_m``;
    unchanged without a load or with ``drinks.limits`` off."""
    a = load_acceleration_limit(load, p.drinks.safety)
    if not load or not p.drinks.limits:
        return p, float(p.nav.acc_x)
    acc_x, acc_theta = min(p.nav.acc_x, a), min(p.nav.acc_theta, a / p.drinks.lever_m)
    hz = p.nav.controller_hz  # DWA's smallest samples stay reachable from rest within one period
    nav = p.nav.model_copy(update={"acc_x": acc_x, "acc_theta": acc_theta,
                                   "min_trans_vel": min(p.nav.min_trans_vel, acc_x / hz),
                                   "min_rot": min(p.nav.min_rot, acc_theta / hz)})
    return p.model_copy(update={"nav": nav}), float(nav.acc_x)
