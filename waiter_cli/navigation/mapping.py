"""Mapping (sim side): the ground-truth grid of a world, and the exploration + mapping loop.

``truth_grid`` rasterises what a horizontal LiDAR at height ``z`` can hit (walls, table
columns, boxes and cylinders spanning ``z``). ``build_map`` drives the robot on its wheels
along a coverage route (waypoints through the free space of the world, driven with the
global planner and DWA on the map being built) while integrating LiDAR scans into a 0.05 m
log-odds grid at the pose of noisy wheel odometry corrected by scan-to-map ICP.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from waiter_cli.report.figures import pyplot, save_figure

from .grid import OccupancyGrid, rasterise_world


def world_footprints(world, z: float) -> tuple[list, list]:
    """(boxes, circles) of the world's obstacles cut at height ``z`` (walls included)."""
    from waiter_cli.config.world import Box, Cylinder, Table

    boxes, circles = [], []
    (x0, x1), (y0, y1) = world.interior.x, world.interior.y
    if world.walls is not None and z <= world.walls.height:
        t = world.walls.thickness
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        lx, ly = (x1 - x0) + 2 * t, (y1 - y0)
        boxes += [(cx, y1 + t / 2, lx, t, 0.0), (cx, y0 - t / 2, lx, t, 0.0),
                  (x1 + t / 2, cy, t, ly, 0.0), (x0 - t / 2, cy, t, ly, 0.0)]
    for obj in world.objects:
        if isinstance(obj, Table):
            tt = world.table_types[obj.type]
            z0 = obj.pose.z
            parts = [((tt.foot[0], tt.foot[1]), z0, z0 + tt.foot[2], "box"),
                     ((tt.column[0], tt.column[1]), z0 + tt.foot[2], z0 + tt.height - tt.top_thickness, "box"),
                     (tt.top_size, z0 + tt.height - tt.top_thickness, z0 + tt.height, tt.top)]
            for size, lo, hi, kind in parts:
                if lo <= z <= hi:
                    if kind == "round":
                        circles.append((obj.pose.x, obj.pose.y, size[0] / 2))
                    else:
                        boxes.append((obj.pose.x, obj.pose.y, size[0], size[1], obj.pose.yaw))
        elif isinstance(obj, Box):
            if abs(z - obj.pose.z) <= obj.size[2] / 2:
                boxes.append((obj.pose.x, obj.pose.y, obj.size[0], obj.size[1], obj.pose.yaw))
        elif isinstance(obj, Cylinder):
            if abs(z - obj.pose.z) <= obj.height / 2:
                circles.append((obj.pose.x, obj.pose.y, obj.radius))
    return boxes, circles


def map_bounds(world, margin: float = 0.5, resolution: float = 0.05) -> tuple[float, float, float, float]:
    """Grid bounds: the interior plus the walls plus ``margin``, laid out so that the
    interior's edges (the wall faces) fall on cell CENTRES (the origin is the interior's
    corner minus a whole number of cells and a half). A wall face on a cell boundary would
    make the mapped wall one cell thicker on the free side or not, depending on the range
    noise, and shift scan matching against cell centres by half a cell (2.5 cm)."""
    t = world.walls.thickness if world.walls is not None else 0.0
    (x0, x1), (y0, y1) = world.interior.x, world.interior.y
    nx0, ny0 = math.ceil((t + margin) / resolution), math.ceil((t + margin) / resolution)
    ox, oy = x0 - (nx0 + 0.5) * resolution, y0 - (ny0 + 0.5) * resolution
    w = math.ceil((x1 + t + margin - ox) / resolution)
    h = math.ceil((y1 + t + margin - oy) / resolution)
    return (round(ox, 9), round(oy, 9), round(ox + w * resolution, 9), round(oy + h * resolution, 9))


def truth_grid(world, z: float = 0.301, resolution: float = 0.05, extra_objects=()) -> OccupancyGrid:
    """The ground-truth occupancy grid at the LiDAR's height (cells the obstacles touch)."""
    if extra_objects:
        world = world.model_copy(update={"objects": list(world.objects) + list(extra_objects)})
    boxes, circles = world_footprints(world, z)
    return rasterise_world(boxes, circles, map_bounds(world, resolution=resolution), resolution)


# ---------------------------------------------------------------------------- mapping loop


