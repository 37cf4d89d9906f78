"""PyBullet handle of Phoebe (robot_models/phoebe.urdf).

Every PyBullet call passes an explicit ``physicsClientId``; this module never connects
or keeps module-level PyBullet state. Poses are in the world frame of that client.

On load every arm, PTU and finger joint is held by a position motor at its current
value and both wheels are braked (see ``Phoebe.brake``), so the robot stands still.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
import pybullet as p

from waiter_cli.kinematics.phoebe import ARM_JOINTS, DOWN_RIGHT, mirror_right_to_left, urdf_path
from waiter_cli.sim.camera import pose_matrix
from waiter_cli.sim.lidar import ROBOT_GROUP

def _quat(T: np.ndarray) -> list[float]:
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(T[:3, :3]).as_quat().tolist()  # x, y, z, w like PyBullet


WHEEL_RADIUS = 0.095
WHEEL_SEPARATION = 0.36
SIDES = ("right", "left")
PTU_JOINTS = ("ptu_pan_joint", "ptu_tilt_joint")
WHEEL_JOINTS = ("left_wheel_joint", "right_wheel_joint")
# Finger q: finger1 = q, finger2 = -q (URDF mimic, multiplier -1). Inner-face gap
# between the finger pads = 0.0151 - 2 q.
GRIPPER_OPEN = -0.010    # 35.1 mm between the pads
GRIPPER_CLOSED = 0.0075  # pads 0.1 mm apart (they meet at 0.00755 = the joint limit)
GRIPPER_FORCE = 20.0


def _clip(v, lo, hi) -> float:
    """``float(np.clip(v, lo, hi))`` without its call overhead when all three are Python (or
    float64) floats; otherwise (a float32 is clipped in float32) numpy's own."""
    if isinstance(v, float) and isinstance(lo, float) and isinstance(hi, float):
        return float(min(max(v, lo), hi))
    return float(np.clip(v, lo, hi))


def finger_joints(side: str) -> tuple[str, str]:
    return (f"{side}_arm_gripper_finger1_joint", f"{side}_arm_gripper_finger2_joint")


@dataclass
class DriveLimits:
    """Unicycle command limits (thesis Table 1: 0.8 m/s, 150 deg/s)."""

    v_max: float = 0.8
    v_min: float = -0.8
    w_max: float = math.radians(150.0)
    # N m per wheel motor: 1.5 gives ~1.9 m/s^2 without wheel slip on a mu 0.5 floor;
    # much more makes the wheels spin up and slip on a velocity step (yaw kicks)
    wheel_force: float = 1.5


