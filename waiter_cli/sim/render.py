"""``waiter show``: one PNG of a scenario — a top view of the world (with a close-up of the
robot and a noise-free LiDAR scan) and what the robot's camera sees."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from waiter_cli.config.scenario import DepthNoise, RangeNoise, Scenario
from waiter_cli.config.trays import TrayModel
from waiter_cli.config.world import Box, Cylinder, Table, World

# Phoebe's footprint polygon (base_footprint frame, arms folded), from the thesis's setup
FOOTPRINT = np.array([[0.045, -0.46], [-0.278, -0.218], [-0.278, 0.218], [0.045, 0.46],
                      [0.278, 0.218], [0.278, -0.218]])
LOOK_TILT = -0.7
SKY = (200, 222, 240)


def _rot(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s], [s, c]])


def _rect(ax, cx, cy, sx, sy, yaw, **kw):
    from matplotlib.patches import Polygon

    corners = np.array([[-sx, -sy], [sx, -sy], [sx, sy], [-sx, sy]]) / 2 @ _rot(yaw).T + [cx, cy]
    ax.add_patch(Polygon(corners, closed=True, **kw))


def _draw_world(ax, world: World) -> None:
    from matplotlib.patches import Circle

    (x0, x1), (y0, y1) = world.interior.x, world.interior.y
    _rect(ax, (x0 + x1) / 2, (y0 + y1) / 2, x1 - x0, y1 - y0, 0.0, facecolor="#f4f1ea", edgecolor="none")
    if world.walls:
        t = world.walls.thickness
        for cx, cy, sx, sy in (((x0 + x1) / 2, y1 + t / 2, x1 - x0 + 2 * t, t), ((x0 + x1) / 2, y0 - t / 2, x1 - x0 + 2 * t, t),
                               (x1 + t / 2, (y0 + y1) / 2, t, y1 - y0), (x0 - t / 2, (y0 + y1) / 2, t, y1 - y0)):
            _rect(ax, cx, cy, sx, sy, 0.0, facecolor="#555555", edgecolor="none")
    for obj in world.objects:
        x, y, yaw = obj.pose.x, obj.pose.y, obj.pose.yaw
        if isinstance(obj, Table):
            tt = world.table_types[obj.type]
            col = tt.color[:3]
            if tt.top == "round":
                ax.add_patch(Circle((x, y), tt.top_size[0] / 2, facecolor=(*col, 0.35), edgecolor=col, lw=1))
            else:
                _rect(ax, x, y, *tt.top_size, yaw, facecolor=(*col, 0.35), edgecolor=col, lw=1)
            _rect(ax, x, y, tt.foot[0], tt.foot[1], yaw, facecolor="none", edgecolor=col, lw=0.6, ls="--")
            _rect(ax, x, y, *tt.column, yaw, facecolor=col, edgecolor="none")
            ax.annotate(obj.name, (x, y), xytext=(0, -tt.top_size[1] * 9 - 8), textcoords="offset points",
                        ha="center", fontsize=6, color="#333333")
        elif isinstance(obj, Box):
            _rect(ax, x, y, obj.size[0], obj.size[1], yaw, facecolor=obj.color[:3], edgecolor="k", lw=0.5)
        elif isinstance(obj, Cylinder):
            ax.add_patch(Circle((x, y), obj.radius, facecolor=obj.color[:3], edgecolor="k", lw=0.5))


def _draw_robot(ax, pose, scale_arrow=0.5) -> None:
    from matplotlib.patches import Polygon

    x, y, yaw = pose
    pts = FOOTPRINT @ _rot(yaw).T + [x, y]
    ax.add_patch(Polygon(pts, closed=True, facecolor="#3b6fb6", edgecolor="#1d3b66", alpha=0.8, lw=1))
    ax.arrow(x, y, scale_arrow * math.cos(yaw), scale_arrow * math.sin(yaw), width=0.03, head_width=0.12,
             length_includes_head=True, color="#d62728", zorder=5)


def _draw_tray(ax, T_tray: np.ndarray, info: TrayModel | None) -> None:
    yaw = math.atan2(T_tray[1, 0], T_tray[0, 0])
    x, y = T_tray[0, 3], T_tray[1, 3]
    _rect(ax, x, y, 0.36, 0.25, yaw, facecolor="#e8c15a", edgecolor="#7a5c00", lw=1, zorder=4)
    if info:
        for key, pt in info.handles.items():
            hw = T_tray[:3, :3] @ np.asarray(pt) + T_tray[:3, 3]
            ax.plot([x, hw[0]], [y, hw[1]], color="#7a5c00", lw=2, zorder=4)
            ax.plot(hw[0], hw[1], "o", ms=3, color="#b00000", zorder=6)


def render_scene(scenario: Scenario, world: World, out_png: Path) -> Path:
    from waiter_cli.report.figures import pyplot

    plt = pyplot()

    from waiter_cli.sim.camera import DepthCamera
    from waiter_cli.sim.client import open_client
    from waiter_cli.sim.lidar import Lidar
    from waiter_cli.sim.world import build_world

    out_png = Path(out_png)
    # the picture uses a far clip beyond the walls so the room looks whole (the sensor's is 5 m)
    cam_setup = scenario.sensors.camera.model_copy(update={"noise": DepthNoise(model="none"), "far": 30.0})
    lidar_setup = scenario.sensors.lidar.model_copy(update={"noise": RangeNoise(model="none")})
    rng = np.random.default_rng(0)
    with open_client(timestep=scenario.physics.timestep) as client:
        sim = build_world(client, scenario, world, rng)
        pose = sim.robot.base_pose()
        T_tray = sim.tray_pose() if sim.tray_id is not None else None
        lidar = Lidar(client, lidar_setup, sim.robot.body)
        T_lidar = sim.robot.link_pose("hokuyo_link")
        pts = lidar.scan_points(lidar.scan(T_lidar))
        pts_w = pts @ T_lidar[:2, :2].T + T_lidar[:2, 3]
        cam = DepthCamera(client, cam_setup, with_rgb=True)
        pan, tilt = scenario.robot.ptu.pan, scenario.robot.ptu.tilt
        views = [(f"camera, PTU pan {pan:.2f} tilt {tilt:.2f}", cam.capture(sim.robot.link_pose("xtion_optical_frame")))]
        if abs(tilt) < 1e-9:
            sim.robot.set_ptu(pan, LOOK_TILT, reset=True)
            views.append((f"camera, PTU pan {pan:.2f} tilt {LOOK_TILT} (looking at the tray)",
                          cam.capture(sim.robot.link_pose("xtion_optical_frame"))))

    fig = plt.figure(figsize=(15, 9.5), dpi=110)
    gs = fig.add_gridspec(len(views), 3, width_ratios=[1.0, 1.1, 1.6])
    ax = fig.add_subplot(gs[:, 0])
    _draw_world(ax, world)
    _draw_robot(ax, pose)
    if T_tray is not None:
        _draw_tray(ax, T_tray, sim.tray_model)
    ax.plot(pts_w[:, 0], pts_w[:, 1], ".", ms=1, color="#2ca02c", zorder=7)
    ax.set_aspect("equal")
    (x0, x1), (y0, y1) = world.interior.x, world.interior.y
    ax.set_xlim(x0 - 0.4, x1 + 0.4)
    ax.set_ylim(y0 - 0.4, y1 + 0.4)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"world {world.name}: top view", fontsize=10)
    ax.grid(True, lw=0.3, alpha=0.5)

    zx = fig.add_subplot(gs[:, 1])
    _draw_world(zx, world)
    zx.plot(pts_w[:, 0], pts_w[:, 1], ".", ms=1.5, color="#2ca02c", zorder=7, label="LiDAR scan (no noise)")
    _draw_robot(zx, pose, 0.4)
    if T_tray is not None:
        _draw_tray(zx, T_tray, sim.tray_model)
    zx.set_aspect("equal")
    cx, cy = pose[0], pose[1]
    zx.set_xlim(cx - 2.6, cx + 2.6)
    zx.set_ylim(cy - 2.6, cy + 3.6)
    zx.set_title(f"close-up: robot at ({pose[0]:.2f}, {pose[1]:.2f}, yaw {math.degrees(pose[2]):.0f} deg)",
                 fontsize=10)
    zx.legend(loc="upper left", fontsize=7, markerscale=6)
    zx.grid(True, lw=0.3, alpha=0.5)

    for i, (title, frame) in enumerate(views):
        cx_ = fig.add_subplot(gs[i, 2])
        img = frame.rgb.copy()
        img[frame.segmentation < 0] = SKY  # nothing there (above the walls): paint a sky
        cx_.imshow(img)
        cx_.set_title(title, fontsize=9)
        cx_.set_xticks([])
        cx_.set_yticks([])
    fig.suptitle(f"scenario {scenario.name}: {scenario.description}", fontsize=11)
    fig.tight_layout()
    out_png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_png)
    plt.close(fig)
    return out_png
