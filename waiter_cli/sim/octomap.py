"""An octomap-like obstacle in the planning scene, built from the robot's depth camera cloud.

The thesis's MoveIt planned in a scene holding an octomap of the Xtion's cloud
(``phoebe_moveit_config``: ``sensors_3d.yaml`` PointCloudOctomapUpdater, ``max_range`` 3.5 m,
``padding_offset`` 0.1, ``padding_scale`` 1.0, ``max_update_rate`` 1 Hz;
``sensor_manager.launch.xml``: ``octomap_frame`` base_footprint, ``octomap_resolution`` 0.025).
``update`` stands for one of its updates: the perceived cloud (base frame) binned into
2.5 cm cells of a grid fixed in base_footprint, every cell within the self filter's padding of
the robot model at the measured joints dropped (MoveIt's updater clears the cells of points on
the padded robot), the rest put into the scene as boxes. What the camera did not see is not in
it. Differences: each update holds one frame (MoveIt's octomap keeps occupied cells until a
ray clears them); the cells are filtered by their centres, not point by point; and the points on
the tops of the tables the scene already holds as boxes are left out (``off_tables``): a 2.5 cm
cell of a table top reaches up to 2.5 cm above it, and whether a wrist 2-3 cm above the top
clears it is a matter of millimetres of collision geometry, which waiter's arm model does not
share with the thesis's (docs/fidelity.md, "The octomap").
"""

from __future__ import annotations

import numpy as np
import pybullet as p

LINKS_PER_BODY = 120  # PyBullet's createMultiBody takes at most 128 links per call


def cells(points_base: np.ndarray, resolution: float, max_range: float, origin=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Centres (N, 3) of the grid cells holding at least one point within ``max_range`` of
    ``origin`` (the camera); the grid is aligned with the frame of ``points_base``."""
    pts = np.asarray(points_base, float).reshape(-1, 3)
    pts = pts[np.isfinite(pts).all(axis=1)]
    pts = pts[np.linalg.norm(pts - np.asarray(origin, float), axis=1) <= max_range]
    if not len(pts):
        return np.zeros((0, 3))
    keys = np.unique(np.floor(pts / resolution).astype(np.int64), axis=0)
    return (keys + 0.5) * resolution


def off_tables(points_base: np.ndarray, world, names, T_world_base: np.ndarray, above: float) -> np.ndarray:
    """The points less those on the tops of the world tables ``names`` (the map's tables, which the
    planning scene already holds as boxes): the top's slab grown by ``above`` (its edges and its
    noisy surface points). Anything standing on a table, and what is under the top, stays."""
    from waiter_cli.config.world import Table

    pts = np.asarray(points_base, float).reshape(-1, 3)
    world_pts = pts @ T_world_base[:3, :3].T + T_world_base[:3, 3]
    drop = np.zeros(len(pts), bool)
    for name in names:
        obj = world.object(name)
        if not isinstance(obj, Table):
            continue
        tt = world.table_types[obj.type]
        c, s = np.cos(obj.pose.yaw), np.sin(obj.pose.yaw)
        dx, dy = world_pts[:, 0] - obj.pose.x, world_pts[:, 1] - obj.pose.y
        u, v = c * dx + s * dy, -s * dx + c * dy
        a, b = tt.top_size[0] / 2 + above, tt.top_size[1] / 2 + above
        inside = (u / a) ** 2 + (v / b) ** 2 <= 1.0 if tt.top == "round" else (np.abs(u) <= a) & (np.abs(v) <= b)
        top = world.surface_height(name)
        drop |= inside & (world_pts[:, 2] <= top + above) & (world_pts[:, 2] >= top - tt.top_thickness - above)
    return pts[~drop]


class Octomap:
    """The cells as fixed boxes in a ``PlanningScene``'s client (obstacles ``octomap<i>``)."""

    def __init__(self, scene, resolution: float = 0.025, padding: float = 0.1):
        self.scene, self.resolution, self.padding = scene, resolution, padding
        self.bodies: list[int] = []
        self.n_cells = 0

    def clear(self) -> None:
        for i, b in enumerate(self.bodies):
            p.removeBody(b, physicsClientId=self.scene.client)
            self.scene.obstacles.pop(f"octomap{i}", None)
        self.bodies, self.n_cells = [], 0

    def _build(self, centres_world: np.ndarray) -> list[int]:
        c = self.scene.client
        half = self.resolution / 2
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[half] * 3, physicsClientId=c)
        out = []
        for k in range(0, len(centres_world), LINKS_PER_BODY):
            chunk = centres_world[k:k + LINKS_PER_BODY]
            base = chunk[0]
            n = len(chunk) - 1
            out.append(p.createMultiBody(
                baseMass=0, baseCollisionShapeIndex=shape, basePosition=base.tolist(),
                linkMasses=[0] * n, linkCollisionShapeIndices=[shape] * n, linkVisualShapeIndices=[-1] * n,
                linkPositions=(chunk[1:] - base).tolist(), linkOrientations=[[0, 0, 0, 1]] * n,
                linkInertialFramePositions=[[0, 0, 0]] * n, linkInertialFrameOrientations=[[0, 0, 0, 1]] * n,
                linkParentIndices=[0] * n, linkJointTypes=[p.JOINT_FIXED] * n, linkJointAxis=[[0, 0, 1]] * n,
                physicsClientId=c))
        return out

    def update(self, centres_base: np.ndarray, q_right, q_left) -> int:
        """Replace the map by these cells (base frame), less those within ``padding`` of the
        robot at (q_right, q_left); returns how many cells the scene now holds."""
        self.clear()
        if not len(centres_base):
            return 0
        T = self.scene.T_world_base
        world = centres_base @ T[:3, :3].T + T[:3, 3]
        self.scene.set_arms(q_right, q_left)
        bodies = self._build(world)
        near = set()
        for k, b in enumerate(bodies):  # the self filter: cells the padded robot reaches
            for cp in p.getClosestPoints(self.scene.robot, b, self.padding, physicsClientId=self.scene.client):
                near.add(k * LINKS_PER_BODY + cp[4] + 1)  # link -1 is the chunk's first cell
        for b in bodies:
            p.removeBody(b, physicsClientId=self.scene.client)
        keep = np.array([i for i in range(len(world)) if i not in near], dtype=int)
        if not len(keep):
            return 0
        self.bodies = self._build(world[keep])
        for i, b in enumerate(self.bodies):
            self.scene.obstacles[f"octomap{i}"] = b
        self.n_cells = len(keep)
        return self.n_cells
