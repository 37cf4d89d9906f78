"""The exploration loop's robot side (see :mod:`.explore`): sensing and mapping, driving to
view points with the global planner and DWA, the escape from a start inside the keep-out.

Reads only the robot's sensors (LiDAR, wheel joint angles) and contacts; the base pose from
the simulator goes into ``truth`` for scoring, never into a decision."""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from .costmap import INSCRIBED, PHOEBE_FOOTPRINT
from .dwa import DWAParams, DWAPlanner
from .explore import TIGHT, ExploreParams, ExploreResult, GrowingMap, costmaps, frontier_cells_near
from .frontiers import choose_frontier, path_distances, unknown_near
from .localisation import compose, relative, wrap
from .narrow import NarrowDrive, plan_around_tight
from .narrow import nearest_passable as _nearest_free
from .planner import START_IN_COLLISION
from .scanmatch import PointMap, ScanReference, match, scan_points


def explore(sim, params: ExploreParams | None = None, rngs: dict | None = None, progress=None) -> ExploreResult:
    """Explore from where ``sim``'s robot stands (see :mod:`.explore`). ``rngs``: generators
    'lidar' and 'odometry'; ``progress(fraction_of_budget, explored_m2, text)``."""
    return Driver(sim, params or ExploreParams(), rngs or {}).run(progress)


