"""Recording a trial's motion for ``waiter replay``: body poses, the robot's joints, the stage.

The worker turns a recording on for the trials whose artifacts are kept
(``with recording(on) as rec``); ``build_world`` attaches the active recorder to the first
world built in the trial (``Recorder.attach``), which then samples after every physics step
(``SimWorld.post_step``) each time the simulated time crosses a multiple of ``1 / rate_hz``
(20 Hz by default), and once at attachment (t = 0, before settling).

A recorder only reads: ``getBasePositionAndOrientation`` of every body of the world and
``getJointStates`` of the robot's movable joints, on the trial's client. It never steps,
draws a random number or sets anything, so a trial's row is the same with and without it.
Each sample also keeps what the trial is doing: ``SimWorld.stage`` (perceive, align, the pick's
stages) behind the behaviour tree's running leaf ``SimWorld.node``, e.g. ``Pick: lift``.

``Recorder.arrays()`` is what the trial's artifacts get (keys ``motion_*``, saved with the
row's other artifacts in ``artifacts/trial_NNNN.npz``); :func:`load_motion` reads them back.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass

import numpy as np
import pybullet as p

RATE_HZ = 20.0
PREFIX = "motion_"
_ACTIVE: list = []   # the recorder of the trial running in this process (a stack, innermost last)


def active():
    """The recorder the running trial asked for (None: recording is off)."""
    return _ACTIVE[-1] if _ACTIVE else None


@contextlib.contextmanager
def recording(on: bool = True, rate_hz: float = RATE_HZ):
    """``with recording(on) as rec:`` run a trial; ``rec.arrays()`` after it (empty when off)."""
    rec = Recorder(rate_hz)
    if not on:
        yield rec
        return
    _ACTIVE.append(rec)
    try:
        yield rec
    finally:
        _ACTIVE.remove(rec)


class Recorder:
    """Samples one world at ``rate_hz`` of simulated time (see the module docstring)."""

    def __init__(self, rate_hz: float = RATE_HZ):
        self.rate_hz = float(rate_hz)
        self.sim = None
        self.steps = 0
        self.next_step = 0       # the step count at which the next sample is due
        self.t: list[float] = []
        self.pos: list = []
        self.quat: list = []
        self.q: list = []
        self.stage: list[str] = []

    def attach(self, sim) -> None:
        """Record ``sim`` (the first world of the trial; later ones are not recorded)."""
        if self.sim is not None:
            return
        self.sim = sim
        c = sim.client
        self.bodies = sorted(sim.names)          # body ids; names from sim.names
        self.robot = sim.robot.body
        self.joints = [j for j in range(p.getNumJoints(self.robot, physicsClientId=c))
                       if p.getJointInfo(self.robot, j, physicsClientId=c)[2] != p.JOINT_FIXED]
        self.dt = float(sim.time_step)
        sim.post_step["recorder"] = self.on_step
        self._sample(0.0)

    def on_step(self) -> None:
        self.steps += 1
        if self.steps >= self.next_step:
            self._sample(self.steps * self.dt)

    def _sample(self, t: float) -> None:
        c = self.sim.client
        for b in self.bodies:
            pos, quat = p.getBasePositionAndOrientation(b, physicsClientId=c)
            self.pos.append(pos)
            self.quat.append(quat)
        self.q.append([s[0] for s in p.getJointStates(self.robot, self.joints, physicsClientId=c)])
        self.t.append(t)
        node, stage = self.sim.node, self.sim.stage
        self.stage.append(f"{node}: {stage}" if node and stage else node or stage)
        k = int(np.floor(t * self.rate_hz + 1e-6)) + 1      # the next multiple of 1 / rate_hz ...
        self.next_step = int(np.ceil(k / self.rate_hz / self.dt - 1e-6))   # ... and the step reaching it

    def arrays(self) -> dict[str, np.ndarray]:
        """The recording as artifacts (``motion_*`` arrays); empty if nothing was recorded."""
        if self.sim is None:
            return {}
        n, nb = len(self.t), len(self.bodies)
        stages, codes = np.unique(np.asarray(self.stage, dtype=str), return_inverse=True)
        return {
            f"{PREFIX}t": np.asarray(self.t, np.float64),
            f"{PREFIX}pos": np.asarray(self.pos, np.float32).reshape(n, nb, 3),
            f"{PREFIX}quat": np.asarray(self.quat, np.float32).reshape(n, nb, 4),
            f"{PREFIX}q": np.asarray(self.q, np.float32).reshape(n, len(self.joints)),
            f"{PREFIX}stage": codes.astype(np.uint16),
            f"{PREFIX}stages": stages,
            f"{PREFIX}bodies": np.asarray([self.sim.names[b] for b in self.bodies]),
            f"{PREFIX}joints": np.asarray(self.joints, np.int32),
            f"{PREFIX}rate_hz": np.asarray(self.rate_hz),
        }


@dataclass
class Motion:
    """A recording read back: ``n`` samples at ``t``; per sample the poses of ``bodies``
    (``pos`` n x B x 3, ``quat`` n x B x 4, x y z w), the robot's ``joints`` (``q`` n x J)
    and the stage."""

    t: np.ndarray
    pos: np.ndarray
    quat: np.ndarray
    q: np.ndarray
    stage: list[str]
    bodies: list[str]
    joints: list[int]
    rate_hz: float

    @property
    def duration(self) -> float:
        return float(self.t[-1]) if len(self.t) else 0.0


def has_motion(data) -> bool:
    return f"{PREFIX}t" in data


def load_motion(data) -> Motion:
    """A ``Motion`` from an npz (or dict) holding ``Recorder.arrays()``."""
    g = lambda k: data[PREFIX + k]  # noqa: E731
    stages = [str(s) for s in g("stages")]
    return Motion(np.asarray(g("t"), float), np.asarray(g("pos"), float), np.asarray(g("quat"), float),
                  np.asarray(g("q"), float), [stages[i] for i in g("stage")], [str(b) for b in g("bodies")],
                  [int(j) for j in g("joints")], float(g("rate_hz")))
