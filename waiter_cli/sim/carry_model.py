"""The carry model: while the arms only hold a posture, Phoebe's arm joints are fixed.

``to_carry_model(sim)`` replaces the robot's 32-link body by a variant whose 14 arm joints are
``fixed`` at the values they have now (``sim.frozen``: the fixed links merged into the base,
their inertia with them) while the four fingers stay joints, so the tray is still a free body
held only by the friction of the closed fingers (their joint forces, the linkage and the pad
friction are given to the new body as to the old one); ``to_full_model(sim)`` brings the full
robot back with the arms at those values. Both hand-overs keep the pose and velocity of the base
and of every remaining joint (wheels, casters, PTU, fingers); the merged arm links keep their
poses exactly and move with the base (their joint velocities were those of a held posture, a
few mrad/s). Contact impulses of the solver's warm start are not carried over (new manifolds).

The same ``Phoebe`` object is rebound to the new body (its ``body``, joint and link maps), and
the world's references to the robot's body id are updated: ``sim.names``, the gripper
executor's finger links (``SimWorld.pre_step["finger_linkage"]``) and the recorder.
"""

from __future__ import annotations

import numpy as np
import pybullet as p

from waiter_cli.sim.camera import pose_matrix

_REBIND = ("body", "joints", "links", "_joint_info", "_fixed", "_merged", "_T_base_com", "_T_com_base",
           "frozen_arm_q", "_braked")


def _states(robot) -> dict[str, tuple[float, float]]:
    c = robot.client
    names = [n for n in robot.joints if n not in robot._fixed]
    idx = [robot.joints[n] for n in names]
    return {n: (s[0], s[1]) for n, s in zip(names, p.getJointStates(robot.body, idx, physicsClientId=c))}


def _swap(sim, frozen: bool, arm_q: dict | None) -> None:
    from waiter_cli.kinematics.phoebe import ARM_JOINTS
    from waiter_cli.sim.lidar import mark_robot
    from waiter_cli.sim.robot import SIDES, Phoebe

    robot, c = sim.robot, sim.client
    old = robot.body
    T_bf = robot.link_pose("base_footprint")
    v_com, w = (np.asarray(v) for v in p.getBaseVelocity(old, physicsClientId=c))
    p_com_old = (T_bf @ robot._T_base_com)[:3, 3]
    states = _states(robot)
    if arm_q is None:  # the actual arm joints (not the encoder's), into the frozen model
        arm_q = {s: np.array([states[n][0] for n in ARM_JOINTS[s]]) for s in SIDES}
    braked = robot.braked
    old_names = {j: n for n, j in robot.joints.items()}  # joint index -> name of the body going away
    dyn = {n: p.getDynamicsInfo(old, robot.links[n], physicsClientId=c)[7] for side in SIDES
           for n in (f"{side}_arm_gripper_finger1_link", f"{side}_arm_gripper_finger2_link")}  # spinning friction
    p.removeBody(old, physicsClientId=c)
    new = Phoebe.load(c, (0.0, 0.0, 0.0), arm_q=arm_q, limits=robot.limits, frozen_arms=frozen,
                      frozen_fingers=False)
    for k in _REBIND:
        setattr(robot, k, getattr(new, k))
    if not frozen:
        robot.frozen_arm_q = None
    else:  # what arm_positions reports (the encoder's values)
        cal = robot.calibration
        robot.frozen_arm_q = {s: q - (cal.arm_offset[s] if cal is not None else 0.0) for s, q in arm_q.items()}
    b = robot.body
    T_com = T_bf @ robot._T_base_com
    v_new = v_com + np.cross(w, T_com[:3, 3] - p_com_old)
    from waiter_cli.sim.robot import _quat

    p.resetBasePositionAndOrientation(b, T_com[:3, 3].tolist(), _quat(T_com), physicsClientId=c)
    p.resetBaseVelocity(b, v_new.tolist(), w.tolist(), physicsClientId=c)
    for n, (q, qd) in states.items():
        if n in robot.joints and n not in robot._fixed:
            p.resetJointState(b, robot.joints[n], q, qd, physicsClientId=c)
    for n, spin in dyn.items():
        p.changeDynamics(b, robot.links[n], spinningFriction=spin, physicsClientId=c)
    mark_robot(c, b)
    # motors as the executor left them: arms and PTU held where they are, the fingers' motors
    # with their last command (the squeeze; the linkage is the pre-step hook's joint forces)
    cmd, arm_cmd = dict(robot.gripper_cmd), dict(robot.arm_cmd)
    robot._braked = False
    robot.hold()
    for s, (q, force) in cmd.items():
        robot.set_gripper(s, q, force)
    if not frozen:  # the arms' motors aim where the executor last commanded them (they sag below it)
        for s, q in arm_cmd.items():
            robot.set_arm_positions(s, q)
    if not braked:
        robot.set_wheel_velocities(*[states[n][1] for n in ("left_wheel_joint", "right_wheel_joint")])
    sim.names.pop(old, None)
    sim.names[b] = "robot"
    hook = sim.pre_step.get("finger_linkage")
    ex = getattr(hook, "__self__", None)
    if ex is not None and hasattr(ex, "finger_links"):
        ex.finger_links = {s: (robot.links[f"{s}_arm_gripper_finger1_link"], robot.links[f"{s}_arm_gripper_finger2_link"])
                           for s in SIDES}
    rec = getattr(sim.post_step.get("recorder"), "__self__", None)
    if rec is not None:
        _rebind_recorder(rec, old, old_names, robot, arm_q if frozen else {})


