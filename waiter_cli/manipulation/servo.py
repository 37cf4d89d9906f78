"""Look again at the pre-grasp: the grippers against the handles in one Xtion cloud (issue 26).

With calibration errors (``config/errors.py``) an open-loop pick from one depth cloud lands the
fingers where the camera's extrinsic and the arms' joint zeros put them, 5-15 mm off. At the
pre-grasp the fingers and the handles are in the same cloud, so their relative offset is immune
to the camera's error, and the gripper's offset from where the arm's kinematics says it is
holds the arm's error too. ``measure_offsets``: one depth frame from the camera where it is
(the PTU has not moved since the handles were perceived), expressed in base_footprint through
the nominal kinematics and the PTU encoders; per arm, the nominal gripper and wrist
(``MODEL_LINKS``: the wrist roll and pitch links, the two fingers and the elbow yaw link, the
URDF's collision boxes and spheres sampled on their surfaces, posed by Pinocchio FK from the
arm's encoders and the commanded finger opening) is registered onto the cloud points near it
(the perceived tray's own points left out: ``off_tray``) by translation-only ICP (trimmed:
points farther than ``gate_m`` from the model are left out, the gate shrinking each round). The registration's translation d = observed - FK is
the sum of the camera's and the arm's errors where the gripper is; the approach then ends at
the planned grasp minus d (``PickPlace``: a Cartesian approach by ``approach - d``), so the
fingers reach the handle as the cloud saw it relative to them.

Pure geometry except the capture (``sim.camera``); no ground truth is read.
"""

from __future__ import annotations

import functools
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np
from pydantic import Field

from waiter_cli.config.base import Strict

GRIPPER_LINKS = ("wrist_roll_link", "gripper_finger1_link", "gripper_finger2_link")
# the gripper and the arm's links above it up to the elbow yaw: the cloud near the gripper holds
# these too, and left out of the model they pulled the gripper's registration up onto the wrist
# (+12..+22 mm in z on tray2's bridge grasp, whose pitched wrist is in view above the fingers)
MODEL_LINKS = GRIPPER_LINKS + ("wrist_pitch_link", "elbow_yaw_link")


class ServoParams(Strict):
    """The pre-grasp look (off: the open-loop pick, the negative control)."""

    enabled: bool = Field(True, description="look again at the pre-grasp and correct the approach")
    crop_m: float = Field(0.05, gt=0, description="cloud points within this of the nominal gripper are candidates")
    gate_m: tuple[float, float] = Field((0.008, 0.004), description="ICP trimming distance, first and last round (m)")
    rounds: int = Field(8, ge=1, le=50)
    min_points: int = Field(40, ge=3, description="fewer matched points: no correction for that arm")
    max_correction_m: float = Field(0.03, gt=0, description="a larger measured offset is not trusted (no correction)")
    links: tuple[str, ...] = Field(MODEL_LINKS, min_length=1, description=(
        "the arm's links (without the '<side>_arm_' prefix) whose URDF shapes, posed by FK, are the registered model"))
    tray_clear_m: float = Field(0.005, ge=0, description=(
        "cloud points within this of the perceived tray (its URDF's boxes at the pose the pick perceived, the same "
        "camera frame) are the tray's, not the arm's; 0: keep them"))
    styles: tuple[str, ...] = Field(("tab", "bridge"), description="handle styles the look runs for")


@functools.lru_cache(maxsize=8)
def _shapes(urdf: str, side: str, links: tuple[str, ...]) -> tuple:
    """(link, origin xyz, ("box", size) or ("sphere", radius)) of the collision shapes of
    ``side``'s arm links ``links`` (names without the ``<side>_arm_`` prefix), from the URDF."""
    root = ET.parse(urdf).getroot()
    want = {f"{side}_arm_{n}" for n in links}
    out = []
    for link in root.findall("link"):
        name = link.get("name")
        if name not in want:
            continue
        for col in link.findall("collision"):
            org = col.find("origin")
            xyz = tuple(float(v) for v in (org.get("xyz", "0 0 0") if org is not None else "0 0 0").split())
            box, sph = col.find("geometry/box"), col.find("geometry/sphere")
            if box is not None:
                out.append((name, xyz, ("box", tuple(float(v) for v in box.get("size").split()))))
            elif sph is not None:
                out.append((name, xyz, ("sphere", float(sph.get("radius")))))
    return tuple(out)


def _sphere_surface(xyz, radius: float, step: float = 0.002) -> np.ndarray:
    """About one point per ``step`` squared on a sphere (a Fibonacci lattice)."""
    n = max(8, int(4 * np.pi * radius ** 2 / step ** 2))
    i = np.arange(n) + 0.5
    z = 1 - 2 * i / n
    phi = np.pi * (1 + 5 ** 0.5) * i
    r = np.sqrt(1 - z ** 2)
    return radius * np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1) + np.asarray(xyz)


