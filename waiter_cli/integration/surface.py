"""The look at the target table: its surface as a plane in the depth cloud.

The PTU points at the table (``params.place.look``), one depth frame is taken and expressed
in the base frame by the robot's kinematics; the points over the table's outline from the
map (shrunk by 2 cm) and below the carried tray's bottom (the tray itself is in view) are
fitted with the perception pipeline's RANSAC plane. The surface height must agree with the
map within ``surface_tolerance_m`` (else ``Failure("surface", ...)``: a table that is not where
the map says is refused before the arms move); the place then lowers the tray onto the height
found (``manipulation.skills.place(..., surface_z)``, a guarded lowering that stops when the
table carries the tray). The height found is the row's ``surface_err_mm``.

Where: GoToTable looks from the pre-stance ``carry.back_m`` short of the table, before the
straight docking brings the held tray over the top (at the final stance the tray hides
nearly all of a small top from the camera: measured, 0 points over it in some trials); the
height is in the base frame, which the straight docking only moves in the plane, so the
belief carries it unchanged to PlaceTray (odometry holds the heading). PlaceTray looks again
from the final stance only if that first look found nothing.
"""

from __future__ import annotations

import math

import numpy as np

from waiter_cli.skills import Failure


def perceive_surface(t, table: str, belief, picked, stream: str = "surface", where: str = ""):
    """The surface height (base frame, m) or a Failure; ``where``: the stance, for the message."""
    from waiter_cli.kinematics.phoebe import shared_kinematics
    from waiter_cli.perception.params import PlaneParams
    from waiter_cli.perception.stages import ransac_plane
    from waiter_cli.sim.camera import DepthCamera, camera_pose_world, to_frame

    from .geometry import table_top

    sim, p = t.sim, t.p
    look = p.place.look
    if stream == "surface":
        t.edge = None
    pan0, tilt0 = sim.robot.ptu_angles()
    sim.robot.set_ptu(look.pan, look.tilt)
    sim.step_seconds(p.ptu_settle_s)
    t.phase("look", p.ptu_settle_s)
    cam = DepthCamera(sim.client, sim.scenario.sensors.camera)
    frame = cam.capture(camera_pose_world(sim), t.ctx.rng(f"camera/{stream}"))
    T_cam = shared_kinematics().camera_pose(*sim.robot.ptu_angles())
    pts = to_frame(frame.points, T_cam)
    sim.robot.set_ptu(pan0, tilt0)
    # the table's outline from the map, in the base frame the robot believes
    bx, by, byaw = belief
    top = table_top(sim.world, table)
    c, s = math.cos(byaw), math.sin(byaw)
    wx, wy = bx + c * pts[:, 0] - s * pts[:, 1], by + s * pts[:, 0] + c * pts[:, 1]
    inside = top.distance(np.stack([wx, wy], axis=1)) <= 0.0
    if top.radius > 0:
        inside &= np.hypot(wx - top.x, wy - top.y) <= top.radius - 0.02
    else:
        loc_x = np.abs(math.cos(top.yaw) * (wx - top.x) + math.sin(top.yaw) * (wy - top.y))
        loc_y = np.abs(-math.sin(top.yaw) * (wx - top.x) + math.cos(top.yaw) * (wy - top.y))
        inside &= (loc_x <= top.half[0] - 0.02) & (loc_y <= top.half[1] - 0.02)
    tray_bottom = float(picked.held.tray_in_base[2, 3] + p.manipulation.sequence.lift_m)  # as the pick believes
    cand = pts[inside & (pts[:, 2] > 0.2) & (pts[:, 2] < tray_bottom - 0.01)]
    plane = ransac_plane(cand, PlaneParams(iterations=200, threshold=0.004, max_tilt_deg=10.0, min_inliers=50),
                         t.ctx.rng(f"ransac/{stream}")) if len(cand) >= 50 else None
    t.metrics[f"{stream}_points"] = int(len(cand))
    if plane is None:
        return Failure("surface", f"{table}'s surface not found in the depth cloud{where} ({len(cand)} points over it)")
    z = float(plane.centre[2])
    if stream == "surface" and p.place.dock_to_edge:  # the pre-stance's look: the docking may follow the edge seen
        t.edge = near_edge(t, top, belief, pts, z, (frame.depth, T_cam, sim.scenario.sensors.camera))
    mapped = sim.world.surface_height(table)
    t.metrics["surface_err_mm"] = round(1000 * (z - mapped), 2)
    if abs(z - mapped) > p.place.surface_tolerance_m:
        return Failure("surface", f"{table}'s surface seen at {z:.3f} m{where}, the map says {mapped:.3f} m")
    return z