@dataclass
class MapParams:
    resolution: float = 0.05
    max_vel_x: float = 0.5
    max_rot: float = 1.0
    acc_x: float = 1.0
    acc_theta: float = 2.0
    controller_hz: float = 10.0
    scan_hz: float = 5.0
    spacing: float = 2.5  # coverage waypoints every `spacing` metres ...
    inset: float = 1.5  # ... at least `inset` from the interior's edges
    clearance: float = 0.95
    waypoint_tolerance: float = 0.3
    waypoint_timeout_s: float = 40.0
    reference_every_s: float = 1.0
    timeout_s: float = 900.0


@dataclass
class MapResult:
    grid: OccupancyGrid
    truth: OccupancyGrid
    f1: object
    f1_observed: object
    trajectory_truth: np.ndarray
    trajectory_est: np.ndarray
    odometry_only: np.ndarray
    waypoints: np.ndarray
    reached: int
    sim_s: float
    final_error_m: float
    final_yaw_error: float
    rms_error_m: float
    max_error_m: float
    odom_final_error_m: float
    timings: dict = field(default_factory=dict)


def coverage_waypoints(world, spacing: float, inset: float) -> np.ndarray:
    """A boustrophedon of points over the interior (rows along x, every ``spacing``)."""
    (x0, x1), (y0, y1) = world.interior.x, world.interior.y
    xs = np.linspace(x0 + inset, x1 - inset, max(2, int(round((x1 - x0 - 2 * inset) / spacing)) + 1))
    ys = np.linspace(y0 + inset, y1 - inset, max(2, int(round((y1 - y0 - 2 * inset) / spacing)) + 1))
    pts = []
    for i, y in enumerate(ys):
        row = xs if i % 2 == 0 else xs[::-1]
        pts += [(x, y) for x in row]
    return np.array(pts)


def _clearance_start(world, truth: OccupancyGrid) -> tuple[float, float, float]:
    """The free point of the interior farthest from any obstacle (placement, from the world file)."""
    from scipy import ndimage

    d = ndimage.distance_transform_edt(truth.data < 65)
    (x0, x1), (y0, y1) = world.interior.x, world.interior.y
    xy = truth.cell_to_world(np.argwhere(np.ones_like(d, dtype=bool))).reshape(d.shape + (2,))
    inside = (xy[..., 0] > x0) & (xy[..., 0] < x1) & (xy[..., 1] > y0) & (xy[..., 1] < y1)
    d = np.where(inside, d, -1)
    r, c = np.unravel_index(int(np.argmax(d)), d.shape)
    x, y = truth.cell_to_world([r, c])
    return float(x), float(y), 0.0


