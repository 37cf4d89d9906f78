"""Arm execution in the physics client: both arms follow one time-parameterised joint
trajectory in lockstep (position motors, joint speed limit 1 rad/s), grippers close with
force, and a monitor records the tray's tilt/height and the contacts that decide failures.
Used by ``waiter_cli.manipulation.pick``; a trajectory is any object with ``duration`` (s)
and ``sample(t)`` -> 14 joint values (right arm then left), e.g. ``manipulation.timing.Trajectory``.

Grasp model: friction and contact only, no constraint to the tray ever. The fingers are
position motors with a force limit (``GRIPPER_FORCE`` N); the tray is carried by the contact
forces of the closed fingers on its handles (tray1: the tab rests on the lower finger and is
pinched from above; tray2: the bar is pinched sideways, mu 1.5 x 1), so a grasp can slip,
tilt or drop the tray exactly as far as the contact solver lets it. Gripper details added at
run time (``prepare_grippers``), mechanical facts of the Cyton gripper and of its simulation:

* the two fingers are coupled (one servo; the URDF's mimic, which PyBullet ignores): a
  linkage force on the common mode q1 + q2 (``LINKAGE_STIFFNESS``/``LINKAGE_DAMPING``,
  applied every step as joint forces) keeps finger2 = -finger1, so the jaws centre on the
  handle. Not a ``JOINT_GEAR`` constraint: with both finger motors it is redundant (three
  rows on two joints) and its position correction fights the motors (1.4 mm common-mode
  offset and 2.9 N opposing motor forces with nothing in the gripper, under gravity); on a
  bar held by the other arm too it squeezed tray2 with ~3 N per side, and with the solver
  converged better (below) it held the jaws so rigidly that one finger never reached an
  off-centre bar (3 of 3 tray2 trials failed ``grasp``);
* the rubber finger pads get torsional ("spinning") friction of a finite contact patch
  (mu x ~3 mm), without which a point-contact pinch cannot resist any torque about the
  closing axis;
* while the tray is held (close .. release) the physics runs at ``HOLD_SOLVER_ITERATIONS``,
  in every step, the executor's and a navigator's or straight drive's in the carry alike
  (set at the close, the client's own restored at the release). The grip force needs it: a
  force-limited finger motor is a solver constraint, and at the client's 50 iterations the
  motors of a closed gripper converged to ~10 N of a commanded 20 N (pad normal forces 8-12
  N per finger on tray1's tab and tray2's bar; 19-21 N at 100-300 iterations), so the carry
  squeezed half the commanded force (an explicit joint force instead, exact at any
  iteration count, let tray1 slide out of the grippers in a Table 9 carry: the motor's
  velocity constraint also damps the fingers). And tray2's bar is held 4 cm before its
  centre, so the fingers carry ~0.09 N m of gravity torque about the closing axis, mostly
  on torsional friction (the loaded contact points of the two fingers face each other),
  and at the client's 50 iterations the solver's residual
  lets the tray turn in the closed fingers, unsaturated friction and all (measured 0.85 /
  0.45 / 0.19 deg/s at 50 / 100 / 300 iterations, same trial; grip force, contact
  stiffness, friction anchors and pad torsional friction x 2.7 changed it little).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pybullet as p

SIDES = ("right", "left")
LINKAGE_STIFFNESS = 1000.0  # N/m on q1 + q2: 1 N per mm of common-mode offset (jaws off-centre)
LINKAGE_DAMPING = 2.0       # N s/m (the common mode of two 0.02 kg fingers: explicit, stable at 1/240 s)
HOLD_SOLVER_ITERATIONS = 150


def tilt_deg(T: np.ndarray) -> float:
    """Angle between the tray's z axis and the world vertical."""
    return math.degrees(math.acos(float(np.clip(T[2, 2], -1.0, 1.0))))


def roll_pitch_deg(T: np.ndarray) -> tuple[float, float]:
    R = T[:3, :3]
    return math.degrees(math.atan2(R[2, 1], R[2, 2])), math.degrees(-math.asin(float(np.clip(R[2, 0], -1, 1))))


