"""Cups and glasses on the tray (the scenario's ``tray: load:``) and their motion readout.

Each cup is a free rigid cylinder (mass with its liquid, the liquid frozen into the body: its
sloshing is the model of ``integration/spill.py``), standing on the tray's floor at its
``x, y`` in the tray frame, with its own friction (PyBullet multiplies the two lateral
frictions; the trays' is 1, so a cup's is the contact's). Its centre of mass is lowered by
the liquid (water, the wall 3 mm thick). ``add_cups`` is called by ``build_world`` right
after the tray, before the scene settles; the cups are in ``sim.bodies`` as ``cup_0``,
``cup_1``, ... (so contacts name them) and their specs in ``sim.load``.

``read_cups`` is the ground-truth readout the spill monitor is driven by, after every
physics step: each cup's world position, its axis (world z of the cup frame), linear
velocity and the rotation matrix (world <- cup). ``tray_relative`` gives each cup's
position in the tray frame (how far it slid), ``cup_tilt_deg`` the tilt of its axis.

``hold_tray``/``move_tray`` drive a tray kinematically with a stiff fixed constraint (for the
spill tests: a carry's speed profile or a hard brake, without the robot).
"""

from __future__ import annotations

import math

import numpy as np
import pybullet as p

CUP_RGBA = {"cup": (0.95, 0.95, 0.92, 1.0), "glass": (0.75, 0.85, 0.95, 0.6)}
CUP_DROP = 0.001  # a cup starts this far above the tray's floor and settles
WALL = 0.003      # cup wall, for the liquid's mass and centre


def liquid_mass(cup) -> float:
    r = max(cup.radius - WALL, 0.001)
    return min(1000.0 * math.pi * r * r * cup.fill_height, 0.95 * cup.mass)


def centre_of_mass_z(cup) -> float:
    """Height of the centre of mass above the cup's bottom (the liquid's lower)."""
    ml = liquid_mass(cup)
    return (ml * cup.fill_height / 2 + (cup.mass - ml) * cup.height / 2) / cup.mass


def add_cups(sim) -> list[int]:
    """Create the scenario's load on the tray (at the tray's current pose); body ids."""
    from waiter_cli.config.load import TRAY_INTERIOR

    load = list(sim.scenario.tray.load) if sim.scenario.tray is not None else []
    sim.load = load
    if not load:
        return []
    T = sim.tray_pose()
    floor = TRAY_INTERIOR.get(sim.scenario.tray.model, TRAY_INTERIOR["tray1"])[2]
    ids = []
    for i, cup in enumerate(load):
        col = p.createCollisionShape(p.GEOM_CYLINDER, radius=cup.radius, height=cup.height,
                                     physicsClientId=sim.client)
        vis = p.createVisualShape(p.GEOM_CYLINDER, radius=cup.radius, length=cup.height,
                                  rgbaColor=list(CUP_RGBA[cup.kind]), physicsClientId=sim.client)
        pos = T @ np.array([cup.x, cup.y, floor + cup.height / 2 + CUP_DROP, 1.0])
        quat = p.getQuaternionFromEuler([0.0, 0.0, math.atan2(T[1, 0], T[0, 0])])
        com = [0.0, 0.0, centre_of_mass_z(cup) - cup.height / 2]
        bid = p.createMultiBody(cup.mass, col, vis, basePosition=list(pos[:3]), baseOrientation=quat,
                                baseInertialFramePosition=com, physicsClientId=sim.client)
        p.changeDynamics(bid, -1, lateralFriction=cup.friction, restitution=0.0, rollingFriction=0.0,
                         spinningFriction=0.001, physicsClientId=sim.client)
        sim.bodies[f"cup_{i}"] = bid
        ids.append(bid)
    return ids


def cup_ids(sim) -> list[int]:
    return [sim.bodies[f"cup_{i}"] for i in range(len(getattr(sim, "load", []) or []))]


def cup_names(sim) -> tuple[str, ...]:
    return tuple(f"cup_{i}" for i in range(len(getattr(sim, "load", []) or [])))


