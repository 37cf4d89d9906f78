"""move_base on the simulated Phoebe: AMCL-like localisation, layered costmaps, Dijkstra/A*
global planner, DWA local planner, replanning, a recovery behaviour and a timeout.

The navigator reads only the robot's sensors (LiDAR scan, depth cloud, wheel odometry,
PTU joint angles) and the static map; the simulator's ground truth is read by the caller
for scoring only (``Navigator.truth`` records it for the plots, never for control).

One control cycle (``controller_hz``, 10 Hz):

1. wheel odometry from the wheel joint angles; a LiDAR scan when due (``lidar_hz``);
2. localisation: the particle filter steps when the odometry moved 0.2 m / 0.2 rad
   (AMCL's gating); between updates the pose is the last filter estimate composed with
   the odometry since (AMCL's map->odom transform). Within ``refine_radius`` of the goal
   the pose is also refined by point-to-line ICP of the scan against the map (the final
   approach needs centimetre accuracy that a 500-particle filter alone does not give): its
   surface points if the map came with them (``surface``: ``waiter map``'s sub-cell
   estimate of the walls, ``WORLD.points.npy``), else the centres of its occupied surface
   cells, which put a wall up to half a cell (2.5 cm) off wherever it falls in the grid;
3. costmaps: static layer (the map), a LiDAR obstacle layer (marked within 3.5 m, cleared
   by ray tracing within 3.65 m), a depth-camera layer (cloud points between ``cloud_min_z``
   and ``cloud_max_z``, i.e. above the floor up to the robot's height, so table tops count;
   like a voxel layer it is not cleared by the LiDAR, whose rays pass under table tops),
   inflated around the robot's footprint; the local costmap is a rolling window;
4. the global planner plans on the static map plus every obstacle the LiDAR or the camera
   saw, with a wider inflation than the local costmap (``global_inflation_radius``,
   ``global_cost_scaling``) so the path keeps clearance for the 0.92 m wide footprint
   (arms) past added boxes and table tops; it is replanned when a path cell inside the
   local window becomes inscribed/lethal, or after a recovery. After
   ``blocked_patience_s`` of DWA being blocked the recovery (move_base/nav2 style) stops,
   backs up straight by up to ``backup_m`` at ``backup_speed`` while the footprint behind
   stays ``backup_margin`` free on the costmap (re-checked every period; the sensors look
   forward, so behind the robot the costmap holds what was seen before), clears the
   obstacle layers farther than ``recovery_keep_m`` (ROS's conservative reset), rotates
   once in place if the footprint is free all round, and replans with the global inflation
   widened by ``recovery_inflation_step`` per recovery; after ``max_recoveries`` it gives up
   (the recovery itself: :mod:`.recovery`; the parameters: :mod:`.navparams`);
5. DWA picks (v, w); the wheels get the command ramped within the acceleration limits at
   every physics step (no slipping wheel on a velocity step). Moving people (``p.people``,
   :mod:`.people`): tracked from the scans, not marked, predicted by DWA; blocked with one
   near, the robot waits up to ``people.wait_s`` before the recovery;
6. at the goal DWA rotates to the goal yaw slowing to ``final_min_rot``; after the robot
   settled the pose is refined on a fresh scan and, if the yaw is still off by more than the
   tolerance, it aligns again (up to ``final_checks`` times).

The physics settings and drive limits are the navigator's only while it drives (``driving``:
``go_to``, ``stop``; :class:`waiter_cli.sim.settings.PhysicsSettings` restores them after it,
the PTU stays where navigation pointed it). PyBullet is called only through ``waiter_cli.sim``.

Speed: ``solver_iterations`` (10) lowers PyBullet's solver work while driving, contacts are
polled every ``contact_check_s`` and the wheel motors are only re-commanded when the
ramped command changes. ``drive_timestep`` (> 0) runs the physics at that coarser step while
driving farther than ``fine_radius`` from the goal; the final approach, the rotation to the
goal yaw, stops and recoveries use the scenario's step. Each LiDAR scan goes into the
obstacle layer once (at the pose it was taken from); the local costmap of an unchanged
window (same cells, same obstacles) is reused. ``events`` logs what the navigator did (replans, recoveries).

A contact between the robot and anything but the floor and the ``held`` bodies (e.g. the
tray in the grippers), or between a held body and anything but the robot (a table, a wall,
the floor: it fell; reported as ``tray-table_1``), is a collision
(:func:`waiter_cli.sim.contacts.collisions`; counted as episodes; the verdict is
:func:`.skill.nav_failure`; the run is aborted after ``abort_contact_s`` of continuous
contact). The sensing and costmap updates (steps 1-3): :mod:`.sensing`.
"""