@functools.lru_cache(maxsize=8)
def tray_boxes(urdf: str) -> tuple:
    """(pose in the tray's root frame, half size) of every collision box of a tray URDF whose
    links hang from the root by fixed joints (the catalogue's trays)."""
    from waiter_cli.sim.frozen import urdf_origin

    root = ET.parse(urdf).getroot()
    parent = {j.find("child").get("link"): (j.find("parent").get("link"), urdf_origin(j))
              for j in root.findall("joint")}

    def pose(link):
        if link not in parent:
            return np.eye(4)
        up, T = parent[link]
        return pose(up) @ T

    out = []
    for link in root.findall("link"):
        for col in link.findall("collision"):
            box = col.find("geometry/box")
            if box is not None:
                T = pose(link.get("name")) @ urdf_origin(col)
                out.append((T, np.array([float(v) for v in box.get("size").split()]) / 2))
    return tuple(out)


def off_tray(points: np.ndarray, urdf: str, T_tray: np.ndarray, clear: float) -> np.ndarray:
    """``points`` (base frame) farther than ``clear`` from every box of the tray at ``T_tray``."""
    keep = np.ones(len(points), bool)
    for T_box, half in tray_boxes(urdf):
        T = np.linalg.inv(np.asarray(T_tray, float) @ T_box)
        q = np.abs(points @ T[:3, :3].T + T[:3, 3]) - half
        d = np.linalg.norm(np.maximum(q, 0.0), axis=1) + np.minimum(q.max(axis=1), 0.0)
        keep &= d > clear
    return points[keep]


def _box_surface(xyz, size, step: float = 0.002) -> np.ndarray:
    """Points on the six faces of an axis-aligned box (its link frame)."""
    half = np.asarray(size) / 2
    pts = []
    for ax in range(3):
        u, v = [a for a in range(3) if a != ax]
        gu = np.linspace(-half[u], half[u], max(2, int(np.ceil(size[u] / step)) + 1))
        gv = np.linspace(-half[v], half[v], max(2, int(np.ceil(size[v] / step)) + 1))
        U, V = np.meshgrid(gu, gv)
        for sgn in (-1, 1):
            p = np.zeros((U.size, 3))
            p[:, u], p[:, v], p[:, ax] = U.ravel(), V.ravel(), sgn * half[ax]
            pts.append(p)
    return np.concatenate(pts) + np.asarray(xyz)


def gripper_model(kin, side: str, q7, finger_q: float, links: tuple[str, ...] = GRIPPER_LINKS) -> np.ndarray:
    """The nominal gripper's (and ``links``') surface points in base_footprint for the encoders' ``q7``."""
    joints = dict(kin.arm_joints(side, q7))
    joints[f"{side}_arm_gripper_finger1_joint"] = float(finger_q)
    joints[f"{side}_arm_gripper_finger2_joint"] = -float(finger_q)
    pts = []
    for name, xyz, (shape, size) in _shapes(str(kin.urdf), side, tuple(links)):
        T = kin.fk(name, joints)
        local = _box_surface(xyz, size) if shape == "box" else _sphere_surface(xyz, size)
        pts.append(local @ T[:3, :3].T + T[:3, 3])
    return np.concatenate(pts)


@dataclass
class Registration:
    offset: np.ndarray   # observed - nominal (base_footprint, m)
    n: int               # matched points in the last round
    rms: float           # their residual (m)
    ok: bool


def register(model: np.ndarray, cloud: np.ndarray, sp: ServoParams, tray=None) -> Registration:
    """Translation-only trimmed ICP of the observed points near ``model`` onto it; with
    ``tray`` (its URDF, its perceived pose in base_footprint) the tray's points left out."""
    from scipy.spatial import cKDTree

    tree = cKDTree(model)
    lo, hi = model.min(axis=0) - sp.crop_m, model.max(axis=0) + sp.crop_m
    near = cloud[np.all((cloud >= lo) & (cloud <= hi), axis=1)]  # the box around it first (cheap)
    if tray is not None and sp.tray_clear_m > 0:
        near = off_tray(near, tray[0], tray[1], sp.tray_clear_m)
    d0, _ = tree.query(near, distance_upper_bound=sp.crop_m)
    obs = near[np.isfinite(d0)]
    t = np.zeros(3)
    n, rms = 0, float("nan")
    if len(obs) < sp.min_points:
        return Registration(t, len(obs), rms, False)
    t = _coarse(tree, obs, sp)
    for g in np.geomspace(sp.gate_m[0], sp.gate_m[1], sp.rounds):
        d, i = tree.query(obs - t)
        keep = d < g
        n = int(keep.sum())
        if n < sp.min_points:
            return Registration(t, n, rms, False)
        t = t + np.mean((obs - t)[keep] - model[i[keep]], axis=0)
        rms = float(np.sqrt(np.mean(d[keep] ** 2)))
    ok = bool(np.linalg.norm(t) <= sp.max_correction_m)
    return Registration(t, n, rms, ok)