def read_cups(client: int, ids: list[int], inertial_z: list[float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(positions (n, 3) of each cup's geometric centre, rotations (n, 3, 3) world <- cup,
    linear velocities (n, 3) of the centres of mass); ``inertial_z``: each cup's centre of mass
    above its geometric centre (m, negative: lower)."""
    n = len(ids)
    pos, rot, vel = np.zeros((n, 3)), np.zeros((n, 3, 3)), np.zeros((n, 3))
    for k, bid in enumerate(ids):
        x, q = p.getBasePositionAndOrientation(bid, physicsClientId=client)
        R = np.asarray(p.getMatrixFromQuaternion(q), float).reshape(3, 3)
        rot[k] = R
        pos[k] = np.asarray(x) - R[:, 2] * inertial_z[k]  # PyBullet's base position is the centre of mass
        vel[k] = p.getBaseVelocity(bid, physicsClientId=client)[0]
    return pos, rot, vel


def tray_relative(T_tray: np.ndarray, pos: np.ndarray) -> np.ndarray:
    """Cup centres (n, 3) in the tray frame."""
    Rt = T_tray[:3, :3].T
    return (pos - T_tray[:3, 3]) @ Rt.T


def cup_tilt_deg(rot: np.ndarray) -> np.ndarray:
    return np.degrees(np.arccos(np.clip(rot[:, 2, 2], -1.0, 1.0)))


def hold_tray(sim) -> int:
    """Pin the tray where it is by a fixed constraint (its pose then set by ``move_tray``)."""
    pos, quat = p.getBasePositionAndOrientation(sim.tray_id, physicsClientId=sim.client)
    return p.createConstraint(sim.tray_id, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], list(pos),
                              childFrameOrientation=quat, physicsClientId=sim.client)


def tray_com(sim) -> tuple[float, float, float]:
    """The tray's centre of mass (world), what ``move_tray`` places."""
    return tuple(p.getBasePositionAndOrientation(sim.tray_id, physicsClientId=sim.client)[0])


def move_tray(sim, cid: int, xy: tuple[float, float], z: float, max_force: float = 2000.0) -> None:
    """Move the pinned tray's constraint to ``xy`` (world) at height ``z`` (its centre of mass)."""
    _, quat = p.getBasePositionAndOrientation(sim.tray_id, physicsClientId=sim.client)
    p.changeConstraint(cid, [xy[0], xy[1], z], jointChildFrameOrientation=quat, maxForce=max_force,
                       physicsClientId=sim.client)


def restock(sim, jitter: tuple[float, float, float], tag: str, drop: float = 0.0005) -> int:
    """A fresh loaded tray on the counter (the scenario's tray table, at its pose plus
    ``jitter`` (dx, dy, dyaw), ``drop`` above the top), as a barista puts one there while the robot is away:
    the served tray and its cups keep their bodies under new names (``tray_TAG``,
    ``TAG_cup_N``); the new ones are ``tray`` and ``cup_N``. The scene settles. The new tray's id."""
    from waiter_cli.config.trays import tray_catalogue

    scen = sim.scenario
    sim.bodies[f"tray_{tag}"] = sim.bodies.pop("tray")
    for i in range(len(sim.load)):
        sim.bodies[f"{tag}_cup_{i}"] = sim.bodies.pop(f"cup_{i}")
    dx, dy, dyaw = jitter
    tp = scen.tray.pose
    yaw = math.atan2(math.sin(tp.yaw + dyaw), math.cos(tp.yaw + dyaw))
    z = sim.world.surface_height(scen.tray.table) + drop
    info = tray_catalogue()[scen.tray.model]
    tid = p.loadURDF(str(info.urdf_path), [tp.x + dx, tp.y + dy, z], p.getQuaternionFromEuler([0.0, 0.0, yaw]),
                     physicsClientId=sim.client)
    sim.bodies["tray"], sim.tray_id = tid, tid
    add_cups(sim)
    sim.names = {bid: name for name, bid in sim.bodies.items()}
    sim.names[sim.robot.body] = "robot"
    sim.step_seconds(scen.physics.settle_s)
    return tid


def on_table(sim, table: str, tol_xy: float = 0.3, tol_z: float = 0.03) -> bool:
    """The current tray rests on ``table`` (ground truth: the counter's restocking)."""
    T = sim.tray_pose()
    obj = sim.world.object(table)
    return (math.hypot(T[0, 3] - obj.pose.x, T[1, 3] - obj.pose.y) < tol_xy
            and abs(T[2, 3] - sim.world.surface_height(table)) < tol_z)