from __future__ import annotations

import contextlib
import math
import time

import numpy as np

from .costmap import INSCRIBED, PHOEBE_FOOTPRINT, Costmap, pad_polygon
from .dwa import DWAPlanner, angle_diff
from .grid import OccupancyGrid
from .localisation import ParticleFilter
from .navparams import NavParams, NavResult
from .planner import GOAL_TOO_CLOSE, PlanResult, path_length, plan
from .recovery import RecoveryMixin
from .scanmatch import ScanReference, surface_points
from .sensing import SensingMixin


def _ramp(cur: float, target: float, step: float) -> float:
    return min(target, cur + step) if target >= cur else max(target, cur - step)


class Navigator(SensingMixin, RecoveryMixin):
    def __init__(self, sim, grid: OccupancyGrid, params: NavParams, rngs: dict, start_guess, held=(),
                 surface=None):
        """``sim``: a SimWorld; ``rngs``: generators for 'lidar', 'camera', 'odometry', 'pf';
        ``start_guess``: the pose the filter is initialised at (the scenario's start pose);
        ``held``: bodies the robot carries (names in ``sim.bodies`` or body ids, e.g. ("tray",)):
        their contacts with the robot are not collisions, theirs with anything else are.
        Changes nothing in the simulation (see ``driving``)."""
        from waiter_cli.kinematics.phoebe import shared_kinematics
        from waiter_cli.sim.contacts import held_bodies
        from waiter_cli.sim.odometry import WheelOdometry
        from waiter_cli.sim.robot import WHEEL_RADIUS, WHEEL_SEPARATION

        self.sim, self.grid, self.p, self.rngs = sim, grid, params, rngs
        self.held = held_bodies(held, sim.bodies)  # {name: body id}
        robot = sim.robot
        self._physics = None  # the PhysicsSettings while driving
        self.kin = shared_kinematics()
        self.lidar = sim.make_lidar()
        self.cam = sim.make_camera() if params.camera_hz > 0 else None
        self.range_max = self.lidar.setup.range_max
        T_bl = robot.link_pose_in_base("hokuyo_link")  # the robot's calibration (URDF)
        self.laser = np.array([T_bl[0, 3], T_bl[1, 3], math.atan2(T_bl[1, 0], T_bl[0, 0])])
        # odometry in its own frame (starts at 0): only its increments are used
        self.odom = WheelOdometry.from_noise(sim.scenario.sensors.odometry, rngs["odometry"], start=(0.0, 0.0, 0.0),
                                             wheel_angles=robot.wheel_angles(), radius=WHEEL_RADIUS,
                                             separation=WHEEL_SEPARATION)
        self.pf = ParticleFilter(grid, params.particles, rngs["pf"], laser_pose=self.laser, model=params.pf_model,
                                 max_beams=params.pf_beams)
        self.pf.init_pose(start_guess, [params.start_sigma_xy**2] * 2 + [params.start_sigma_yaw**2])
        self.anchor = (np.asarray(start_guess, float)[:3].copy(), np.zeros(3))  # (map pose, odom pose)
        self.static = Costmap.from_grid(grid, inflation_radius=params.inflation_radius,
                                        cost_scaling=params.cost_scaling)
        self.lidar_layer = Costmap.empty(self.static.shape, grid.resolution, self.static.origin)
        self.cam_layer = np.zeros(self.static.shape, dtype=bool)
        self.ref = ScanReference(surface_points(grid) if surface is None or not len(surface) else surface)
        self.dwa = DWAPlanner(params.dwa())
        self.self_filter = pad_polygon(PHOEBE_FOOTPRINT, 0.08)
        self.t = 0.0
        self.v = self.w = 0.0  # the ramped command on the wheels
        self.scan = None
        self.timings = {k: 0.0 for k in ("physics_s", "lidar_s", "camera_s", "localisation_s", "costmap_s",
                                         "planning_s", "dwa_s")}
        self.truth: list[tuple[float, float, float]] = []
        self.est_log: list[np.ndarray] = []
        self._in_contact = False
        self.collisions, self.collided_with = 0, []
        self._contact_t = 0.0
        self.max_speed = 0.0
        self.last_pose = self.anchor[0].copy()
        self.events: list[tuple[float, str]] = []
        self.backed_up_m = 0.0
        self._cycle = 0
        self._dt = sim.time_step  # the physics step in use (see _set_timestep)
        self._new_scan = False  # a scan not yet put into the LiDAR layer
        self._local_cache = None  # (window corner, obstacle slice, Costmap)
        self._goal_xy = None
        self.tracker = None  # moving people from the LiDAR (PeopleParams.tracking)
        mode = params.people.tracking
        if mode == "on" or (mode == "auto" and getattr(sim.scenario, "guests", None) is not None):
            from .people import PeopleTracker

            self.tracker = PeopleTracker(self.static.distance, self.static.origin, grid.resolution, params.people)
        self.waits = 0

    def log(self, what: str) -> None:
        self.events.append((round(self.t, 2), what))

    def global_plan(self, start_xy, goal_xy, escalation: int = 0) -> PlanResult:
        """Dijkstra/A* on the global costmap: the static map plus every obstacle seen by the
        LiDAR or the depth camera (added boxes, table tops), inflated by
        ``global_inflation_radius`` (+ ``recovery_inflation_step`` per recovery so far) so the
        path keeps clearance for the wide footprint; if the wider inflation leaves no path
        the plain one is tried."""
        t0 = time.perf_counter()
        p = self.p
        radii = [max(p.inflation_radius, p.global_inflation_radius) + escalation * p.recovery_inflation_step]
        if radii[0] > p.inflation_radius:
            radii.append(p.inflation_radius)
        for rad in radii:
            scaling = p.global_cost_scaling if rad > p.inflation_radius else p.cost_scaling
            cm = Costmap(self.static.static, self.static.resolution, self.static.origin, obstacles=self.obstacles(),
                         inscribed_radius=self.static.inscribed_radius, inflation_radius=rad, cost_scaling=scaling)
            r = plan(cm, start_xy, goal_xy, p.planner)
            if r.ok or r.reason == GOAL_TOO_CLOSE:
                break
        self.timings["planning_s"] += time.perf_counter() - t0
        return r

    # ------------------------------------------------------------------ acting
    @contextlib.contextmanager
    def driving(self):
        """The navigator's settings while inside: ``solver_iterations``, the drive limits, the
        PTU pose; the time step per ``_timestep_for``. On exit (also on an exception) the
        client's time step and solver iterations and the robot's drive limits are restored
        (the PTU is not). Re-entrant (``stop`` inside ``go_to``)."""
        if self._physics is not None:
            yield
            return
        from waiter_cli.sim.robot import DriveLimits
        from waiter_cli.sim.settings import PhysicsSettings

        p, robot = self.p, self.sim.robot
        limits = robot.limits
        with PhysicsSettings(self.sim.client, p.solver_iterations or None) as self._physics:
            try:
                robot.limits = DriveLimits(v_max=max(0.8, p.max_vel_x), v_min=-0.8,
                                           w_max=max(limits.w_max, p.max_rot), wheel_force=limits.wheel_force)
                robot.set_ptu(p.ptu_pan, p.ptu_tilt)
                self._dt = self._physics.time_step
                yield
            finally:
                robot.limits, self._physics = limits, None

    def _set_timestep(self, dt: float) -> None:
        self._physics.set_time_step(dt)
        self._dt = self._physics.time_step

    def _timestep_for(self, coarse: bool) -> float:
        """``drive_timestep`` while driving farther than ``fine_radius`` from the goal, else the
        scenario's step (the final approach, the rotation to the goal yaw and the settling
        need the fine step for millimetre accuracy)."""
        p, fine = self.p, self.sim.time_step
        if not coarse or p.drive_timestep <= 0 or self._goal_xy is None:
            return fine
        d = math.hypot(self.last_pose[0] - self._goal_xy[0], self.last_pose[1] - self._goal_xy[1])
        return max(fine, p.drive_timestep) if d > p.fine_radius else fine

    def _actuate(self, v_cmd: float, w_cmd: float, period: float, coarse: bool = False) -> bool:
        """Run the physics for one control period; returns False if contact lasted too long.
        ``coarse``: the drive step may be used (see ``_timestep_for``)."""
        t0 = time.perf_counter()
        self._set_timestep(self._timestep_for(coarse))
        sim, dt = self.sim, self._dt
        n = max(1, int(round(period / dt)))
        dv, dw = self.p.acc_x * dt, self.p.acc_theta * dt
        every = max(1, int(round(self.p.contact_check_s / dt)))
        last = 0
        for i in range(n):
            v, w = _ramp(self.v, v_cmd, dv), _ramp(self.w, w_cmd, dw)
            # the motors keep their last target; a held (0, 0) is re-sent until it brakes
            if i == 0 or v != self.v or w != self.w or (v == 0.0 and w == 0.0 and not sim.robot.braked):
                sim.robot.drive(v, w)
            self.v, self.w = v, w
            sim.step(1)
            if i % every == every - 1 or i == n - 1:
                self._check_contacts((i + 1 - last) * dt)
                last = i + 1
        self.t += n * dt
        self.timings["physics_s"] += time.perf_counter() - t0
        self._record_truth(n * dt)
        return self._contact_t < self.p.abort_contact_s

    def _record_truth(self, period: float) -> None:
        """For scoring only: the simulator's base pose after each control period (``truth``,
        ``max_speed``); no decision reads them (tests/test_negative_controls_nav.py records
        NaN here and gets the same drive)."""
        x, y, yaw = self.sim.robot.base_pose()
        if self.truth:
            px, py, _ = self.truth[-1]
            self.max_speed = max(self.max_speed, math.hypot(x - px, y - py) / period)
        self.truth.append((x, y, yaw))

    def _check_contacts(self, dt: float) -> None:
        from waiter_cli.sim.contacts import collisions

        cs = collisions(self.sim.client, self.sim.robot, self.sim.bodies, self.held)
        if cs:
            if not self._in_contact:
                self.collisions += 1
                for c in cs:
                    if c.label not in self.collided_with:
                        self.collided_with.append(c.label)
            self._contact_t += dt
        else:
            self._contact_t = 0.0
        self._in_contact = bool(cs)

    def stop(self, seconds: float | None = None) -> None:
        """Ramp down to rest and let the robot settle (braked)."""
        seconds = self.p.settle_s if seconds is None else seconds
        period = 1.0 / self.p.controller_hz
        with self.driving():
            for _ in range(max(1, int(round(seconds / period)))):
                self._actuate(0.0, 0.0, period)
        self.odom.update(*self.sim.robot.wheel_angles())

    # ------------------------------------------------------------------ main loop
    def go_to(self, goal) -> NavResult:
        """Drive to ``goal`` (x, y, yaw; map frame) inside ``driving``; the result says whether
        it was reached (``stage``/``reason`` if not)."""
        with self.driving():
            return self._go_to(goal)

    def _go_to(self, goal) -> NavResult:
        p = self.p
        goal = np.asarray(goal, dtype=float)
        self._goal_xy = (float(goal[0]), float(goal[1]))
        period = 1.0 / p.controller_hz
        cycle = 0
        est = self._sense(cycle, goal)
        self._update_costmaps(cycle, est)
        first = self.global_plan(est[:2], goal[:2])
        if not first.ok:
            stage = "global_planner"
            self.log(f"goal refused: {first.reason}")
            return self._result(False, stage, f"goal refused: {first.reason}" if first.reason == GOAL_TOO_CLOSE
                                else f"no global plan: {first.reason}", first)
        path, planned = first.path, first
        replans = recoveries = final_checks = 0
        blocked_since = None
        self.dwa.reset()
        while True:
            if self.t > p.timeout_s:
                self.stop()
                self.log("timeout")
                return self._result(False, "timeout", f"goal not reached within {p.timeout_s:.0f} s", planned,
                                    replans, recoveries)
            cm = self.local_costmap(est)
            # replan when the path through the local window became blocked
            if self._path_blocked(path, cm, est):
                r = self.global_plan(est[:2], goal[:2], recoveries)
                replans += 1
                self.log(f"path blocked: replanned ({'ok' if r.ok else r.reason})")
                if r.ok:
                    path = r.path
                    self.dwa.reset()
            t0 = time.perf_counter()
            people = self.tracker.people(self.t) if self.tracker is not None else None
            cmd = self.dwa.compute(est, (self.v, self.w), path, cm, float(goal[2]), people=people)
            self.timings["dwa_s"] += time.perf_counter() - t0
            if cmd.goal_reached:
                self.stop()
                cycle = self._cycle + 1
                est = self._sense(cycle, goal, force_scan=True)
                err = abs(float(angle_diff(goal[2], est[2])))
                if err <= p.yaw_goal_tolerance or final_checks >= p.final_checks:
                    self.log(f"goal reached (yaw error of the estimate {err:.4f} rad)")
                    return self._result(True, "", "", planned, replans, recoveries)
                final_checks += 1  # the refined pose after settling is off: align again
                self.log(f"final check: yaw off by {err:.4f} rad, aligning again")
                continue
            if cmd.blocked:
                near = self._people_near(people, est)
                if blocked_since is None and near:
                    self.waits += 1
                    self.log(f"blocked ({cmd.reason}) with a person near: waiting")
                blocked_since = self.t if blocked_since is None else blocked_since
                # a person in the way walks on: wait for them, do not push
                patience = max(p.blocked_patience_s, p.people.wait_s) if near else p.blocked_patience_s
                if self.t - blocked_since >= patience:
                    if recoveries >= p.max_recoveries:
                        self.stop()
                        self.log(f"blocked ({cmd.reason}) after {recoveries} recoveries: giving up")
                        return self._result(False, "local_planner", f"blocked ({cmd.reason}) after {recoveries} "
                                            f"recoveries", planned, replans, recoveries)
                    recoveries += 1
                    self.log(f"blocked ({cmd.reason}): recovery {recoveries}")
                    ok = self._recover(goal)
                    if self._contact_t >= p.abort_contact_s:
                        self.stop()
                        return self._result(False, "collision", "robot stuck in contact with " +
                                            ", ".join(self.collided_with), planned, replans, recoveries)
                    est = self.last_pose
                    r = self.global_plan(est[:2], goal[:2], recoveries)
                    replans += 1
                    self.log(f"replanned after recovery ({'ok' if r.ok else r.reason})")
                    if r.ok:
                        path = r.path
                    elif not ok:
                        self.stop()
                        return self._result(False, "recovery", f"no path after recovery: {r.reason}", planned,
                                            replans, recoveries)
                    blocked_since = None
                    self.dwa.reset()
                    continue
            else:
                blocked_since = None
            if not self._actuate(cmd.v, cmd.w, period, coarse=not self.dwa.latched):
                self.stop()
                return self._result(False, "collision", "robot stuck in contact with " +
                                    ", ".join(self.collided_with), planned, replans, recoveries)
            cycle = self._cycle + 1
            est = self._sense(cycle, goal)
            self._update_costmaps(cycle, est)
            self.est_log.append(est)

    def _people_near(self, people, est) -> bool:
        if people is None or not len(people):
            return False
        return bool((np.hypot(people[:, 0] - est[0], people[:, 1] - est[1]) < self.p.people.wait_radius_m).any())

    def _path_blocked(self, path, cm: Costmap, est) -> bool:
        if len(path) < 2:
            return False
        d = np.hypot(*(path - est[:2]).T)
        i = int(np.argmin(d))
        ahead = path[i:][d[i:] < 0.5 * self.dwa.p.local_window - 0.1]
        if len(ahead) == 0:
            return False
        rc = cm.world_to_cell(ahead)  # a point off the window is unknown (cost_at's NO_INFO): blocked
        return not cm._inb(rc).all() or bool((cm.costs[rc[:, 0], rc[:, 1]] >= INSCRIBED).any())

    def _result(self, reached, stage, reason, planned: PlanResult, replans=0, recoveries=0) -> NavResult:
        return NavResult(reached, stage, reason, self.t, self.last_pose.copy(), planned.path, planned.length_m,
                         np.array(self.truth).reshape(-1, 3), np.array(self.est_log).reshape(-1, 3),
                         self.collisions, list(self.collided_with), replans, recoveries, self.max_speed,
                         dict(self.timings), self.backed_up_m, list(self.events), self.waits,
                         len(self.tracker.dynamic_ids) if self.tracker is not None else 0)


def driven_length(truth: np.ndarray) -> float:
    return path_length(truth[:, :2]) if len(truth) > 1 else 0.0