def build_map(world, scenario=None, params: MapParams | None = None, seed: int = 0, start=None,
              progress=None) -> MapResult:
    """Explore ``world`` (a World) with the robot and build its occupancy grid.

    ``scenario`` gives the sensors and physics (default: a plain one on this world);
    ``progress(fraction, text)`` is called as the route advances."""
    import time

    from waiter_cli.config.scenario import Scenario
    from waiter_cli.sim.client import open_client
    from waiter_cli.sim.odometry import WheelOdometry
    from waiter_cli.sim.robot import WHEEL_RADIUS, WHEEL_SEPARATION
    from waiter_cli.sim.world import build_world

    from .costmap import Costmap
    from .dwa import DWAParams, DWAPlanner
    from .grid import LogOddsMap, occupied_f1
    from .localisation import compose, relative
    from .navigator import _ramp
    from .scanmatch import surface_points
    from .planner import START_IN_COLLISION, plan
    from .scanmatch import ScanReference, match, scan_points

    mp = params or MapParams()
    truth = truth_grid(world, resolution=mp.resolution)
    if start is None:
        start = _clearance_start(world, truth)
    scen = scenario or Scenario(name=f"map_{world.name}", world=world.name, tray=None)
    scen = scen.model_copy(update={"tray": None, "robot": scen.robot.model_copy(update={
        "start": scen.robot.start.model_copy(update={"x": start[0], "y": start[1], "yaw": start[2]}),
        "start_jitter": scen.robot.start_jitter.model_copy(update={"xy": 0.0, "yaw_deg": 0.0})})})
    ss = np.random.SeedSequence([seed, 0x6D6170])
    r_lidar, r_odom = (np.random.default_rng(s) for s in ss.spawn(2))
    lmap = LogOddsMap.from_bounds(map_bounds(world, resolution=mp.resolution), mp.resolution)
    timings = {"physics_s": 0.0, "lidar_s": 0.0, "matching_s": 0.0, "mapping_s": 0.0, "planning_s": 0.0}
    with open_client(timestep=scen.physics.timestep) as client:
        sim = build_world(client, scen, world, None)
        robot = sim.robot
        lidar = sim.make_lidar()
        T_bl = robot.link_pose_in_base("hokuyo_link")
        laser = np.array([T_bl[0, 3], T_bl[1, 3], math.atan2(T_bl[1, 0], T_bl[0, 0])])
        odom = WheelOdometry(WHEEL_RADIUS, WHEEL_SEPARATION, scen.sensors.odometry.slip_sigma, r_odom,
                             start=(0.0, 0.0, 0.0), wheel_angles=robot.wheel_angles())
        est0 = np.array(start, dtype=float)  # the map frame is the start pose (as in gmapping)
        anchor = (est0.copy(), np.zeros(3))
        dwa = DWAPlanner(DWAParams(max_vel_x=mp.max_vel_x, max_rot=mp.max_rot, acc_x=mp.acc_x,
                                   acc_theta=mp.acc_theta, occdist_bias=0.01, xy_goal_tolerance=mp.waypoint_tolerance,
                                   controller_frequency=mp.controller_hz))
        state = {"t": 0.0, "v": 0.0, "w": 0.0, "ref": None, "ref_t": -1e9}
        truth_log, est_log, odo_log = [], [], []

        def sensor_of(pose):
            c, s = math.cos(pose[2]), math.sin(pose[2])
            return (pose[0] + c * laser[0] - s * laser[1], pose[1] + s * laser[0] + c * laser[1], pose[2] + laser[2])

        def sense_and_map():
            nonlocal anchor
            odom.update(*robot.wheel_angles())
            o = np.asarray(odom.pose)
            est = compose(anchor[0], relative(anchor[1], o))
            t0 = time.perf_counter()
            ranges = lidar.scan(sim.lidar_pose(), r_lidar)
            timings["lidar_s"] += time.perf_counter() - t0
            t0 = time.perf_counter()
            if state["ref"] is not None:
                pts = scan_points(sensor_of(est), ranges, lidar.angles, lidar.setup.range_max)
                res = match(pts, state["ref"], max_corr_dist=0.3, max_correction=(0.3, 0.15))
                if res.ok:
                    c, s = math.cos(res.dyaw), math.sin(res.dyaw)
                    est = np.array([c * est[0] - s * est[1] + res.dx, s * est[0] + c * est[1] + res.dy,
                                    (est[2] + res.dyaw + math.pi) % (2 * math.pi) - math.pi])
                    anchor = (est.copy(), o.copy())
            timings["matching_s"] += time.perf_counter() - t0
            t0 = time.perf_counter()
            lmap.integrate_scan(sensor_of(est), ranges, lidar.angles, lidar.setup.range_max,
                                range_min=lidar.setup.range_min, max_free_range=12.0)
            if state["t"] - state["ref_t"] >= mp.reference_every_s:
                pts = surface_points(lmap.to_occupancy())
                if len(pts) >= 10:
                    state["ref"], state["ref_t"] = ScanReference(pts), state["t"]
            timings["mapping_s"] += time.perf_counter() - t0
            truth_log.append(robot.base_pose())
            est_log.append(est)
            odo_log.append(compose(est0, o))
            return est

        def actuate(v_cmd, w_cmd):
            t0 = time.perf_counter()
            dt = sim.time_step
            n = max(1, int(round(1.0 / mp.controller_hz / dt)))
            for _ in range(n):
                state["v"] = _ramp(state["v"], v_cmd, mp.acc_x * dt)
                state["w"] = _ramp(state["w"], w_cmd, mp.acc_theta * dt)
                robot.drive(state["v"], state["w"])
                sim.step(1)
            state["t"] += n * dt
            timings["physics_s"] += time.perf_counter() - t0

        def costmap_now() -> Costmap:
            g = lmap.to_occupancy()
            # keep the robot centre `clearance` from everything the LiDAR sees: the mapper has
            # no camera, and a table column seen at 0.3 m carries a 0.913 m top the robot
            # (circumscribed radius 0.46 m) must not drive under
            return (Costmap.from_grid(g, inscribed_radius=mp.clearance, inflation_radius=mp.clearance + 0.3,
                                      cost_scaling=5.0),
                    Costmap.from_grid(g, inscribed_radius=0.6, inflation_radius=0.9, cost_scaling=5.0))

        # a first look around: one turn in place
        est = sense_and_map()
        turned = 0.0
        while turned < 2 * math.pi:
            actuate(0.0, 0.8)
            prev = est[2]
            est = sense_and_map()
            turned += abs((est[2] - prev + math.pi) % (2 * math.pi) - math.pi)
        waypoints = coverage_waypoints(world, mp.spacing, mp.inset)
        reached = 0
        every = max(1, int(round(mp.controller_hz / mp.scan_hz)))
        for k, wp in enumerate(waypoints):
            if progress:
                progress(k / len(waypoints), f"waypoint {k + 1}/{len(waypoints)}")
            if state["t"] > mp.timeout_s:
                break
            t_start, path, cycle = state["t"], None, 0
            dwa.reset()
            cm = None
            while state["t"] - t_start < mp.waypoint_timeout_s:
                if cycle % 10 == 0 or path is None:
                    t0 = time.perf_counter()
                    cm_plan, cm = costmap_now()
                    r = plan(cm_plan, est[:2], wp, "astar", allow_unknown=True)
                    if not r.ok and r.reason == START_IN_COLLISION:  # closer than `clearance`: get out first
                        r = plan(cm, est[:2], wp, "astar", allow_unknown=True)
                    timings["planning_s"] += time.perf_counter() - t0
                    if not r.ok:
                        break  # the waypoint is in or behind an obstacle: skip it
                    path = r.path
                cmd = dwa.compute(est, (state["v"], state["w"]), path, cm.window(est[:2], 5.0), None)
                if cmd.goal_reached or np.hypot(*(est[:2] - wp)) < mp.waypoint_tolerance:
                    reached += 1
                    break
                actuate(cmd.v, cmd.w)
                cycle += 1
                if cycle % every == 0:
                    est = sense_and_map()
                else:
                    odom.update(*robot.wheel_angles())
                    est = compose(anchor[0], relative(anchor[1], np.asarray(odom.pose)))
        for _ in range(10):
            actuate(0.0, 0.0)
        est = sense_and_map()
        if progress:
            progress(1.0, "done")
    grid = lmap.to_occupancy()
    tl, el, ol = np.array(truth_log), np.array(est_log), np.array(odo_log)
    err = np.hypot(*(tl[:, :2] - el[:, :2]).T)
    yaw_err = abs((tl[-1, 2] - el[-1, 2] + math.pi) % (2 * math.pi) - math.pi)
    return MapResult(grid, truth, occupied_f1(grid, truth), occupied_f1(grid, truth, observed_only=True), tl, el, ol,
                     waypoints, reached, state["t"], float(err[-1]), float(yaw_err), float(np.sqrt(np.mean(err**2))),
                     float(err.max()), float(np.hypot(*(tl[-1, :2] - ol[-1, :2]))), timings)


