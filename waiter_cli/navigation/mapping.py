"""Mapping a world: the ground-truth grid (for scoring), and ``build_map``, which puts the
robot at a scenario's start pose, lets it explore on its own sensors (frontier exploration,
:mod:`.explore`; the map in the frame of the start pose) and scores the map afterwards
(:mod:`.explore_score`: registration to the world, F1, coverage, trajectory error).

``truth_grid`` rasterises what a horizontal LiDAR at height ``z`` can hit (walls, table
columns, boxes and cylinders spanning ``z``). The world file is read to build the simulated
world and, after exploring, to score; never while exploring.

The start, when no scenario is given (``default_scenario``): the scenario named like the
world (``scenarios/cafe.yaml`` for ``cafe``), else the first scenario (by name) on that world;
a world without a scenario needs ``--scenario``. The robot starts exactly at the scenario's
``robot.start`` (no jitter), with its arms frozen in the folded pose (mapping never moves
them) and without the tray; sensors and physics are the scenario's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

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


def body_grid(world, resolution: float = 0.05, extra_objects=(), height: float = 1.2) -> OccupancyGrid:
    """What the robot's body meets: the truth cut every 5 cm from 0.05 m up to ``height`` (table
    tops, which the LiDAR plane passes under, included). Same cells as :func:`truth_grid`."""
    cuts = [truth_grid(world, z, resolution, extra_objects) for z in np.arange(0.05, height + 1e-9, 0.05)]
    return OccupancyGrid(np.max([c.data for c in cuts], axis=0), resolution, cuts[0].origin)


def truth_outline(world, z: float = 0.301, spacing: float = 0.01, extra_objects=()) -> np.ndarray:
    """Points every ``spacing`` along the outlines of the obstacles cut at height ``z`` (the
    exact surfaces, for registering a map without the truth grid's 5 cm quantisation)."""
    if extra_objects:
        world = world.model_copy(update={"objects": list(world.objects) + list(extra_objects)})
    boxes, circles = world_footprints(world, z)
    out = []
    for cx, cy, sx, sy, yaw in boxes:
        corners = np.array([[-sx, -sy], [sx, -sy], [sx, sy], [-sx, sy]]) / 2
        for a, b in zip(corners, np.roll(corners, -1, axis=0)):
            n = max(2, int(np.ceil(np.hypot(*(b - a)) / spacing)))
            pts = a + (b - a) * np.linspace(0, 1, n, endpoint=False)[:, None]
            c, s_ = math.cos(yaw), math.sin(yaw)
            out.append(np.stack([cx + c * pts[:, 0] - s_ * pts[:, 1], cy + s_ * pts[:, 0] + c * pts[:, 1]], -1))
    for cx, cy, r in circles:
        a = np.linspace(0, 2 * math.pi, max(8, int(np.ceil(2 * math.pi * r / spacing))), endpoint=False)
        out.append(np.stack([cx + r * np.cos(a), cy + r * np.sin(a)], -1))
    return np.concatenate(out) if out else np.zeros((0, 2))


# ---------------------------------------------------------------------------- mapping run


@dataclass
class MapResult:
    explored: object  # ExploreResult (map frame)
    truth: OccupancyGrid
    scores: dict
    start: tuple[float, float, float]  # the scenario's start pose (world)
    scenario: str
    wall_s: float = 0.0
    truth_name: str = ""

    @property
    def grid(self) -> OccupancyGrid:
        return self.explored.grid

    def registration(self, which: str = "best"):
        from .explore_score import Registration

        r = self.scores["registration"][which]
        return Registration(r["x"], r["y"], r["yaw"])

    @property
    def f1(self) -> float:
        return self.scores["f1"]["best"]["f1"]

    @property
    def coverage(self) -> float:
        return self.scores["coverage"]["reachable_free"]

    @property
    def complete(self) -> bool:
        """No reachable frontier was left and the reachable free space is covered (>= 98 %)."""
        return not self.explored.reachable_left and self.coverage >= 0.98

    def world_frame_grid(self, which: str = "from_start") -> OccupancyGrid:
        """The map resampled onto the truth grid's cells (world frame, axis-aligned), placed by
        a registration: for code that still navigates in the world frame."""
        reg = self.registration(which)
        t = self.truth
        rc = np.argwhere(np.ones(t.data.shape, bool))
        inv = reg.pose
        w = t.cell_to_world(rc)
        c, s = math.cos(-inv[2]), math.sin(-inv[2])
        d = w - inv[:2]
        m = np.stack([c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1]], -1)
        g = self.grid
        mrc = g.world_to_cell(m)
        ok = g.in_bounds(mrc)
        data = np.full(len(rc), -1, dtype=np.int8)
        data[ok] = g.data[mrc[ok, 0], mrc[ok, 1]]
        return OccupancyGrid(data.reshape(t.data.shape), t.resolution, t.origin)

    def summary(self) -> dict:
        e = self.explored
        return {"world": self.truth_name, "scenario": self.scenario,
                "start": dict(zip(("x", "y", "yaw"), self.start)),
                "map": {"frame": "start pose (the robot's base when the first scan was taken)",
                        "width": e.grid.width, "height": e.grid.height, "resolution": e.grid.resolution,
                        "origin": list(e.grid.origin), "explored_m2": round(e.explored_m2, 2)},
                "exploration": {"stop_reason": e.stop_reason, "sim_s": round(e.sim_s, 1),
                                "wall_s": round(self.wall_s, 1), "goals": len(e.goals),
                                "collisions": e.collisions, "collided_with": e.collided_with,
                                "complete": self.complete,
                                "unreachable_frontiers": self._in_world(e.unreachable),
                                "reachable_frontiers_left": self._in_world(e.reachable_left),
                                "timings_s": {k: round(v, 2) for k, v in e.timings.items()}},
                **self.scores}

    def _in_world(self, frontiers: list) -> list:
        reg = self.registration("best")
        out = []
        for f in frontiers:
            wx, wy = reg.apply([[f["x"], f["y"]]])[0]
            out.append({**f, "world_x": round(float(wx), 3), "world_y": round(float(wy), 3)})
        return out