@dataclass
class Monitor:
    """Samples of (sim time, stage, tilt deg, roll, pitch, tray z) and contact peaks."""

    t: list[float] = field(default_factory=list)
    stage: list[str] = field(default_factory=list)
    tilt: list[float] = field(default_factory=list)
    roll: list[float] = field(default_factory=list)
    pitch: list[float] = field(default_factory=list)
    z: list[float] = field(default_factory=list)

    def stage_max(self, stages, key="tilt") -> float:
        vals = [v for v, s in zip(getattr(self, key), self.stage) if s in stages]
        return max(vals) if vals else 0.0


class Executor:
    def __init__(self, sim, every: int = 6, monitor: Monitor | None = None):
        self.sim = sim
        self.client = sim.client
        self.robot = sim.robot
        self.dt = sim.time_step
        self.time = 0.0
        self.every = every
        self.mon = monitor if monitor is not None else Monitor()
        self._k = 0
        self.table_id = None  # the table whose contacts count (robot-table, tray-table)
        if sim.scenario.tray:
            self.use_table(sim.scenario.tray.table)
        self.finger_links = {s: (self.robot.links[f"{s}_arm_gripper_finger1_link"],
                                 self.robot.links[f"{s}_arm_gripper_finger2_link"]) for s in SIDES}
        self.hold_iterations = 0
        self.holding = False       # between a close and the next open (grippers)
        self._free_iterations = None  # the client's solver iterations while the grippers hold (restored at the open)

    def prepare_grippers(self, spinning_friction: float = 0.0045, couple: bool = True,
                         hold_iterations: int = HOLD_SOLVER_ITERATIONS) -> None:
        """Pad torsional friction, the finger coupling (``couple``) and the solver
        iterations while the tray is held (``hold_iterations``; 0: the client's own)."""
        b = self.robot.body
        for s in SIDES:
            for link in self.finger_links[s]:
                p.changeDynamics(b, link, spinningFriction=spinning_friction, physicsClientId=self.client)
        self.hold_iterations = int(hold_iterations)
        # the linkage is the gripper's mechanism, not the executor's: a SimWorld.pre_step hook,
        # so it acts in every step, the executor's and a navigator's or straight drive's in the
        # carry alike (one entry per robot)
        if couple:
            self.sim.pre_step["finger_linkage"] = self.linkage_forces
        else:
            self.sim.pre_step.pop("finger_linkage", None)

    def linkage_forces(self) -> None:
        """The coupling's joint forces for the next step: -k (q1 + q2) - c (q1' + q2') on both
        fingers (the common mode; the closing mode is the finger motors')."""
        b = self.robot.body
        for s in SIDES:
            f1, f2 = self.finger_links[s]
            (q1, v1, *_), (q2, v2, *_) = p.getJointStates(b, [f1, f2], physicsClientId=self.client)
            fc = -LINKAGE_STIFFNESS * (q1 + q2) - LINKAGE_DAMPING * (v1 + v2)
            for link in (f1, f2):
                p.setJointMotorControl2(b, link, p.TORQUE_CONTROL, force=fc, physicsClientId=self.client)

    def use_table(self, name: str) -> None:
        """Count contacts with the table ``name`` (the one the tray is taken from or put on)."""
        self.table_id = self.sim.bodies.get(name)

    # ------------------------------------------------------------------ stepping
    def _sample(self, stage: str) -> None:
        T = self.sim.tray_pose()
        r, pch = roll_pitch_deg(T)
        m = self.mon
        m.t.append(round(self.time, 4))
        m.stage.append(stage)
        m.tilt.append(tilt_deg(T))
        m.roll.append(r)
        m.pitch.append(pch)
        m.z.append(float(T[2, 3]))

    def step(self, stage: str, n: int = 1, probe=None) -> None:
        saved = None
        if self.holding and self.hold_iterations:
            saved = p.getPhysicsEngineParameters(physicsClientId=self.client)["numSolverIterations"]
            p.setPhysicsEngineParameter(numSolverIterations=self.hold_iterations, physicsClientId=self.client)
        self.sim.stage = stage  # for the recording
        try:
            for _ in range(n):
                self.sim.step(1)  # with the sim's per-step mechanisms (the finger linkage)
                self.time += self.dt
                self._k += 1
                if self._k % self.every == 0:
                    self._sample(stage)
                    if probe is not None:
                        probe()
        finally:
            if saved is not None:
                p.setPhysicsEngineParameter(numSolverIterations=int(saved), physicsClientId=self.client)

    def wait(self, seconds: float, stage: str, probe=None) -> None:
        self.step(stage, int(round(seconds / self.dt)), probe)

    def follow(self, traj, stage: str, settle_s: float = 0.25, probe=None, until=None) -> np.ndarray:
        """Both arms along ``traj`` (14 columns: right then left) in lockstep; returns the
        last commanded joints. ``until()`` (checked every step) ends the motion early: the
        arms are then held where they were commanded last (a guarded move)."""
        n = int(math.ceil(traj.duration / self.dt))
        q = traj.sample(0.0)
        for i in range(1, n + 1):
            q = traj.sample(i * self.dt)
            self.robot.set_arm_positions("right", q[:7])
            self.robot.set_arm_positions("left", q[7:])
            self.step(stage, 1, probe)
            if until is not None and until():
                break
        self.wait(settle_s, stage, probe)
        return np.asarray(q, float)

    # ------------------------------------------------------------------ grippers
    def grippers(self, close: bool, force: float, seconds: float, stage: str) -> None:
        """Close (or open) both grippers with ``force`` N per finger for ``seconds``. From the
        close to the next open the physics runs at ``hold_iterations`` in every step (whoever
        steps), so the fingers squeeze the commanded force (see the module's notes)."""
        for s in SIDES:
            (self.robot.close_gripper if close else self.robot.open_gripper)(s, force)
        if close and self.hold_iterations and self._free_iterations is None:
            self._free_iterations = p.getPhysicsEngineParameters(physicsClientId=self.client)["numSolverIterations"]
            p.setPhysicsEngineParameter(numSolverIterations=self.hold_iterations, physicsClientId=self.client)
        elif not close and self._free_iterations is not None:
            p.setPhysicsEngineParameter(numSolverIterations=int(self._free_iterations), physicsClientId=self.client)
            self._free_iterations = None
        self.holding = close
        self.wait(seconds, stage)

    def grip_force(self, side: str) -> float:
        """The squeeze of ``side``'s fingers on the tray (N): the mean of the two fingers'
        summed contact normal forces in the last step."""
        return 0.5 * sum(sum(cp[9] for cp in p.getContactPoints(self.robot.body, self.sim.tray_id, link,
                                                                physicsClientId=self.client))
                         for link in self.finger_links[side])

    # ------------------------------------------------------------------ contacts
    def tray_contacts(self) -> list[tuple[str, float]]:
        """(robot link name, normal force) of every robot-tray contact of the last step."""
        names = {v: k for k, v in self.robot.links.items()}
        return [(names.get(cp[3], str(cp[3])), float(cp[9]))
                for cp in p.getContactPoints(self.robot.body, self.sim.tray_id, physicsClientId=self.client)]

    def fingers_on_tray(self, side: str) -> tuple[bool, bool]:
        out = []
        for link in self.finger_links[side]:
            cps = p.getContactPoints(self.robot.body, self.sim.tray_id, link, physicsClientId=self.client)
            out.append(any(cp[8] < 0.001 for cp in cps))
        return out[0], out[1]

    def robot_table_force(self) -> float:
        if self.table_id is None:
            return 0.0
        return sum(cp[9] for cp in p.getContactPoints(self.robot.body, self.table_id, physicsClientId=self.client))

    def tray_table_force(self) -> float:
        if self.table_id is None:
            return 0.0
        return sum(cp[9] for cp in p.getContactPoints(self.sim.tray_id, self.table_id, physicsClientId=self.client))


class PeakProbe:
    """Tracks peaks during a stage: robot-tray contact force per link, tray displacement
    from a reference pose, robot-table force."""

    def __init__(self, ex: Executor):
        self.ex = ex
        self.T0 = ex.sim.tray_pose()
        self.max_force, self.max_link = 0.0, ""
        self.max_shift = 0.0
        self.max_table = 0.0

    def __call__(self) -> None:
        for link, f in self.ex.tray_contacts():
            if f > self.max_force:
                self.max_force, self.max_link = f, link
        T = self.ex.sim.tray_pose()
        self.max_shift = max(self.max_shift, float(np.linalg.norm(T[:3, 3] - self.T0[:3, 3])))
        self.max_table = max(self.max_table, self.ex.robot_table_force())