class Driver:
    def __init__(self, sim, params: ExploreParams, rngs: dict):
        from waiter_cli.sim.odometry import WheelOdometry

        p = self.p = params
        self.sim, self.rngs = sim, rngs
        robot = sim.robot
        self.lidar = sim.make_lidar()
        T_bl = robot.link_pose_in_base("hokuyo_link")  # the robot's calibration (URDF)
        self.laser = np.array([T_bl[0, 3], T_bl[1, 3], math.atan2(T_bl[1, 0], T_bl[0, 0])])
        self.odom = WheelOdometry.from_noise(sim.scenario.sensors.odometry, rngs.get("odometry"),
                                             start=(0.0, 0.0, 0.0), wheel_angles=robot.wheel_angles())
        self.map = GrowingMap(p.resolution, p.initial_size_m, p.grow_margin_m, p.grow_step_m)
        self.anchor = (np.zeros(3), np.zeros(3))  # (map pose, odometry pose) of the last ICP fix
        self.est = np.zeros(3)  # the map frame is the start pose
        self.t, self.v, self.w, self.cycle = 0.0, 0.0, 0.0, 0
        self.ref, self.ref_t, self.points = None, -1e9, PointMap(p.resolution)
        self.truth, self.est_log, self.odo_log = [], [], []
        self.dwa = DWAPlanner(DWAParams(max_vel_x=p.max_vel_x, max_rot=p.max_rot, acc_x=p.acc_x, acc_theta=p.acc_theta,
                                        occdist_bias=0.01, xy_goal_tolerance=p.goal_tolerance, yaw_goal_tolerance=0.1,
                                        controller_frequency=p.controller_hz))
        self.every = max(1, int(round(p.controller_hz / p.scan_hz)))
        self.timings = {k: 0.0 for k in ("physics_s", "lidar_s", "matching_s", "mapping_s", "planning_s",
                                         "frontiers_s", "dwa_s")}
        self.events: list = []
        self.collisions, self.collided_with, self._in_contact = 0, [], False
        self.banned: list = []  # view points that failed
        self.failed_at: list = []  # frontier centroids whose view point failed
        self.goals: list = []

    def log(self, what: str) -> None:
        self.events.append((round(self.t, 1), what))

    # ------------------------------------------------------------------ sensing
    def grid(self):
        return self.map.lmap.to_occupancy()

    def _sensor(self, pose):
        c, s = math.cos(pose[2]), math.sin(pose[2])
        lx, ly, lt = self.laser
        return (pose[0] + c * lx - s * ly, pose[1] + s * lx + c * ly, pose[2] + lt)

    def sense(self, scan: bool) -> np.ndarray:
        self.odom.update(*self.sim.robot.wheel_angles())
        o = np.asarray(self.odom.pose)
        est = compose(self.anchor[0], relative(self.anchor[1], o))
        if scan:
            t0 = time.perf_counter()
            ranges = self.lidar.scan(self.sim.lidar_pose(), self.rngs.get("lidar"))
            setup = self.lidar.setup
            t1 = time.perf_counter()
            self.timings["lidar_s"] += t1 - t0
            pts = scan_points(self._sensor(est), ranges, self.lidar.angles, setup.range_max)
            if self.ref is not None:
                res = match(pts, self.ref, max_corr_dist=0.3, max_correction=(0.3, 0.15))
                if res.ok:
                    c, s = math.cos(res.dyaw), math.sin(res.dyaw)
                    est = np.array([c * est[0] - s * est[1] + res.dx, s * est[0] + c * est[1] + res.dy,
                                    wrap(est[2] + res.dyaw)])
                    self.anchor = (est.copy(), o.copy())
                    pts = pts @ np.array([[c, s], [-s, c]]) + (res.dx, res.dy)
            t2 = time.perf_counter()
            self.timings["matching_s"] += t2 - t1
            self.map.integrate(self._sensor(est), ranges, self.lidar.angles, setup.range_max, setup.range_min,
                               self.p.max_free_range)
            self.map.clear_footprint(est, PHOEBE_FOOTPRINT)
            self.points.add(pts)
            if self.t - self.ref_t >= self.p.reference_every_s or self.ref is None:
                ref = self.points.points(min_count=1 if self.ref is None else 2)
                if len(ref) >= 10:
                    self.ref, self.ref_t = ScanReference(ref), self.t
            self.timings["mapping_s"] += time.perf_counter() - t2
            self.truth.append(self.sim.robot.base_pose())  # scoring only
            self.est_log.append(est)
            self.odo_log.append(o)
        self.est = est
        return est

    # ------------------------------------------------------------------ acting
    def step(self, v_cmd: float, w_cmd: float) -> np.ndarray:
        """One control period with the command ramped at every physics step; contacts counted;
        then odometry (and a scan every ``scan_hz``)."""
        from waiter_cli.sim.contacts import collisions

        t0 = time.perf_counter()
        sim, p = self.sim, self.p
        dt = sim.time_step
        n = max(1, int(round(1.0 / p.controller_hz / dt)))
        for _ in range(n):
            self.v = _ramp(self.v, v_cmd, p.acc_x * dt)
            self.w = _ramp(self.w, w_cmd, p.acc_theta * dt)
            sim.robot.drive(self.v, self.w)
            sim.step(1)
        self.t += n * dt
        cs = collisions(sim.client, sim.robot, sim.bodies)
        if cs and not self._in_contact:
            self.collisions += 1
            self.collided_with += [c.label for c in cs if c.label not in self.collided_with]
            self.log("contact with " + ",".join(c.label for c in cs))
        self._in_contact = bool(cs)
        self.timings["physics_s"] += time.perf_counter() - t0
        self.cycle += 1
        return self.sense(self.cycle % self.every == 0)

    def stop(self, periods: int = 10) -> None:
        for _ in range(periods):
            self.step(0.0, 0.0)
        self.sense(True)

    def turn(self, angle: float, rate: float = 0.8) -> None:
        """Turn in place by ``angle`` (rad, signed) on odometry + ICP."""
        done, prev = 0.0, self.est[2]
        while done < abs(angle) and self.t < self.p.budget_s:
            self.step(0.0, math.copysign(rate, angle))
            done += abs(float(wrap(self.est[2] - prev)))
            prev = self.est[2]

    def face(self, xy) -> None:
        d = np.asarray(xy, float) - self.est[:2]
        err = float(wrap(math.atan2(d[1], d[0]) - self.est[2]))
        if abs(err) > 0.3:
            self.turn(err - math.copysign(0.1, err), 0.6)
        self.stop(5)

    # ------------------------------------------------------------------ driving
    def drive_to(self, goal, cm_of, yaw=None, timeout_s=None, watch=None, tolerance=None, narrow=False) -> str:
        """Plan (A*) and follow (DWA) to ``goal``; ``cm_of()`` gives the costmap to plan and drive
        on; ``watch()`` (every ``reselect_s``) may end the drive early; ``narrow``: the narrow-passage
        follower (:mod:`.narrow`) takes over from DWA where the path crosses a bottleneck. Returns
        'reached', 'vanished' (watch said so), 'blocked', 'timeout' or 'no path: ...'."""
        p = self.p
        self.dwa.reset()
        nd, was_narrow, stall = (NarrowDrive(p) if narrow else None), False, 0.0
        t0, path, cm, t_plan, t_watch, blocked = self.t, None, None, -1e9, self.t, 0.0
        timeout_s = timeout_s or p.goal_timeout_s
        best_d, t_best = np.inf, self.t  # progress: the distance to the goal left along the path
        while self.t - t0 < timeout_s and self.t < p.budget_s:
            if path is not None:
                left = float(np.hypot(*(path[-1] - self.est[:2])))
                if left < best_d - 0.1:
                    best_d, t_best = left, self.t
                elif self.t - t_best > p.no_progress_s:
                    return f"no progress for {p.no_progress_s:.0f} s"
            if path is None or self.t - t_plan >= p.replan_s:
                c0 = time.perf_counter()
                cm = cm_of()
                r, goal = self._plan(cm, goal, nd is not None)
                if not r.ok:
                    self.timings["planning_s"] += time.perf_counter() - c0
                    return "no path: " + r.reason
                path, t_plan = r.path, self.t
                if nd is not None:
                    path = nd.update(self.grid(), cm, path, self.est[:2], self.points)
                self.timings["planning_s"] += time.perf_counter() - c0
            if watch is not None and self.t - t_watch >= p.reselect_s:
                t_watch = self.t
                if watch():
                    return "vanished"
            c0 = time.perf_counter()
            if nd is not None and nd.active(self.est, self.t):
                if not was_narrow:
                    self.log(f"narrow passage ahead: slow path following from ({self.est[0]:.2f}, {self.est[1]:.2f})")
                was_narrow = True
                cmd = nd.command(self.est, (self.v, self.w), goal, yaw, tolerance or p.goal_tolerance)
            else:
                if was_narrow:
                    self.dwa.reset()
                was_narrow = False
                win = cm.window(self.est[:2], 5.0)
                win.costs[win.costs == TIGHT] = INSCRIBED  # DWA keeps the full clearance
                cmd = self.dwa.compute(self.est, (self.v, self.w), path, win, yaw)
                # DWA turning in place (or stopped) away from the goal for long: the follower takes over
                stall = stall + 1.0 / p.controller_hz if abs(cmd.v) < 0.02 and not self.dwa.latched else 0.0
                if nd is not None and stall >= p.narrow_stall_s:
                    self.log(f"DWA stalled {stall:.0f} s at ({self.est[0]:.2f}, {self.est[1]:.2f}): "
                             "slow path following")
                    nd.force(self.t + 2 * p.narrow_stall_s, self.est)
                    stall = 0.0
            self.timings["dwa_s"] += time.perf_counter() - c0
            if cmd.goal_reached or (yaw is None and np.hypot(*(self.est[:2] - goal)) < (tolerance or p.goal_tolerance)):
                return "reached"
            if cmd.blocked or not cmd.ok:
                blocked += 1.0 / p.controller_hz
                if blocked >= 2 * p.blocked_s:
                    return f"blocked ({cmd.reason})"
                if blocked >= p.blocked_s:
                    path = None
            else:
                blocked = 0.0
            self.step(cmd.v, cmd.w)
        return "timeout"

    def _plan(self, cm, goal, narrow: bool):
        return plan_around_tight(cm, self.est[:2], goal, narrow)

    def escape(self, grid, main, esc) -> bool:
        """Drive out of the planning keep-out (a start next to furniture): to the nearest
        cell that is passable on ``main``, on the footprint-sized costmap ``esc``. Reverses
        straight first if that is where the way out is and the footprint behind is free."""
        res = grid.resolution
        # the way out ends a little inside the passable space (not on its rim, where the
        # estimate's noise would put the centre back on an inscribed cell)
        passable = (main.distance >= main.inscribed_radius + 0.15) & (grid.data == 0)
        esc_pass = (esc.costs < INSCRIBED) & (grid.data == 0)
        dist = path_distances(esc_pass, grid.world_to_cell(self.est[:2]), res)
        cand = passable & np.isfinite(dist)
        if not cand.any():
            self.log("escape: no way out of the keep-out")
            return False
        rc = np.unravel_index(int(np.argmin(np.where(cand, dist, np.inf))), dist.shape)
        target = grid.cell_to_world(np.array(rc))
        d = target - self.est[:2]
        behind = abs(float(wrap(math.atan2(d[1], d[0]) - self.est[2]))) > math.pi / 2
        self.log(f"escape to ({target[0]:.2f}, {target[1]:.2f})" + (" backwards" if behind else ""))
        if behind:
            start = self.est.copy()
            while np.hypot(*(self.est[:2] - start[:2])) < min(1.0, np.hypot(*d) + 0.1) and self.t < self.p.budget_s:
                c, s = math.cos(self.est[2]), math.sin(self.est[2])
                back = np.array([[self.est[0] - 0.1 * c, self.est[1] - 0.1 * s, self.est[2]]])
                legal, _ = self.dwa.evaluate(back, esc.window(self.est[:2], 3.0))
                if not legal.all() or self._passable_here(main, grid, 0.15):
                    break
                self.step(-0.1, 0.0)
            self.stop(5)
            if self._passable_here(*self._maps()[:1], self.grid()):
                return True
        tol, self.dwa.p = self.dwa.p, dataclasses.replace(self.dwa.p, xy_goal_tolerance=0.05)
        try:  # to the cell itself, not within the view points' tolerance of it
            out = self.drive_to(target, lambda: self._maps()[1], timeout_s=30.0, tolerance=0.05)
        finally:
            self.dwa.p = tol
        self.stop(5)
        return out == "reached" or self._passable_here(self._maps()[0], self.grid())

    def _maps(self):
        return costmaps(self.grid(), self.p, self.points)

    def _passable_here(self, main, grid, margin: float = 0.0) -> bool:
        rc = grid.world_to_cell(self.est[:2])
        return bool(grid.in_bounds(rc) and main.costs[rc[0], rc[1]] < INSCRIBED
                    and main.distance[rc[0], rc[1]] >= main.inscribed_radius + margin)

    # ------------------------------------------------------------------ the loop
    def choose(self, grid, main):
        passable = (main.costs < INSCRIBED) & (grid.data == 0)
        c0 = time.perf_counter()
        choice = choose_frontier(grid, passable, self.est[:2], lam=self.p.lam, view_radius=self.p.view_radius,
                                 min_cells=self.p.min_frontier_cells, gain_radius=self.p.gain_radius,
                                 banned=self.banned, view_ok=passable & (main.costs != TIGHT))
        for f in choice.frontiers:  # a frontier whose view points failed three times is given up
            if f.reachable and sum(np.hypot(*(np.asarray(c) - f.centroid)) < 0.75 for c in self.failed_at) >= 3:
                f.view, f.utility = None, 0.0
        choice.best = max((f for f in choice.frontiers if f.reachable), key=lambda f: f.utility, default=None)
        self.timings["frontiers_s"] += time.perf_counter() - c0
        return choice

    def run(self, progress=None) -> ExploreResult:
        p = self.p
        self.sense(True)
        self.turn(2 * math.pi)  # a first look round
        self.stop(3)
        reason, choice, escapes = "", None, 0
        while True:
            if self.t >= p.budget_s:
                reason = f"time budget ({p.budget_s:.0f} s simulated) spent"
                break
            grid = self.grid()
            main, esc = costmaps(grid, p, self.points)
            if not self._passable_here(main, grid) and _nearest_free(main, self.est[:2], 0.06) is None:
                escapes += 1
                if escapes > 5 or not self.escape(grid, main, esc):
                    reason = "stuck: no way out of the keep-out round the robot"
                    break
                continue
            escapes = 0
            choice = self.choose(grid, main)
            if progress:
                progress(self.t / p.budget_s, float((grid.data >= 0).sum()) * grid.resolution**2,
                         f"{len(choice.reachable)} reachable / {len(choice.unreachable)} unreachable frontiers")
            f = choice.best
            if f is None:
                reason = "no reachable frontier left"
                break
            cells_xy = grid.cell_to_world(f.cells[:: max(1, len(f.cells) // 20)])
            yaw = math.atan2(*(f.look_at - f.view)[::-1])
            self.goals.append(f.view.copy())
            self.log(f"frontier at ({f.centroid[0]:.2f}, {f.centroid[1]:.2f}), {f.gain_m2:.1f} m2, "
                     f"view point {f.path_m:.1f} m away")

            def vanished(cells_xy=cells_xy):
                g = self.grid()
                return not any(frontier_cells_near(g, xy, 0.3) for xy in cells_xy)

            before = unknown_near(grid, cells_xy, p.gain_radius)
            out = self.drive_to(f.view, lambda: self._maps()[0], yaw=yaw, watch=vanished, narrow=True)
            if out == "reached":
                self.stop(5)
                seen = before - unknown_near(self.grid(), cells_xy, p.gain_radius)
                # still open, but arriving revealed a good part of what was expected: progress
                if not vanished() and seen < max(p.min_progress_m2, 0.25 * f.visible_m2):
                    out = f"still open after arriving ({seen:.2f} of {f.visible_m2:.2f} m2 seen)"
            if out.endswith(START_IN_COLLISION):
                continue  # the estimate drifted into the keep-out: the next round escapes first
            if out not in ("reached", "vanished"):
                self.log(f"view point ({f.view[0]:.2f}, {f.view[1]:.2f}) failed: {out}")
                self.banned.append(f.view.copy())
                self.failed_at.append(f.centroid.copy())
                self.stop(3)
        self.stop(5)
        grid = self.grid()
        final = self.choose(grid, costmaps(grid, p, self.points)[0])
        if progress:
            progress(1.0, float((grid.data >= 0).sum()) * grid.resolution**2, reason)
        return ExploreResult(grid, np.array(self.est_log), np.array(self.truth),
                             np.array(self.odo_log), self.points.points(2), self.goals,
                             [f.summary() for f in final.unreachable], [f.summary() for f in final.reachable],
                             reason, self.t, self.collisions, self.collided_with, self.events, self.timings)


def _ramp(cur: float, target: float, step: float) -> float:
    return min(target, cur + step) if target >= cur else max(target, cur - step)