def default_scenario(world) -> str:
    """The scenario a world is mapped from by default (see the module docstring)."""
    from waiter_cli.config.resolve import available, load_scenario
    from waiter_cli.errors import UserError
    from waiter_cli.paths import data_dirs

    names = available("scenarios")
    order = ([world.name] if world.name in names else []) + [n for n in names if n != world.name]
    for name in order:
        try:
            scen, _ = load_scenario(name, data_dirs("scenarios")[0] / "x")
        except UserError:
            continue
        if scen.world == world.name:
            return name
    raise UserError(f"world {world.name!r}: no scenario uses it; give --scenario with a robot start")


def build_map(world, scenario=None, params=None, seed: int = 0, progress=None, scenario_name: str = "") -> MapResult:
    """Explore ``world`` (a World) from ``scenario``'s robot start (a Scenario; default:
    :func:`default_scenario`) and score the map. ``params``: :class:`.explore.ExploreParams`;
    ``progress(fraction, explored_m2, text)``."""
    import time

    from waiter_cli.sim.client import open_client
    from waiter_cli.sim.world import build_world

    from . import explore_drive
    from .explore_score import score

    t_wall = time.perf_counter()
    if scenario is None:
        from waiter_cli.config.resolve import load_scenario
        from waiter_cli.paths import data_dirs

        scenario_name = default_scenario(world)
        scenario, _ = load_scenario(scenario_name, data_dirs("scenarios")[0] / "x")
    start = (scenario.robot.start.x, scenario.robot.start.y, scenario.robot.start.yaw)
    scen = scenario.model_copy(update={"tray": None, "robot": scenario.robot.model_copy(update={
        "arms": "frozen", "start_jitter": scenario.robot.start_jitter.model_copy(update={"xy": 0.0, "yaw_deg": 0.0})})})
    ss = np.random.SeedSequence([seed, 0x6D6170])
    rngs = dict(zip(("lidar", "odometry"), (np.random.default_rng(s) for s in ss.spawn(2))))
    with open_client(timestep=scen.physics.timestep) as client:
        sim = build_world(client, scen, world, None)
        explored = explore_drive.explore(sim, params, rngs, progress)
    truth = truth_grid(world, resolution=explored.grid.resolution, extra_objects=scen.extra_objects)
    outline = truth_outline(world, extra_objects=scen.extra_objects)
    body = body_grid(world, explored.grid.resolution, scen.extra_objects)
    p = params or explore_drive.ExploreParams()
    scores = score(explored, truth, reach_clearance=p.inscribed, range_max=scen.sensors.lidar.range_max,
                   truth_points=outline, body=body, play=p.play, narrow_clearance=p.narrow_inscribed)
    res = MapResult(explored, truth, scores, start, scenario_name or scenario.name, time.perf_counter() - t_wall)
    res.truth_name = world.name
    return res


def plot_map(result: MapResult, path) -> None:
    """PNG in the world frame: the map placed by the best registration, the ground truth's
    occupied cells over it, the true and estimated trajectories, the frontiers left."""
    plt = pyplot()

    g = result.world_frame_grid("best")
    img = np.full(g.data.shape + (3,), 0.6)
    img[g.data == 0] = 1.0
    img[g.data >= 65] = 0.0
    truth_occ = result.truth.data >= 65
    img[truth_occ] = 0.6 * img[truth_occ] + 0.4 * np.array([0.9, 0.1, 0.1])
    x0, y0, x1, y1 = g.bounds
    fig, ax = plt.subplots(figsize=(6, min(12.0, 6 * (y1 - y0) / (x1 - x0) * 0.9 + 1)))
    ax.imshow(img, origin="lower", extent=(x0, x1, y0, y1), interpolation="nearest")
    e, reg = result.explored, result.registration("best")
    if len(e.trajectory_truth):
        ax.plot(*e.trajectory_truth[:, :2].T, color="tab:green", lw=1.5, label="ground truth")
        ax.plot(*reg.apply(e.trajectory_est[:, :2]).T, color="tab:blue", lw=0.8, ls="--",
                label="estimate (odometry + ICP), registered")
    sx, sy, syaw = result.start
    ax.plot([sx], [sy], "o", color="black", ms=5, label="start")
    ax.arrow(sx, sy, 0.5 * math.cos(syaw), 0.5 * math.sin(syaw), color="black", width=0.03)
    if e.goals:
        ax.plot(*reg.apply(np.array(e.goals)).T, ".", color="tab:purple", ms=5, label="view points")
    for key, marker, colour, label in (("unreachable", "x", "red", "unreachable frontiers"),
                                       ("reachable_left", "o", "orange", "reachable frontiers left")):
        fs = getattr(e, key)
        if fs:
            ax.plot(*reg.apply([[f["x"], f["y"]] for f in fs]).T, marker, color=colour, ms=7, mew=2, mfc="none",
                    label=label)
    f1, cov = result.scores["f1"]["best"], result.coverage
    ax.set_title(f"{result.truth_name}: F1 {f1['f1']:.3f} (registered), coverage {100 * cov:.1f} % of reachable "
                 f"free space\nred: ground-truth obstacles", fontsize=8)
    ax.legend(fontsize=6, loc="upper right")
    ax.set_xlabel("world x (m)")
    ax.set_ylabel("world y (m)")
    save_figure(fig, path)
