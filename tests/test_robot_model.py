"""Phoebe / tray models: PyBullet vs Pinocchio FK, mirror rule, stability, gripper."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pybullet as p
import pytest
import yaml

from waiter_cli.kinematics.phoebe import (
    ARM_JOINTS, DOWN_RIGHT, PhoebeKinematics, mirror_pose, mirror_right_to_left,
)
from waiter_cli.paths import robot_models_dir
from waiter_cli.sim.robot import GRIPPER_CLOSED, GRIPPER_OPEN, Phoebe, finger_joints

SIDES = ("right", "left")


@pytest.fixture(scope="module")
def kin() -> PhoebeKinematics:
    return PhoebeKinematics()


@pytest.fixture()
def client():
    cid = p.connect(p.DIRECT)
    p.setGravity(0, 0, -9.81, physicsClientId=cid)
    yield cid
    p.disconnect(cid)


def add_ground(cid: int, top_z: float = 0.0, half: float = 5.0) -> int:
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[half, half, 0.05], physicsClientId=cid)
    return p.createMultiBody(0, shape, basePosition=[0, 0, top_z - 0.05], physicsClientId=cid)


def random_arm_q(kin: PhoebeKinematics, side: str, rng) -> np.ndarray:
    lims = np.array([kin.joint_limits(n) for n in ARM_JOINTS[side]])
    return rng.uniform(lims[:, 0], lims[:, 1])


def in_base(robot: Phoebe, link: str) -> np.ndarray:
    return robot.link_pose_in_base(link)


def assert_pose_close(A, B, tol=1e-6):
    assert np.linalg.norm(A[:3, 3] - B[:3, 3]) < tol, (A, B)
    assert np.abs(A[:3, :3] - B[:3, :3]).max() < tol, (A, B)


# --------------------------------------------------------------------- loading
def test_urdf_loads_in_both(client, kin):
    robot = Phoebe.load(client, (0.0, 0.0, 0.0), fixed_base=True)
    assert robot.links["base_footprint"] == -1
    for side in SIDES:
        for n in ARM_JOINTS[side] + list(finger_joints(side)):
            assert n in robot.joints and n in kin.joint_names
        assert f"{side}_arm_ee_link" in robot.links
    for n in ("left_wheel_joint", "right_wheel_joint", "ptu_pan_joint", "ptu_tilt_joint"):
        assert n in robot.joints
    for link in ("xtion_optical_frame", "hokuyo_link", "xtion_link", "base_link"):
        assert link in robot.links and kin.model.existFrame(link)
    total = sum(p.getDynamicsInfo(robot.body, j, physicsClientId=client)[0]
                for j in range(-1, p.getNumJoints(robot.body, physicsClientId=client)))
    assert 14.0 < total < 18.5
    # the arms start in the thesis "down" pose, the left one mirrored
    np.testing.assert_allclose(robot.arm_positions("right"), DOWN_RIGHT, atol=1e-9)
    np.testing.assert_allclose(robot.arm_positions("left"), mirror_right_to_left(DOWN_RIGHT), atol=1e-9)
    assert abs(in_base(robot, "hokuyo_link")[2, 3] - 0.3012) < 1e-6


# ------------------------------------------------------------------------- FK
def test_arm_fk_pybullet_matches_pinocchio(client, kin):
    robot = Phoebe.load(client, (0.7, -0.4, 0.9), fixed_base=True)
    rng = np.random.default_rng(7)
    for _ in range(20):
        for side in SIDES:
            q = random_arm_q(kin, side, rng)
            robot.set_arm_positions(side, q, reset=True)
            assert_pose_close(in_base(robot, f"{side}_arm_ee_link"), kin.arm_fk(side, q))


def test_mirror_property(client, kin):
    robot = Phoebe.load(client, (0.0, 0.0, 0.0), fixed_base=True)
    rng = np.random.default_rng(11)
    for _ in range(20):
        q = random_arm_q(kin, "right", rng)
        TR, TL = kin.arm_fk("right", q), kin.arm_fk("left", mirror_right_to_left(q))
        M = mirror_pose(TR)
        assert_pose_close(M, TL)
        assert abs(np.linalg.det(M[:3, :3]) - 1.0) < 1e-9
        assert abs(M[1, 3] + TR[1, 3]) < 1e-12 and abs(M[0, 3] - TR[0, 3]) < 1e-12
        assert_pose_close(mirror_pose(M), TR, 1e-12)
        # and the same in PyBullet
        robot.set_arm_positions("right", q, reset=True)
        robot.set_arm_positions("left", mirror_right_to_left(q), reset=True)
        assert_pose_close(mirror_pose(in_base(robot, "right_arm_ee_link")),
                          in_base(robot, "left_arm_ee_link"))
    np.testing.assert_allclose(mirror_right_to_left([1, 2, 3, 4, 5, 6, 7]), [-1, 2, -3, 4, -5, 6, -7])


def test_camera_pose(client, kin):
    robot = Phoebe.load(client, (-1.0, 2.0, -2.0), fixed_base=True)
    T0 = kin.camera_pose(0.0, 0.0)
    np.testing.assert_allclose(T0[:3, 3], [0.016, -0.007, 1.318 + 0.0012], atol=1e-9)
    # optical convention: z forward (+x of the robot), x right (-y), y down (-z)
    np.testing.assert_allclose(T0[:3, :3], [[0, 0, 1], [-1, 0, 0], [0, -1, 0]], atol=1e-9)
    assert kin.camera_pose(0.0, -0.7)[2, 2] < -0.6  # tilt -0.7 looks ~40 deg down
    for pan, tilt in [(0.0, 0.0), (0.0, -0.7), (0.8, -1.2), (-2.5, 0.5), (1.3, 0.2)]:
        robot.set_ptu(pan, tilt, reset=True)
        assert robot.ptu_angles() == pytest.approx((pan, tilt))
        assert_pose_close(in_base(robot, "xtion_optical_frame"), kin.camera_pose(pan, tilt))


# ------------------------------------------------------------------ stability
def test_robot_stands_still(client):
    add_ground(client)
    robot = Phoebe.load(client, (1.0, 2.0, 0.3))
    x0 = np.array(robot.base_pose())
    ee0 = robot.link_pose("right_arm_ee_link")[:3, 3]
    zs = []
    for _ in range(2400):  # 10 s at 240 Hz
        p.stepSimulation(physicsClientId=client)
        zs.append(robot.link_pose("base_footprint")[2, 3])
    x1 = np.array(robot.base_pose())
    assert np.hypot(*(x1[:2] - x0[:2])) < 1e-3
    assert abs(x1[2] - x0[2]) < 1e-3
    assert max(abs(z) for z in zs) < 1e-3  # neither sinks nor hops
    assert np.std(zs[-240:]) < 1e-5        # no jitter
    R = robot.link_pose("base_footprint")[:3, :3]
    assert R[2, 2] > math.cos(0.005)       # stays level
    np.testing.assert_allclose(robot.arm_positions("right"), DOWN_RIGHT, atol=3e-3)
    assert np.linalg.norm(robot.link_pose("right_arm_ee_link")[:3, 3] - ee0) < 2e-3


def test_drive_and_brake(client):
    add_ground(client, half=10.0)
    robot = Phoebe.load(client, (0.0, 0.0, 0.0))
    assert robot.drive(5.0, 0.0) == (0.8, 0.0)  # clamped to DriveLimits
    robot.drive(0.5, 0.0)
    for _ in range(480):
        p.stepSimulation(physicsClientId=client)
    x, y, yaw = robot.base_pose()
    assert 0.85 < x < 1.0 and abs(y) < 0.01 and abs(yaw) < 0.01
    left, right = robot.wheel_angles()
    assert left == pytest.approx(right, abs=0.05) and left > 9.0
    robot.drive(0.0, 1.0)  # turn in place: settle for 0.5 s, then measure over 1 s
    for _ in range(120):
        p.stepSimulation(physicsClientId=client)
    yaw0 = robot.base_pose()[2]
    for _ in range(240):
        p.stepSimulation(physicsClientId=client)
    assert robot.base_pose()[2] - yaw0 == pytest.approx(1.0, abs=0.03)
    for _ in range(20):  # a 10 Hz loop sending (0, 0) ends up braked
        robot.drive(0.0, 0.0)
        for _ in range(24):
            p.stepSimulation(physicsClientId=client)
    assert robot.braked
    x0 = np.array(robot.base_pose())
    for _ in range(1200):
        p.stepSimulation(physicsClientId=client)
    assert np.abs(np.array(robot.base_pose()) - x0).max() < 2e-4
    robot.teleport((3.0, -2.0, 1.0))
    for _ in range(480):
        p.stepSimulation(physicsClientId=client)
    np.testing.assert_allclose(robot.base_pose(), (3.0, -2.0, 1.0), atol=2e-4)


def _tray_cfg():
    return yaml.safe_load((robot_models_dir() / "trays.yaml").read_text())


@pytest.mark.parametrize("name", ["tray1", "tray2"])
def test_tray_rests_on_table(client, name):
    cfg = _tray_cfg()[name]
    add_ground(client, top_z=0.637, half=0.3)
    tray = p.loadURDF(str(robot_models_dir() / cfg["urdf"]), [0.1, -0.05, 0.637],
                      p.getQuaternionFromEuler([0, 0, 0.4]), physicsClientId=client)
    mass = sum(p.getDynamicsInfo(tray, j, physicsClientId=client)[0]
               for j in range(-1, p.getNumJoints(tray, physicsClientId=client)))
    assert mass == pytest.approx(cfg["mass"], abs=1e-6)
    pos0, orn0 = p.getBasePositionAndOrientation(tray, physicsClientId=client)
    for _ in range(720):
        p.stepSimulation(physicsClientId=client)
    pos1, orn1 = p.getBasePositionAndOrientation(tray, physicsClientId=client)
    assert np.linalg.norm(np.subtract(pos1, pos0)) < 1e-3
    assert abs(pos1[2] - 0.637) < 1e-3
    assert abs(abs(np.dot(orn0, orn1)) - 1.0) < 1e-6


@pytest.mark.parametrize("name", ["tray1", "tray2"])
def test_tray_yaml_matches_urdf(name):
    cfg = _tray_cfg()[name]
    root = ET.parse(robot_models_dir() / cfg["urdf"]).getroot()
    boxes = []
    for col in root.iter("collision"):
        xyz = np.array(col.find("origin").get("xyz").split(), float)
        size = np.array(col.find("geometry/box").get("size").split(), float)
        boxes.append((xyz - size / 2, xyz + size / 2))
    lo = np.min([b[0] for b in boxes], axis=0)
    hi = np.max([b[1] for b in boxes], axis=0)
    assert lo[2] == pytest.approx(0.0)  # tray frame at the bottom face
    h_plus, h_minus = np.array(cfg["handles"]["plus_x"]), np.array(cfg["handles"]["minus_x"])
    assert h_plus[0] == pytest.approx(hi[0]) and h_minus[0] == pytest.approx(lo[0])
    np.testing.assert_allclose(h_minus, h_plus * [-1, 1, 1])
    for end, sign in (("plus_x", 1), ("minus_x", -1)):
        g = np.array(cfg["grasp"][end])
        # the grasp point lies inside one collision box (the tab or the bridge bar)
        assert any(np.all(g > b[0] - 1e-9) and np.all(g < b[1] + 1e-9) for b in boxes)
        assert sign * g[0] < sign * np.array(cfg["handles"][end])[0] + 1e-9
    assert 0.004 < cfg["handle_width"] < 0.013 and cfg["handle_style"] in ("tab", "bridge")


# -------------------------------------------------------------------- gripper
def _pad_faces(robot: Phoebe, side: str) -> float:
    """Gap between the inner faces of the two finger boxes along the closing axis."""
    cid = robot.client
    centres, half = [], None
    for n in finger_joints(side):
        j = robot.joints[n]
        (shape,) = p.getCollisionShapeData(robot.body, j, physicsClientId=cid)
        assert shape[2] == p.GEOM_BOX
        com_pos, com_orn = p.getLinkState(robot.body, j, computeForwardKinematics=True,
                                          physicsClientId=cid)[:2]
        pos, _ = p.multiplyTransforms(com_pos, com_orn, shape[5], shape[6])
        centres.append(np.array(pos))
        half = np.array(shape[3]) / 2
    axis = robot.link_pose(f"{side}_arm_ee_link")[:3, 0]  # fingers slide along ee x
    return abs(float(np.dot(centres[1] - centres[0], axis))) - 2 * half[0]


def test_gripper_open_fits_bar_and_closed_clamps(client):
    robot = Phoebe.load(client, (0.0, 0.0, 0.0), fixed_base=True)
    for side in SIDES:
        robot.set_gripper(side, GRIPPER_OPEN, reset=True)
        gap_open = _pad_faces(robot, side)
        assert gap_open == pytest.approx(0.0351, abs=2e-4)
        assert gap_open > 0.012 + 0.02  # a 1.2 cm bar fits with 1 cm to spare per side
        robot.set_gripper(side, GRIPPER_CLOSED, reset=True)
        gap_closed = _pad_faces(robot, side)
        assert -1e-6 < gap_closed < 0.012 and gap_closed < 0.005
    # the fingers are symmetric about the gripper centre line in both grippers
    kin = PhoebeKinematics()
    for side in SIDES:
        joints = {finger_joints(side)[0]: GRIPPER_OPEN, finger_joints(side)[1]: -GRIPPER_OPEN}
        c1 = kin.fk(f"{side}_arm_gripper_finger1_link", joints)[:3, 3]
        c2 = kin.fk(f"{side}_arm_gripper_finger2_link", joints)[:3, 3]
        assert np.linalg.norm(c1 - c2) == pytest.approx(0.0231 + 0.02, abs=1e-4)


def test_gripper_clamps_a_bar_in_physics(client):
    p.setGravity(0, 0, 0, physicsClientId=client)
    robot = Phoebe.load(client, (0.0, 0.0, 0.0), fixed_base=True,
                        arm_q={"right": np.zeros(7), "left": np.zeros(7)})
    robot.set_gripper("right", GRIPPER_OPEN, reset=True)
    T = robot.link_pose("right_arm_ee_link")
    c1 = robot.link_pose("right_arm_gripper_finger1_link")[:3, 3]
    c2 = robot.link_pose("right_arm_gripper_finger2_link")[:3, 3]
    quat = p.getLinkState(robot.body, robot.links["right_arm_ee_link"], physicsClientId=client)[5]
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.006, 0.03, 0.005], physicsClientId=client)
    bar = p.createMultiBody(0, shape, basePosition=((c1 + c2) / 2).tolist(), baseOrientation=quat,
                            physicsClientId=client)
    robot.close_gripper("right")
    for _ in range(360):
        p.stepSimulation(physicsClientId=client)
    assert _pad_faces(robot, "right") == pytest.approx(0.012, abs=3e-4)
    links = {robot.joints[n] for n in finger_joints("right")}
    touching = {c[3] for c in p.getContactPoints(robot.body, bar, physicsClientId=client) if c[9] > 1.0}
    assert touching == links
    assert T[:3, 0] @ (c2 - c1) > 0  # finger2 sits on the +x side of the ee frame