def _coarse(tree, obs: np.ndarray, sp: ServoParams) -> np.ndarray:
    """The translation within ``max_correction_m`` that puts the most of a subsample of the
    points near the model: a grid of 8 mm steps (points within 6 mm count), then one of 2 mm
    around the best (within 3 mm); ICP's start, so an offset larger than its gate is caught."""
    sub = obs[:: max(1, len(obs) // 150)]
    best = np.zeros(3)
    for half, step, near in ((sp.max_correction_m, 0.008, 0.006), (0.008, 0.002, 0.003)):
        g = np.arange(-half, half + 1e-9, step)
        grid = best + np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
        d, _ = tree.query((sub[None, :, :] - grid[:, None, :]).reshape(-1, 3), distance_upper_bound=near)
        best = grid[int(np.argmax(np.isfinite(d).reshape(len(grid), len(sub)).sum(axis=1)))]
    return best


def measure_offsets(sim, sp: ServoParams, q: dict, finger_q: dict, rng: np.random.Generator,
                    T_tray: np.ndarray | None = None) -> dict:
    """Per arm (``right``, ``left``) the Registration of its gripper in one fresh depth frame
    (without the points of the tray where the pick perceived it, ``T_tray`` in base_footprint)."""
    from waiter_cli.kinematics.phoebe import shared_kinematics
    from waiter_cli.sim.camera import DepthCamera, camera_pose_world, to_frame

    kin = shared_kinematics()
    cam = DepthCamera(sim.client, sim.scenario.sensors.camera)
    frame = cam.capture(camera_pose_world(sim), rng)
    cloud = to_frame(frame.points, kin.camera_pose(*sim.robot.ptu_angles()))
    tray = None if T_tray is None or sim.tray_model is None else (str(sim.tray_model.urdf_path), T_tray)
    return {side: register(gripper_model(kin, side, q[side], finger_q[side], sp.links), cloud, sp, tray) for side in q}


def corrected_approach(run, q_r, q_l, path, delta_r, delta_l, T_tray=None) -> np.ndarray:
    """``PickPlace``'s approach after the pre-grasp look: per arm a Cartesian line by
    ``delta - offset`` from where the arm is (``path`` unchanged for an arm whose gripper was
    not found, and entirely when neither was or a corrected line is not feasible). Records
    ``servo_<side>_{dx,dy,dz}_mm``, ``servo_<side>_n``, ``servo_applied`` and ``servo_s`` in the row."""
    from waiter_cli.manipulation import kinematics as K

    import time

    t0 = time.perf_counter()
    sim, sp, mp = run.sim, run.p.servo, run.p.motion
    if sim.tray_model is None or sim.tray_model.handle_style not in sp.styles:
        return path
    rng = np.random.default_rng(run.rng.bit_generator.seed_seq.spawn(1)[0])  # its own stream: no draw of run.rng
    q = {"right": sim.robot.arm_positions("right"), "left": sim.robot.arm_positions("left")}
    regs = measure_offsets(sim, sp, q, {s: sim.robot.gripper_position(s) for s in q}, rng, T_tray)
    for side, r in regs.items():
        for a, v in zip("xyz", r.offset):
            run.m[f"servo_{side}_d{a}_mm"] = round(1000 * float(v), 2)
        run.m[f"servo_{side}_n"] = r.n
    run.m["servo_applied"] = 0
    run.m["servo_s"] = round(time.perf_counter() - t0, 4)
    if not any(r.ok for r in regs.values()):
        return path
    paths = []
    for side, arm, q0, delta in (("right", run.ar, q_r, delta_r), ("left", run.al, q_l, delta_l)):
        d = np.asarray(delta, float) - (regs[side].offset if regs[side].ok else 0.0)
        cr = K.cartesian_path(arm, q0, d, mp.eef_step, mp.jump_threshold, saturate=mp.saturate,
                              subdivide=mp.subdivide_jumps)
        if not cr.ok:
            return path
        paths.append(cr.path)
    run.m["servo_applied"] = 1
    run.servo_offsets = {s: (r.offset if r.ok else np.zeros(3)) for s, r in regs.items()}
    run.mirrored = False  # each arm corrected on its own: the left no longer mirrors the right
    return run._both(paths[0], paths[1])


def corrected_tray(run, T_tray: np.ndarray, handle_right, handle_left) -> np.ndarray:
    """The perceived tray moved as the pre-grasp look moved its handles (each by minus its arm's
    offset): translated with their midpoint and turned about z with the line between them, so
    the planning scene's held tray (the place's checks) sits in the corrected grippers."""
    off = getattr(run, "servo_offsets", None)
    if not off:
        return T_tray
    a, b = np.asarray(handle_right, float), np.asarray(handle_left, float)
    a2, b2 = a - off["right"], b - off["left"]
    dyaw = np.arctan2(*(b2 - a2)[1::-1]) - np.arctan2(*(b - a)[1::-1])
    c, s = np.cos(dyaw), np.sin(dyaw)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    T = np.array(T_tray, dtype=float)
    T[:3, :3] = R @ T[:3, :3]
    T[:3, 3] = R @ (T[:3, 3] - (a + b) / 2) + (a2 + b2) / 2
    return T