@dataclass
class Phoebe:
    client: int
    body: int
    joints: dict[str, int] = field(default_factory=dict)   # joint name -> index
    links: dict[str, int] = field(default_factory=dict)    # link name -> index (-1 = base)
    limits: DriveLimits = field(default_factory=DriveLimits)
    _joint_info: dict[str, tuple[float, float, float, float]] = field(default_factory=dict)
    _braked: bool = False
    _fixed: set = field(default_factory=set)            # names of fixed joints
    _merged: dict = field(default_factory=dict)         # merged link -> (link index it is in, 4x4 pose there)
    _T_base_com: np.ndarray = field(default_factory=lambda: np.eye(4))  # base centre of mass in base_footprint
    _T_com_base: np.ndarray = field(default_factory=lambda: np.eye(4))
    frozen_arm_q: dict[str, np.ndarray] | None = None   # the arms' values when loaded frozen
    calibration: object = None  # sim.calibration.Calibration: the true robot's errors (None: the URDF's)
    gripper_cmd: dict = field(default_factory=dict)     # side -> (opening q, force) of the last set_gripper
    arm_cmd: dict = field(default_factory=dict)         # side -> the 7 values of the last set_arm_positions
    BRAKE_SPEED: ClassVar[float] = 0.05  # rad/s: below this a (0, 0) command brakes
    # PyBullet position motors settle with an offset ~ (joint accel. under load) dt^2 / kp;
    # kp = 1 keeps it below ~1 mrad for the light wrist/yaw joints (0.1 gives ~9 mrad)
    POSITION_GAIN: ClassVar[float] = 1.0

    # ---------------------------------------------------------------- loading
    @classmethod
    def load(cls, client: int, pose_xy_yaw=(0.0, 0.0, 0.0), fixed_base: bool = False,
             arm_q: dict[str, np.ndarray] | None = None, z: float = 0.0,
             limits: DriveLimits | None = None, frozen_arms: bool = False,
             frozen_fingers: bool = True) -> "Phoebe":
        """Load the robot with base_footprint at (x, y, z) and heading yaw.

        ``arm_q`` maps side -> 7 joint values; by default the right arm is in the
        thesis "down" pose [1.50, -1.57, 0, 0, 0, 0, 0] and the left arm in its mirror.
        ``frozen_arms``: arms and fingers rigid at those values (see sim/frozen.py), for
        campaigns that never move them: their fixed links are merged, 6 links instead of
        32, about 8x cheaper physics steps than with moving arms. Link poses are still
        answered for every URDF link name. ``frozen_fingers=False`` (with ``frozen_arms``): the
        fingers stay joints (the carry model, ``sim.carry_model``).
        """
        x, y, yaw = pose_xy_yaw
        if arm_q is None:
            arm_q = {"right": DOWN_RIGHT, "left": mirror_right_to_left(DOWN_RIGHT)}
        urdf = urdf_path()  # the scenario's robot.model (kinematics.phoebe.use_model)
        if frozen_arms:
            from waiter_cli.sim.frozen import frozen_urdf

            values = {n: float(v) for side, q in arm_q.items() for n, v in zip(ARM_JOINTS[side], q)}
            if frozen_fingers:
                values.update({f: 0.0 for side in SIDES for f in finger_joints(side)})
            urdf = frozen_urdf(values)  # fixed links merged (sim/frozen.py)
        body = p.loadURDF(
            str(urdf), [x, y, z],
            p.getQuaternionFromEuler([0, 0, yaw]), useFixedBase=fixed_base,
            flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client)
        robot = cls(client=client, body=body, limits=limits or DriveLimits())
        base_name = p.getBodyInfo(body, physicsClientId=client)[0].decode()
        robot.links[base_name] = -1
        for j in range(p.getNumJoints(body, physicsClientId=client)):
            info = p.getJointInfo(body, j, physicsClientId=client)
            name = info[1].decode()
            robot.joints[name] = j
            robot.links[info[12].decode()] = j
            robot._joint_info[name] = (info[8], info[9], info[10], info[11])
            if info[2] == p.JOINT_FIXED:
                robot._fixed.add(name)
        # PyBullet's base pose is its centre of mass frame: merged links move it off base_footprint
        dyn = p.getDynamicsInfo(body, -1, physicsClientId=client)
        robot._T_base_com = pose_matrix(dyn[3], dyn[4])
        robot._T_com_base = np.linalg.inv(robot._T_base_com)
        if frozen_arms:
            from waiter_cli.sim.frozen import merged_frames_of

            robot._merged = {name: (robot.links[into], T) for name, (into, T) in merged_frames_of(str(urdf)).items()
                             if name not in robot.links}
        robot.frozen_arm_q = {s: np.asarray(q, dtype=float) for s, q in arm_q.items()} if frozen_arms else None
        if not frozen_arms:
            for side, q in arm_q.items():
                robot._reset(ARM_JOINTS[side], q)
        robot.hold()
        return robot

    def _cid(self) -> dict:
        return {"physicsClientId": self.client}

    def _reset(self, names, values) -> None:
        for n, v in zip(names, values):
            p.resetJointState(self.body, self.joints[n], float(v), 0.0, **self._cid())

    def _position_targets(self, names, values, force: float | None = None) -> None:
        for n, v in zip(names, values):
            lo, hi, eff, vel = self._joint_info[n]
            v = _clip(v, lo, hi) if hi > lo else float(v)
            p.setJointMotorControl2(
                self.body, self.joints[n], p.POSITION_CONTROL, targetPosition=v,
                targetVelocity=0.0, force=eff if force is None else force,
                maxVelocity=vel, positionGain=self.POSITION_GAIN, **self._cid())

    def hold(self) -> None:
        """Hold every arm/PTU/finger joint at its current value and brake the wheels.

        This replaces PyBullet's default velocity motors of all movable joints.
        """
        movable = [n for s in SIDES for n in ARM_JOINTS[s]] + list(PTU_JOINTS)
        names = [n for n in movable if n in self.joints and n not in self._fixed]
        self._position_targets(names, self._positions(names))
        for s in SIDES:
            fingers = [f for f in finger_joints(s) if f in self.joints and f not in self._fixed]
            if fingers:
                self._position_targets(fingers, self._positions(fingers), force=GRIPPER_FORCE)
        self.brake()

    def _positions(self, names) -> np.ndarray:
        idx = [self.joints[n] for n in names]
        states = p.getJointStates(self.body, idx, **self._cid())
        return np.array([s[0] for s in states])

    # ------------------------------------------------------------------- arms
    def set_arm_positions(self, side: str, q7, reset: bool = False) -> None:
        """Command the 7 arm joints (reset=True teleports them and holds them there)."""
        if self.frozen_arm_q is not None:
            raise RuntimeError("this robot was loaded with frozen arms; they cannot move")
        q7 = np.asarray(q7, dtype=float)
        if q7.shape != (7,):
            raise ValueError(f"expected 7 arm joint values, got shape {q7.shape}")
        self.arm_cmd[side] = q7.copy()  # the last command (sim.carry_model re-issues it)
        if self.calibration is not None:  # the encoder's q -> the true joint
            q7 = q7 + self.calibration.arm_offset[side]
        if reset:
            self._reset(ARM_JOINTS[side], q7)
        self._position_targets(ARM_JOINTS[side], q7)

    def arm_positions(self, side: str) -> np.ndarray:
        if self.frozen_arm_q is not None:
            return self.frozen_arm_q[side].copy()
        q = self._positions(ARM_JOINTS[side])
        return q if self.calibration is None else q - self.calibration.arm_offset[side]

    def set_gripper(self, side: str, opening_q: float, force: float = GRIPPER_FORCE,
                    reset: bool = False) -> None:
        """Finger1 -> q, finger2 -> -q (open -0.01, closed 0.0075); force in N."""
        f1, f2 = finger_joints(side)
        self.gripper_cmd[side] = (opening_q, force)  # the last command (sim.carry_model re-issues it)
        if self.calibration is not None:
            opening_q = opening_q + self.calibration.finger[side]
        if reset:
            self._reset((f1, f2), (opening_q, -opening_q))
        self._position_targets((f1, f2), (opening_q, -opening_q), force=force)

    def gripper_position(self, side: str) -> float:
        """Finger1 joint value (the gripper's q)."""
        q = float(self._positions(finger_joints(side)[:1])[0])
        return q if self.calibration is None else q - self.calibration.finger[side]

    def open_gripper(self, side: str, force: float = GRIPPER_FORCE) -> None:
        self.set_gripper(side, GRIPPER_OPEN, force)

    def close_gripper(self, side: str, force: float = GRIPPER_FORCE) -> None:
        self.set_gripper(side, GRIPPER_CLOSED, force)

    # -------------------------------------------------------------------- PTU
    def set_ptu(self, pan: float, tilt: float, reset: bool = False) -> None:
        if self.calibration is not None:  # the commanded angles -> the true ones
            pan, tilt = self.calibration.ptu_true(pan, tilt)
        if reset:
            self._reset(PTU_JOINTS, (pan, tilt))
        self._position_targets(PTU_JOINTS, (pan, tilt))

    def ptu_angles(self) -> tuple[float, float]:
        pan, tilt = self._positions(PTU_JOINTS)
        if self.calibration is not None:  # what the encoders read
            return self.calibration.ptu_encoder(pan, tilt)
        return float(pan), float(tilt)

    # ----------------------------------------------------------------- wheels
    def set_wheel_velocities(self, left: float, right: float) -> None:
        """Wheel angular velocities in rad/s (positive drives forward).

        Velocity motors with ``limits.wheel_force``; releases the brake. A (0, 0)
        command brakes (``brake``) if both wheels already turn slower than
        ``BRAKE_SPEED`` rad/s, otherwise it is a 0 rad/s velocity command and the robot
        decelerates; a control loop that keeps sending (0, 0) thus ends up braked.
        (A 0 rad/s velocity motor alone lets a resting base creep, ~5 mm per 10 s.)
        """
        if left == 0.0 and right == 0.0:
            if self.braked:
                return
            speeds = [p.getJointState(self.body, self.joints[n], **self._cid())[1] for n in WHEEL_JOINTS]
            if max(abs(s) for s in speeds) < self.BRAKE_SPEED:
                self.brake()
                return
        self._set_wheel_anchors(False)
        for name, w in zip(WHEEL_JOINTS, (left, right)):
            vmax = self._joint_info[name][3]
            p.setJointMotorControl2(
                self.body, self.joints[name], p.VELOCITY_CONTROL,
                targetVelocity=_clip(w, -vmax, vmax),
                force=self.limits.wheel_force, **self._cid())

    def brake(self) -> None:
        """Parking brake for a (nearly) stopped robot.

        Holds both wheels at their current angle (position motors, target velocity 0)
        and turns on friction anchors for the wheel contacts: PyBullet's velocity-level
        friction otherwise lets a resting base creep by 1-2 mm (and yaw by ~1e-3 rad)
        per 10 s. Braking a moving robot makes it roll back to where the brake was
        applied, so let it slow down first (``set_wheel_velocities`` does).
        """
        for name in WHEEL_JOINTS:
            j = self.joints[name]
            angle = p.getJointState(self.body, j, **self._cid())[0]
            p.setJointMotorControl2(
                self.body, j, p.POSITION_CONTROL, targetPosition=angle, targetVelocity=0.0,
                force=self.limits.wheel_force, **self._cid())
        self._set_wheel_anchors(True)

    @property
    def braked(self) -> bool:
        return self._braked

    def _set_wheel_anchors(self, on: bool) -> None:
        """Friction anchors on (parked) / off (rolling: a stale anchored contact point
        would stick to the rolling wheel for centimetres and make the base veer).

        The flag only reaches new contact points, so the wheel colliders are re-added
        (setCollisionFilterGroupMask, which drops their contact manifolds; the contacts
        are found again in the next step's collision detection). The wheels are put in
        the robot's collision group ``lidar.ROBOT_GROUP`` with mask -1, as
        ``lidar.mark_robot`` does for all links; every other body still collides with them.
        """
        if on == self._braked:
            return
        for name in WHEEL_JOINTS:
            j = self.joints[name]
            p.changeDynamics(self.body, j, frictionAnchor=int(on), **self._cid())
            p.setCollisionFilterGroupMask(self.body, j, ROBOT_GROUP, -1, **self._cid())
        self._braked = on

    def teleport(self, pose_xy_yaw, z: float = 0.0) -> None:
        """Move base_footprint to (x, y, yaw) at rest and brake there."""
        x, y, yaw = pose_xy_yaw
        T = pose_matrix([x, y, z], p.getQuaternionFromEuler([0, 0, yaw])) @ self._T_base_com
        p.resetBasePositionAndOrientation(self.body, T[:3, 3].tolist(), _quat(T), **self._cid())
        p.resetBaseVelocity(self.body, [0, 0, 0], [0, 0, 0], **self._cid())
        self._set_wheel_anchors(False)  # drop contacts anchored at the old place
        self.brake()

    def drive(self, v: float, w: float) -> tuple[float, float]:
        """Unicycle command (m/s, rad/s) -> wheel speeds; returns the clamped (v, w)."""
        lim = self.limits
        v = _clip(v, lim.v_min, lim.v_max)
        w = _clip(w, -lim.w_max, lim.w_max)
        half = 0.5 * WHEEL_SEPARATION
        self.set_wheel_velocities((v - w * half) / WHEEL_RADIUS, (v + w * half) / WHEEL_RADIUS)
        return v, w

    def wheel_angles(self) -> tuple[float, float]:
        left, right = self._positions(WHEEL_JOINTS)
        if self.calibration is not None:  # the true robot's wheels, through the nominal odometry
            return self.calibration.wheel_encoder(left, right)
        return float(left), float(right)

    # ------------------------------------------------------------------ poses
    def base_pose(self) -> tuple[float, float, float]:
        """Ground-truth (x, y, yaw) of base_footprint in the world."""
        T = self._base_frame()
        return float(T[0, 3]), float(T[1, 3]), float(math.atan2(T[1, 0], T[0, 0]))

    def _base_frame(self) -> np.ndarray:
        pos, quat = p.getBasePositionAndOrientation(self.body, **self._cid())
        T = pose_matrix(pos, quat)
        return T @ self._T_com_base

    def link_pose(self, name: str) -> np.ndarray:
        """4x4 world pose of a URDF link frame (not its centre of mass); links merged into
        another (frozen arms) from the fixed pose in it."""
        idx, T_in = (self.links[name], None) if name in self.links else self._merged[name]
        if idx == -1:
            T = self._base_frame()
        else:
            st = p.getLinkState(self.body, idx, computeForwardKinematics=True, **self._cid())
            T = pose_matrix(st[4], st[5])
        return T if T_in is None else T @ T_in

    def link_pose_in_base(self, name: str) -> np.ndarray:
        """4x4 pose of a link frame relative to base_footprint."""
        return np.linalg.inv(self.link_pose("base_footprint")) @ self.link_pose(name)
