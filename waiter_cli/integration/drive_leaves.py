"""The leaves that move the base: GoToTrayTable, MoveBack, GoToTable.

A table's stance comes from the map (:func:`.geometry.stances`; at the place table the base
is checked in 3D by the planning scene, as the pick's stance search does); the navigator
(:class:`waiter_cli.navigation.navigator.Navigator`, its own localisation from the believed
start; its own physics without the tray, ``carry.drive_timestep`` and
``carry.solver_iterations`` with it) drives to the pre-stance ``carry.back_m`` behind it,
and a slow straight drive (:func:`.motion.straight`, odometry) covers the rest, where the
navigator's inflated costmap would not let the base come that close to a table. While the tray is carried (MoveBack to
the end of GoToTable) the :class:`.motion.CarryMonitor` samples it; the held tray against
the robot is no collision, against anything else it is. The believed base pose (blackboard
``base_belief``) is the navigator's estimate composed with the odometry of straight drives.
"""

from __future__ import annotations

import numpy as np
from py_trees.common import Access

from waiter_cli.manipulation.stance import compose
from waiter_cli.skills import Failure

from .geometry import stances
from .leaves import SkillLeaf, Trial
from .motion import CarryMonitor, straight
from .place_stance import PlaceSearch, place_stances


def _navigate(leaf: SkillLeaf, goal, belief, held=(), tray_in_base=None):
    """Navigator from ``belief`` to ``goal`` (both in the world's frame, where the tables and the
    planning scene are); (estimate, None) or (None, Failure). The navigator works in the map's
    own frame: the poses go onto the map and the estimate comes back through the map's
    drawing (``MapFrame.content``), so the map's registration error reaches the pick and the
    place, as a semantic layer drawn on a real map would."""
    from waiter_cli.navigation.mapframe import MapFrame
    from waiter_cli.navigation.navigator import Navigator, driven_length
    from waiter_cli.navigation.skill import nav_failure

    t = leaf.trial
    rngs = {k: t.ctx.rng(f"{k}/{leaf.name}") for k in ("lidar", "camera", "odometry", "pf")}
    nav = t.p.nav
    if held:  # carrying: the camera where LookUp pointed it (the held tray out of its view), the carry's physics
        c = t.p.carry
        nav = nav.model_copy(update={"ptu_pan": t.p.look_up.pan, "ptu_tilt": t.p.look_up.tilt,
                                     "drive_timestep": c.drive_timestep, "solver_iterations": c.solver_iterations})
    frame = t.map_frame or MapFrame()  # the world's poses (tables, the belief) placed on the map by its drawing
    navigator = Navigator(t.sim, t.grid, nav, rngs, frame.to_map(belief, "content"), held=held, surface=t.map_surface)
    if held and tray_in_base is not None:  # people keep their distance from the carried tray too
        navigator.dwa.carrying(tray_circles(t, tray_in_base))
    res = navigator.go_to(frame.to_map(goal, "content"))
    t.nav_events += [(round(t.clock + s, 2), leaf.name, what) for s, what in res.events]
    t.phase("drive", res.sim_s)
    t.collided(res.collisions, res.collided_with)
    m = t.metrics
    m["nav_time_s"] = round(m.get("nav_time_s", 0.0) + res.sim_s, 2)
    m["path_length_m"] = round(m.get("path_length_m", 0.0) + driven_length(res.driven), 3)
    m["replans"] = m.get("replans", 0) + res.replans
    m["recoveries"] = m.get("recoveries", 0) + res.recoveries
    if navigator.tracker is not None:  # people (issue 29)
        m["waits"], m["people_tracked"] = m.get("waits", 0) + res.waits, m.get("people_tracked", 0) + res.people_tracks
    if not held:
        t.driven += [(float(x), float(y), float("nan")) for x, y, _ in res.driven]
    fail = nav_failure(res)
    if fail is not None:  # where it believes it stopped, for a retry (the shift's)
        t.lost_belief = frame.to_world(res.estimate, "content") if res.estimate is not None else None
        return None, fail
    return frame.to_world(res.estimate, "content"), None


def _straight(leaf: SkillLeaf, belief, held=(), **kw):
    t = leaf.trial
    s = straight(t.sim, t.ctx.rng(f"odometry/{leaf.name}"), acc=t.p.nav.acc_x, held=held, **kw)
    t.phase("drive", s.sim_s)
    t.collided(s.collisions, s.collided_with)
    t.metrics["path_length_m"] = round(t.metrics.get("path_length_m", 0.0) + abs(s.travelled_m), 3)
    if not held:
        t.driven += [(x, y, float("nan")) for x, y, _ in s.truth]
    belief = compose(belief, *s.odom_delta)
    if s.collisions:
        return belief, Failure("collision", f"{s.collisions} contact(s) with {','.join(s.collided_with)}")
    return belief, None