def plot_map(result: MapResult, path) -> None:
    """PNG of the map with the true, estimated and odometry-only trajectories."""
    plt = pyplot()

    g = result.grid
    img = np.full(g.data.shape, 0.6)
    img[g.data == 0] = 1.0
    img[g.data >= 65] = 0.0
    x0, y0, x1, y1 = g.bounds
    fig, ax = plt.subplots(figsize=(6, 6 * (y1 - y0) / (x1 - x0) * 0.9 + 1))
    ax.imshow(img, cmap="gray", origin="lower", extent=(x0, x1, y0, y1), vmin=0, vmax=1)
    ax.plot(*result.odometry_only[:, :2].T, color="tab:orange", lw=0.8, label="odometry only")
    ax.plot(*result.trajectory_truth[:, :2].T, color="tab:green", lw=1.5, label="ground truth")
    ax.plot(*result.trajectory_est[:, :2].T, color="tab:blue", lw=0.8, ls="--", label="estimate (odometry + ICP)")
    ax.plot(*result.waypoints.T, "x", color="tab:red", ms=4, label="coverage waypoints")
    ax.set_title(f"F1 {result.f1.f1:.3f} (observed {result.f1_observed.f1:.3f}), final error "
                 f"{1000 * result.final_error_m:.0f} mm", fontsize=9)
    ax.legend(fontsize=7, loc="upper right")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    save_figure(fig, path)