def near_edge(t, top, belief, pts, z: float, view) -> float | None:
    """How much further (m, along the heading) the top's near edge is than the map puts it
    from the believed pose, or None (too little of it seen). Per 2 cm lateral bin the
    nearest point at the surface's height (within ``place.edge_search_m`` of the map's
    outline) against the nearest point of the map's outline there; a bin counts only if the
    camera could see that edge within ``place.edge_max_m`` either way (``view``: the depth
    image, the camera pose in the base frame, its setup): both ends inside the image and
    nothing nearer in front of them (the held tray and the arms hide the edge behind them).
    The median over the bins is the answer. The row's ``edge_dx_mm``, ``edge_bins``;
    ``edge_truth_dx_mm``: the belief's true error along the heading (scoring only)."""
    from waiter_cli.sim.camera import intrinsics

    p = t.p.place
    bx, by, byaw = belief
    c, s = math.cos(byaw), math.sin(byaw)
    at = pts[np.abs(pts[:, 2] - z) < 0.008]
    wx, wy = bx + c * at[:, 0] - s * at[:, 1], by + s * at[:, 0] + c * at[:, 1]
    at = at[top.distance(np.stack([wx, wy], axis=1)) <= p.edge_search_m]
    rim = top.boundary(720)
    ex, ey = rim[:, 0] - bx, rim[:, 1] - by
    rim = np.stack([c * ex + s * ey, -s * ex + c * ey], axis=1)  # the map's outline in the believed base frame
    depth, T_cam, setup = view
    K = intrinsics(setup.width, setup.height, setup.hfov)
    T_inv = np.linalg.inv(T_cam)

    def visible(x: float, y: float) -> bool:
        q = T_inv @ np.array([x, y, z, 1.0])
        if q[2] <= 0.1:
            return False
        u, v = K[0, 0] * q[0] / q[2] + K[0, 2], K[1, 1] * q[1] / q[2] + K[1, 2]
        if not (8 <= u < setup.width - 8 and 8 <= v < setup.height - 8):
            return False
        patch = depth[int(v) - 2:int(v) + 3, int(u) - 2:int(u) + 3]
        seen = patch[np.isfinite(patch)]  # a shadow (no depth) may be the held tray's
        return bool(len(seen) >= patch.size // 2 and np.all(seen > q[2] - 0.03))  # nothing in front of it

    diffs = []
    for lo in np.arange(-0.6, 0.6, 0.02):
        seen = at[(at[:, 1] >= lo) & (at[:, 1] < lo + 0.02), 0]
        mapped = rim[(rim[:, 1] >= lo) & (rim[:, 1] < lo + 0.02), 0]
        if len(seen) < 5 or not len(mapped):
            continue
        x0, y0 = float(np.min(mapped)), lo + 0.01
        if visible(x0 - p.edge_max_m, y0) and visible(x0 + p.edge_max_m, y0):
            diffs.append(float(np.min(seen)) - x0)
    t.metrics["edge_bins"] = len(diffs)
    T = t.sim.base_matrix()  # scoring only: the true along-heading error of the belief
    t.metrics["edge_truth_dx_mm"] = round(1000 * (c * (bx - T[0, 3]) + s * (by - T[1, 3])), 1)
    if len(diffs) < 3:
        return None
    dx = float(np.median(diffs))
    t.metrics["edge_dx_mm"] = round(1000 * dx, 1)
    return dx