class GoToTrayTable(SkillLeaf):
    """From anywhere in the world to ``pick_stance_m`` in front of the tray's table."""

    keys = (("base_belief", Access.WRITE),)

    def act(self):
        t = self.trial
        table = t.sim.scenario.tray.table
        belief = self.bb.base_belief
        st = stances(t.sim.world, table, (t.p.pick_stance_m, 0.0), t.p.carry.back_m, belief[:2],
                     t.p.carry.stance_margin_m)
        if not st:
            return Failure("reach", f"no free stance in front of {table}")
        est, fail = _navigate(self, st[0].pre, belief)
        if fail is not None:
            return fail
        belief, fail = _straight(self, est, speed=t.p.carry.dock_speed, distance=t.p.carry.back_m)
        self.bb.base_belief = belief
        return fail or f"at {table}"


def carried(t: Trial) -> tuple[str, ...]:
    """What the robot holds while carrying: the tray and the cups on it (``sim.load``)."""
    from waiter_cli.sim.cups import cup_names

    return ("tray", *cup_names(t.sim))


def tray_half(t: Trial) -> tuple[float, float]:
    """The carried tray's outline as half sizes (along its handles, across them), as the
    carry's box, the people checks' circles and the turn check take it."""
    return abs(t.sim.tray_model.handles.plus_x[0]), t.p.carry.tray_half_width_m


def tray_circles(t: Trial, tray_in_base) -> np.ndarray:
    """Circles (x, y, r; base frame) covering the held tray's outline (``start_carry``'s box)
    where the robot believes it holds it: two along its long axis."""
    hx, hy = tray_half(t)
    T = np.asarray(tray_in_base, float)
    centres = (T[:2, :2] @ np.array([[-hx / 2, hx / 2], [0.0, 0.0]])).T + T[:2, 3]
    return np.column_stack([centres, np.full(2, np.hypot(hx / 2, hy))])


def start_carry(t: Trial, skip=()) -> CarryMonitor:
    hx, hy = tray_half(t)
    box = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    from .geometry import outline
    pts = outline(box, (0.0, 0.0, 0.0))
    t.carry = CarryMonitor(t.sim, pts, t0=t.clock, period_s=t.p.carry.sample_s, skip_clearance=skip).__enter__()
    if t.p.carry.model == "frozen_arms":  # the arms only hold their posture until the place
        from waiter_cli.sim.carry_model import to_carry_model

        to_carry_model(t.sim)
    return t.carry


def end_carry(t: Trial) -> None:
    """Stop the carry monitor; its samples into the trial's (phase ``carry``) and the carry metrics."""
    mon, t.carry = t.carry, None
    if mon is None:
        return
    mon.__exit__(None, None, None)
    from waiter_cli.sim.carry_model import to_full_model

    to_full_model(t.sim)  # the full robot again for the place (no-op if it carried in full)
    s = mon.s
    t.samples["t"] += s.t
    t.samples["tilt"] += s.tilt
    t.samples["z"] += s.z
    t.samples["phase"] += ["carry"] * len(s.t)
    t.driven += [(x, y, a) for (x, y), a in zip(s.path, s.tilt)]
    m = t.metrics
    m["carry_max_tilt_deg"] = round(max(s.tilt), 3) if s.tilt else float("nan")
    m["tray_slip_mm"] = round(max(s.slip_mm), 2) if s.slip_mm else float("nan")
    if s.clearance_m:
        i = int(np.argmin(s.clearance_m))
        m["carry_min_clearance_m"] = round(s.clearance_m[i], 3)
        m["carry_nearest"] = s.nearest[i]


def carry_failure(t: Trial) -> Failure | None:
    """The tray slipped in the grippers, tilted too far, or fell (a held-tray contact is a collision)."""
    s, c = t.carry.s, t.p.carry
    if s.slip_mm and max(s.slip_mm) > c.slip_mm:
        return Failure("slip", f"the tray moved {max(s.slip_mm):.0f} mm in the grippers while carried")
    if s.tilt and max(s.tilt) > c.tilt_deg:
        return Failure("tilt", f"the tray tilted {max(s.tilt):.1f} deg while carried")
    return None


class MoveBack(SkillLeaf):
    """Reverse straight from the tray table with the tray held (thesis: 0.5 m/s for 2 s)."""

    keys = (("base_belief", Access.WRITE),)

    def act(self):
        t = self.trial
        mb = t.p.move_back
        mon = start_carry(t, skip=(t.sim.scenario.tray.table,))
        belief, fail = _straight(self, self.bb.base_belief, held=carried(t), speed=-mb.speed, seconds=mb.seconds)
        mon.skip = ()
        self.bb.base_belief = belief
        return fail or carry_failure(t) or f"backed {mb.speed:.2f} m/s for {mb.seconds:.1f} s"


