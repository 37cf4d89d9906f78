"""The planning scene: a separate PyBullet DIRECT client used only for collision checks.

It holds what the robot believes: the static world (the map), Phoebe with a fixed base at
the base pose it believes it is at (``set_base_pose``; the real base may be a few mm /
degrees off), and the tray at the pose PERCEIVED from the two detected handle points (never
the ground truth). Validity of a joint configuration = no contact (within ``margin``)
between the robot and the obstacles (the tray table, the tray) and no self-collision
between the arms or an arm and the body, except for an allowed-collision list (links of one
arm within two joints of each other, the fingers with their wrist, and pairs already
touching in the reference "down" pose), as in MoveIt's SRDF. The dense re-check of a path
is ``manipulation.planner.path_valid`` over ``checker``.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pybullet as p

from waiter_cli.kinematics.phoebe import ARM_JOINTS, DOWN_RIGHT, mirror_right_to_left, urdf_path
from waiter_cli.paths import robot_models_dir
from waiter_cli.sim.client import connect

FINGERS = {s: (f"{s}_arm_gripper_finger1_joint", f"{s}_arm_gripper_finger2_joint") for s in ("right", "left")}


def _chain_links(side: str) -> list[str]:
    return [f"{side}_arm_base_link"] + [j.replace("_joint", "_link") for j in ARM_JOINTS[side]]


class PlanningScene:
    def __init__(self, world, base_pose=(0.0, 0.0, 0.0), tray_urdf: str | None = None,
                 tray_pose_world: np.ndarray | None = None, obstacles=("tray_table",), margin: float = 0.004):
        from waiter_cli.sim.world import _build_static

        self.client = connect(False)
        self.margin = margin
        self.bodies = _build_static(self.client, world)
        self.obstacles = {n: self.bodies[n] for n in obstacles if n in self.bodies}
        self.robot = p.loadURDF(str(urdf_path()), [0.0, 0.0, 0.0], [0, 0, 0, 1],
                                useFixedBase=True, flags=p.URDF_USE_SELF_COLLISION, physicsClientId=self.client)
        self.set_base_pose(*base_pose)
        self.joint_index, self.link_name = {}, {-1: "base_footprint"}
        for j in range(p.getNumJoints(self.robot, physicsClientId=self.client)):
            info = p.getJointInfo(self.robot, j, physicsClientId=self.client)
            self.joint_index[info[1].decode()] = j
            self.link_name[j] = info[12].decode()
        self.arm_idx = {s: [self.joint_index[n] for n in ARM_JOINTS[s]] for s in ARM_JOINTS}
        self.tray = None
        if tray_urdf is not None and tray_pose_world is not None:
            self.set_tray(tray_urdf, tray_pose_world)
        self.set_fingers(-0.010)
        self.allowed = self._allowed_pairs()

    def close(self) -> None:
        if p.isConnected(physicsClientId=self.client):
            p.disconnect(physicsClientId=self.client)

    def set_base_pose(self, x: float, y: float, yaw: float) -> None:
        """Put the robot model at the base pose the robot believes (world frame); updates
        ``T_world_base``. The static world and a tray already set stay where they are."""
        self.T_world_base = np.eye(4)
        self.T_world_base[:3, :3] = [[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]]
        self.T_world_base[:3, 3] = (x, y, 0.0)
        p.resetBasePositionAndOrientation(self.robot, [x, y, 0.0], p.getQuaternionFromEuler([0, 0, yaw]),
                                          physicsClientId=self.client)

    def add_obstacle(self, name: str) -> None:
        """Check the robot against the world object ``name`` too (e.g. another table)."""
        self.obstacles[name] = self.bodies[name]

    def set_tray(self, urdf: str, T_world: np.ndarray) -> None:
        from scipy.spatial.transform import Rotation

        if self.tray is not None:
            p.removeBody(self.tray, physicsClientId=self.client)
        quat = Rotation.from_matrix(T_world[:3, :3]).as_quat()
        self.tray = p.loadURDF(str(robot_models_dir() / urdf), T_world[:3, 3].tolist(), quat.tolist(),
                               useFixedBase=True, physicsClientId=self.client)
        self.obstacles["tray"] = self.tray

    def remove_tray(self) -> None:
        if self.tray is not None:
            p.removeBody(self.tray, physicsClientId=self.client)
            self.tray = None
            self.obstacles.pop("tray", None)

    def base_to_world(self, T_base: np.ndarray) -> np.ndarray:
        return self.T_world_base @ T_base

    def set_fingers(self, q: float) -> None:
        for s, (f1, f2) in FINGERS.items():
            p.resetJointState(self.robot, self.joint_index[f1], q, physicsClientId=self.client)
            p.resetJointState(self.robot, self.joint_index[f2], -q, physicsClientId=self.client)

    def set_arms(self, q_right, q_left) -> None:
        idx = self.arm_idx["right"] + self.arm_idx["left"]
        vals = [[float(v)] for v in np.concatenate([q_right, q_left])]
        p.resetJointStatesMultiDof(self.robot, idx, vals, physicsClientId=self.client)

    def _self_pairs(self) -> set[tuple[int, int]]:
        p.performCollisionDetection(physicsClientId=self.client)
        out = set()
        for cp in p.getContactPoints(self.robot, self.robot, physicsClientId=self.client):
            if cp[8] < 0.0:
                out.add((min(cp[3], cp[4]), max(cp[3], cp[4])))
        return out

    def _allowed_pairs(self) -> set[tuple[int, int]]:
        allowed = set()
        by_name = {v: k for k, v in self.link_name.items()}
        for s in ("right", "left"):
            chain = [by_name[n] for n in _chain_links(s)]
            for i, j in itertools.combinations(range(len(chain)), 2):
                if j - i <= 2:
                    allowed.add((min(chain[i], chain[j]), max(chain[i], chain[j])))
            hand = [by_name[f"{s}_arm_wrist_roll_link"], by_name[f"{s}_arm_wrist_pitch_link"],
                    by_name[f"{s}_arm_gripper_finger1_link"], by_name[f"{s}_arm_gripper_finger2_link"]]
            for a, b in itertools.combinations(hand, 2):
                allowed.add((min(a, b), max(a, b)))
        self.set_arms(DOWN_RIGHT, mirror_right_to_left(DOWN_RIGHT))
        allowed |= self._self_pairs()
        self.set_arms(np.zeros(7), np.zeros(7))
        allowed |= {pr for pr in self._self_pairs()
                    if not any(self.link_name[k].startswith(("right_arm_wrist", "left_arm_wrist", "right_arm_gripper", "left_arm_gripper", "right_arm_elbow", "left_arm_elbow")) for k in pr)}
        return allowed

    def collisions(self, q_right, q_left, ignore=(), padding: dict | None = None) -> list[str]:
        """Names of colliding pairs at this configuration ([] = valid). ``padding``: extra
        distance (m) to keep from the named obstacles on top of ``margin`` (e.g. the
        perceived tray padded by its pose uncertainty for free-space motions)."""
        self.set_arms(q_right, q_left)
        p.performCollisionDetection(physicsClientId=self.client)
        hits = []
        for cp in p.getContactPoints(self.robot, self.robot, physicsClientId=self.client):
            pair = (min(cp[3], cp[4]), max(cp[3], cp[4]))
            if cp[8] < 0.0 and pair not in self.allowed:
                hits.append(f"{self.link_name[pair[0]]}-{self.link_name[pair[1]]}")
        for name, body in self.obstacles.items():
            if name in ignore:
                continue
            pad = (padding or {}).get(name, 0.0)
            # closest points within the margin: the contact manifold (getContactPoints) holds
            # only what its narrow phase kept, and missed a wrist 1.3 mm from the tray's wall
            cps = p.getClosestPoints(self.robot, body, self.margin + pad, physicsClientId=self.client) \
                if self.margin + pad > 0 else p.getContactPoints(self.robot, body, physicsClientId=self.client)
            for cp in cps:
                if cp[8] < self.margin + pad:
                    hits.append(f"{self.link_name.get(cp[3], cp[3])}-{name}")
        return hits

    def clearance(self, q_right, q_left, ignore=(), max_d: float = 0.1) -> float:
        """Smallest distance (m, up to ``max_d``) from the arms to the obstacles not in ``ignore``."""
        self.set_arms(q_right, q_left)
        arm_links = set(self.arm_idx["right"] + self.arm_idx["left"]) | {
            self.joint_index[f] for pair in FINGERS.values() for f in pair}
        best = max_d
        for name, body in self.obstacles.items():
            if name in ignore:
                continue
            for cp in p.getClosestPoints(self.robot, body, max_d, physicsClientId=self.client):
                if cp[3] in arm_links:
                    best = min(best, cp[8])
        return float(best)

    def base_collisions(self, x: float, y: float, yaw: float, clearance: float = 0.02) -> list[str]:
        """World objects (any static body of the map, not only the obstacles) closer than
        ``clearance`` to the robot standing at (x, y, yaw) with its arms down; the scene's
        base pose is restored afterwards."""
        T = self.T_world_base.copy()
        self.set_base_pose(x, y, yaw)
        self.set_arms(DOWN_RIGHT, mirror_right_to_left(DOWN_RIGHT))
        hits = set()
        for name, body in self.bodies.items():
            if name == "floor":
                continue
            if p.getClosestPoints(self.robot, body, clearance, physicsClientId=self.client):
                hits.add(name)
        self.set_base_pose(float(T[0, 3]), float(T[1, 3]), math.atan2(T[1, 0], T[0, 0]))
        return sorted(hits)

    def valid(self, q_right, q_left, ignore=(), padding: dict | None = None) -> bool:
        return not self.collisions(q_right, q_left, ignore, padding)

    def checker(self, mode: str, ignore=(), padding: dict | None = None):
        """``is_valid(q)`` for the planner: mode 'mirror' (q = 7 right joints, the left arm
        mirrored) or 'both' (q = 14: right then left); ``padding`` as in ``collisions``."""
        if mode == "mirror":
            return lambda q: self.valid(q, mirror_right_to_left(q), ignore, padding)
        return lambda q: self.valid(q[:7], q[7:], ignore, padding)

    def distance_to(self, name: str, q_right, q_left, max_d: float = 0.05) -> float:
        """Smallest distance (m, up to ``max_d``) from any robot link to the obstacle ``name``."""
        if name not in self.obstacles:
            return max_d
        self.set_arms(q_right, q_left)
        cps = p.getClosestPoints(self.robot, self.obstacles[name], max_d, physicsClientId=self.client)
        return float(min([cp[8] for cp in cps], default=max_d))