def _rebind_recorder(rec, old: int, old_names: dict, robot, arm_q: dict) -> None:
    """The recorder samples the robot's joints by index (the full model's movable joints): in the
    carry model the arm joints are constant, so it reads them by name from the robot."""
    rec.bodies = [robot.body if x == old else x for x in rec.bodies]
    if not hasattr(rec, "joint_names"):
        rec.joint_names = [old_names[j] for j in rec.joints]
    rec.robot = robot.body
    frozen = {n: float(v) for s, q in arm_q.items() for n, v in zip(_arm_names(s), q)}
    rec.frozen = frozen
    rec.joints = [robot.joints[n] for n in rec.joint_names if n not in frozen]
    if "_sample" not in rec.__dict__:
        sample = rec._sample

        def full_width(t: float) -> None:  # the recording's rows keep the full model's joints
            sample(t)
            got = iter(rec.q[-1])
            rec.q[-1] = [rec.frozen[n] if n in rec.frozen else next(got) for n in rec.joint_names]
        rec._sample = full_width


def _arm_names(side: str):
    from waiter_cli.kinematics.phoebe import ARM_JOINTS

    return ARM_JOINTS[side]


def to_carry_model(sim) -> None:
    """The robot's arms fixed where they are, the fingers joints (see the module docstring)."""
    from waiter_cli.kinematics.phoebe import urdf_path
    from waiter_cli.paths import robot_models_dir

    if urdf_path() != robot_models_dir() / "phoebe.urdf":
        return  # sim.frozen freezes phoebe.urdf only: another model (phoebe_thesis) carries in full
    if sim.robot.frozen_arm_q is None:
        _swap(sim, True, None)


def to_full_model(sim) -> None:
    """The full robot again, the arms at the values they were fixed at."""
    robot = sim.robot
    if robot.frozen_arm_q is not None:
        cal = robot.calibration
        q = {s: v + (cal.arm_offset[s] if cal is not None else 0.0) for s, v in robot.frozen_arm_q.items()}
        _swap(sim, False, q)


def link_states(sim) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Every URDF link's world pose, linear and angular velocity (for checking a hand-over)."""
    robot, c = sim.robot, sim.client
    out = {}
    v, w = (np.asarray(x) for x in p.getBaseVelocity(robot.body, physicsClientId=c))
    T_com = robot.link_pose("base_footprint") @ robot._T_base_com
    for name in list(robot.links) + list(robot._merged):
        T = robot.link_pose(name)
        idx = robot.links[name] if name in robot.links else robot._merged[name][0]
        if idx == -1:
            lv = v + np.cross(w, T[:3, 3] - T_com[:3, 3])
            out[name] = (T, lv, w)
        else:
            st = p.getLinkState(robot.body, idx, computeLinkVelocity=True, computeForwardKinematics=True,
                                physicsClientId=c)
            origin = pose_matrix(st[0], st[1])[:3, 3]  # the link's centre of mass
            lv = np.asarray(st[6]) + np.cross(np.asarray(st[7]), T[:3, 3] - origin)
            out[name] = (T, lv, np.asarray(st[7]))
    return out