def _tray_reach(t: Trial, held) -> float:
    """How far the held tray's farthest corner is from the base centre (plan view)."""
    x, y = abs(float(held.tray_in_base[0, 3])), abs(float(held.tray_in_base[1, 3]))
    hx, hy = tray_half(t)
    return float(np.hypot(x + hy, y + hx))


class GoToTable(SkillLeaf):
    """Carry the tray to the stance at ``params.place.table`` (the target: the top's centre);
    at the pre-stance (default tree) look at the table's surface (blackboard ``surface``: its
    height in the base frame, or the Failure), then dock."""

    keys = (("base_belief", Access.WRITE), ("picked", Access.READ), ("place_target", Access.WRITE),
            ("surface", Access.WRITE))

    def act(self):
        t = self.trial
        table, world = t.p.place.table, t.sim.world
        held = self.bb.picked.held
        bottom = held.tray_in_base[2, 3] + t.p.manipulation.sequence.lift_m  # the carried tray, believed
        if world.surface_height(table) > bottom - 0.01:
            return Failure("reach", f"{table}'s surface ({world.surface_height(table):.3f} m) is not below the "
                           f"carried tray ({bottom:.3f} m); raising the tray for the carry is not built")
        belief = self.bb.base_belief
        if t.p.tree.fixed_goal is not None:  # the thesis's GoToTable: a fixed goal, then open loop
            return self._fixed(t, held, belief)
        clear = t.p.manipulation.stance.base_clearance_m  # the base as the pick's stance search checks it
        edge = t.p.tree.perceive_surface and t.p.place.dock_to_edge  # the look sees the edge from further back
        back = t.p.place.look_back_m if edge else t.p.carry.back_m
        st = place_stances(world, table, (held.tray_in_base[0, 3], held.tray_in_base[1, 3]), back,
                           belief[:2], t.p.carry.stance_margin_m,
                           lambda pose: not t.scene.base_collisions(*pose, clearance=clear),
                           PlaceSearch(com_margin=t.p.place.com_margin_m, tray_bottom_m=float(bottom),
                                       swing_m=_tray_reach(t, held)))
        if not st:
            return Failure("reach", f"no free stance at {table} that keeps the tray held "
                           f"{held.tray_in_base[0, 3]:.2f} m ahead {t.p.place.com_margin_m:.2f} m inside the top")
        self.bb.place_target = st[0].target
        t.metrics["place_yaw_deg"] = round(float(np.degrees(st[0].pose[2])), 1)
        if t.carry is None:
            start_carry(t)
        est, fail = _navigate(self, st[0].pre, belief, held=carried(t), tray_in_base=held.tray_in_base)
        if fail is not None:
            if t.lost_belief is not None:  # a retry starts where the navigator stopped
                self.bb.base_belief = tuple(float(v) for v in t.lost_belief)
            return fail
        fail = carry_failure(t)
        if fail is not None:
            return fail
        if t.p.tree.perceive_surface:  # the top while the held tray is still short of it (see .surface)
            from .surface import perceive_surface

            self.bb.surface = perceive_surface(t, table, est, self.bb.picked, where=" from the pre-stance")
        t.carry.skip = (table,)  # the tray goes over the table top now
        dock = back
        if edge and t.edge is not None and abs(t.edge) <= t.p.place.edge_max_m:  # the stance from the edge seen
            dock += t.edge
            est = compose(est, -t.edge, 0.0, 0.0)  # the belief moved so that the edge is where the map has it
        belief, fail = _straight(self, est, held=carried(t), speed=t.p.carry.dock_speed, distance=dock)
        self.bb.base_belief = belief
        fail = fail or carry_failure(t)
        end_carry(t)
        return fail or f"at {table}"

    def _fixed(self, t, held, belief):
        """The thesis's tree (thesis_method.md step 7): navigate to ``tree.fixed_goal`` (world), then
        ``fixed_dock_m`` straight ahead open loop at ``fixed_dock_speed``; the place target is where
        the held tray then stands (the goal's heading, the tray's believed distance ahead)."""
        tp = t.p.tree
        gx, gy, gyaw = tp.fixed_goal
        ahead = tp.fixed_dock_m + float(held.tray_in_base[0, 3])
        self.bb.place_target = (gx + ahead * np.cos(gyaw), gy + ahead * np.sin(gyaw))
        if t.carry is None:
            start_carry(t)
        est, fail = _navigate(self, (gx, gy, gyaw), belief, held=carried(t), tray_in_base=held.tray_in_base)
        if fail is not None:
            return fail
        fail = carry_failure(t)
        if fail is not None:
            return fail
        t.carry.skip = (t.p.place.table,)  # the tray goes over the table top now
        belief, fail = _straight(self, est, held=carried(t), speed=tp.fixed_dock_speed, distance=tp.fixed_dock_m)
        self.bb.base_belief = belief
        fail = fail or carry_failure(t)
        end_carry(t)
        return fail or f"at {t.p.place.table} (fixed goal)"
