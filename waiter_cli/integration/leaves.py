"""The behaviour tree's leaves: each wraps one skill and turns its ``Failure`` into FAILURE
with the failure as its feedback message.

A leaf runs over two ticks, as an asynchronous action of BehaviorTree.CPP: RUNNING on the
first ("started"), the skill's result on the next. What leaves hand each other (handles,
the picked tray, the believed base pose) is on the py_trees blackboard, cleared at the
start of every trial (:func:`waiter_cli.integration.tree.build`); the simulation and the
trial's measurements are in the shared :class:`Trial`. Navigation and docking leaves: see
:mod:`.drive_leaves`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import py_trees
from py_trees.common import Access, Status

from waiter_cli.skills import Failure, failed


@dataclass
class Trial:
    """One trial's simulation and what the leaves measure (the kind makes it, the leaves fill it)."""

    ctx: Any             # TrialContext: the seeded streams
    p: Any               # IntegrationParams
    conf: Any            # the configuration
    sim: Any             # SimWorld
    scene: Any           # PlanningScene
    grid: Any            # the navigation map (its own frame)
    pipeline: Any        # PerceptionParams
    log: Any = None      # ArmLog of pick and place
    map_frame: Any = None  # MapFrame: the map's registration (None: the map is in the world frame)
    map_surface: Any = None  # the map's surface points for the navigator's fine ICP (None: its cells)
    clock: float = 0.0   # simulated seconds so far
    metrics: dict = field(default_factory=dict)
    phases: list = field(default_factory=list)   # (name, t0, t1) in trial time
    samples: dict = field(default_factory=lambda: {"t": [], "tilt": [], "z": [], "phase": []})
    driven: list = field(default_factory=list)   # (x, y, tilt) along every drive
    carry: Any = None    # CarryMonitor while carrying
    nav_events: list = field(default_factory=list)  # (trial time, leaf, what the navigator did)
    collisions: int = 0
    collided_with: list = field(default_factory=list)
    lost_belief: Any = None  # where the navigator believed it stopped when a drive failed (a retry starts there)
    edge: Any = None  # the place table's near edge seen from the pre-stance: its offset from the map's (m; .surface)

    def phase(self, name: str, seconds: float) -> None:
        self.phases.append((name, round(self.clock, 3), round(self.clock + seconds, 3)))
        self.clock += seconds

    def collided(self, n: int, what) -> None:
        self.collisions += n
        self.collided_with += [w for w in what if w not in self.collided_with]


class Streams:
    """``ctx.rng`` with a suffix, so a retried skill draws new noise (the first try: the plain streams)."""

    def __init__(self, ctx, suffix: str = ""):
        self.ctx, self.suffix = ctx, suffix

    def rng(self, stream: str) -> np.random.Generator:
        return self.ctx.rng(f"{stream}/{self.suffix}" if self.suffix else stream)


class SkillLeaf(py_trees.behaviour.Behaviour):
    """RUNNING on the first tick, then ``act()``'s result: None or a value -> SUCCESS, a Failure -> FAILURE."""

    keys: tuple[tuple[str, Access], ...] = ()

    def __init__(self, name: str, trial: Trial):
        super().__init__(name)
        self.trial = trial
        self.bb = self.attach_blackboard_client(name=name)
        for key, access in self.keys:
            self.bb.register_key(key=key, access=access)
        self.runs = 0
        self._started = False

    def initialise(self) -> None:
        self._started = False

    def update(self) -> Status:
        if not self._started:
            self._started = True
            self.runs += 1
            self.feedback_message = "started"
            return Status.RUNNING
        self.trial.sim.node, self.trial.sim.stage = self.name, ""  # for the recording
        res = self.act()
        if failed(res):
            self.feedback_message = str(res)
            self.trial.metrics.setdefault("skill_stage", res.stage)
            return Status.FAILURE
        self.trial.metrics.pop("skill_stage", None)
        self.feedback_message = res if isinstance(res, str) else "done"
        return Status.SUCCESS

    def act(self):
        raise NotImplementedError


def for_place(t: Trial):
    """The manipulation parameters for picking the tray that goes to ``params.place.table``: a
    table lower than the tray's (the map's heights) makes the stance and grasp searches check
    the place's lowering that much deeper (``sequence.place_below_m``; the arms' reach down
    is the held grasp's, wherever the base then stands)."""
    mp, world = t.p.manipulation, t.sim.world
    below = world.surface_height(t.sim.scenario.tray.table) - world.surface_height(t.p.place.table)
    if below <= 0:
        return mp
    return mp.model_copy(update={"sequence": mp.sequence.model_copy(update={"place_below_m": round(below, 4)})})


class Look(SkillLeaf):
    """Point the PTU (LookAtTheTray, LookUp) and let it settle."""

    def __init__(self, name: str, trial: Trial, pan: float, tilt: float):
        super().__init__(name, trial)
        self.pan, self.tilt = pan, tilt

    def act(self):
        t = self.trial
        t.sim.robot.set_ptu(self.pan, self.tilt)
        t.sim.step_seconds(t.p.ptu_settle_s)
        t.phase("look", t.p.ptu_settle_s)
        return f"PTU at pan {self.pan:.2f}, tilt {self.tilt:.2f}"


class DetectHandles(SkillLeaf):
    """The perceive skill: both handles in the depth cloud (base frame), k readings averaged."""

    keys = (("handles", Access.WRITE),)

    def act(self):
        from waiter_cli.perception.skill import perceive

        t = self.trial
        pan, tilt = t.sim.robot.ptu_angles()
        streams = Streams(t.ctx, f"{self.name}{self.runs}" if self.runs > 1 else "")
        sensed = perceive(streams, t.sim, t.sim.scenario.sensors.camera, t.pipeline, pan, tilt, 0.0)
        if failed(sensed):
            return sensed
        est = sensed.estimate
        self.bb.handles = (np.asarray(est.right, float), np.asarray(est.left, float))
        if "right_handle_err_mm" not in t.metrics:  # scoring only: the truth at the first detection
            truth = t.sim.handles_in_base()
            for side, v in (("right", est.right), ("left", est.left)):
                t.metrics[f"{side}_handle_err_mm"] = round(1000 * float(np.linalg.norm(v - truth[side])), 3)
        return "handles found"


class AlignBase(SkillLeaf):
    """The align skill (``manipulation.skills.align``): drive to the stance from which both
    grasps are reachable, re-perceive the handles; then the planning scene at the believed pose."""

    keys = (("handles", Access.WRITE), ("base_belief", Access.WRITE), ("q_seed", Access.WRITE))

    def act(self):
        try:
            from waiter_cli.manipulation.skills import align
        except ImportError:
            return Failure("align", "alignment skill not available (waiter_cli.manipulation.skills.align)")
        from waiter_cli.kinematics.phoebe import shared_kinematics
        from waiter_cli.perception.skill import perceive

        t = self.trial
        right, left = self.bb.handles
        looks = [0]  # re-looks so far (their stream suffixes: AlignBase1, AlignBase2, ...)

        def look(aim=None):
            looks[0] += 1
            pan, tilt = shared_kinematics().aim_ptu(aim) if aim is not None else t.sim.robot.ptu_angles()
            s = perceive(Streams(t.ctx, f"{self.name}{looks[0]}"), t.sim, t.sim.scenario.sensors.camera, t.pipeline,
                         pan, tilt, t.p.ptu_settle_s)
            return s if failed(s) else (np.asarray(s.estimate.right, float), np.asarray(s.estimate.left, float))

        t.scene.set_base_pose(*self.bb.base_belief)  # the skill checks the swept poses from here
        res = align(t.sim, t.scene, for_place(t), t.ctx.rng("align"), right, left, self.bb.base_belief, look,
                    t.log)
        m = t.log.metrics  # the drive's simulated seconds and each re-look's PTU settle
        t.phase("align", float(m.get("align_s", 0.0)) + looks[0] * t.p.ptu_settle_s)
        for k in ("stance_dx_mm", "stance_dy_mm", "stance_dyaw_deg", "align_drives", "align_residual_x_mm",
                  "align_residual_y_mm", "align_residual_yaw_deg"):
            if k in m:
                t.metrics[k] = m[k]
        if failed(res):
            return res
        t.scene.set_base_pose(*res.base_belief)
        self.bb.base_belief = tuple(res.base_belief)
        self.bb.handles = (np.asarray(res.right, float), np.asarray(res.left, float))
        self.bb.q_seed = res.q_seed  # the stance's checked pre-grasp (right, left): the pick tries it first
        return f"aligned ({m.get('align_drives', 0)} drive(s)), handles re-perceived"


class PickTray(SkillLeaf):
    """The pick skill with the perceived (or re-perceived) handle points; after AlignBase its
    IK first continues the stance search's pre-grasp solution (``Aligned.q_seed``), the one
    whose whole sequence the stance was chosen for, as the manipulation campaign does."""

    keys = (("handles", Access.READ), ("picked", Access.WRITE), ("base_belief", Access.READ),
            ("q_seed", Access.READ))

    def act(self):
        from waiter_cli.manipulation.skills import pick

        t = self.trial
        right, left = self.bb.handles
        t.scene.set_base_pose(*self.bb.base_belief)
        t0 = t.clock
        n0 = len(t.log.monitor.t)
        res = pick(t.sim, t.scene, for_place(t), t.ctx.rng("ik"), right, left, t.log, self.bb.q_seed)
        _copy_arm_samples(t, n0, t0, "pick")
        t.phase("pick", float(t.log.metrics.get("sim_time_s", 0.0)))
        if failed(res):
            return res
        self.bb.picked = res
        return "tray lifted"


def _copy_arm_samples(t: Trial, n0: int, t0: float, phase: str, ex_t0: float = 0.0) -> None:
    """The arm monitor's tray samples from index ``n0`` into the trial's, in trial time."""
    mon = t.log.monitor
    for k in range(n0, len(mon.t)):
        t.samples["t"].append(round(t0 + mon.t[k] - ex_t0, 3))
        t.samples["tilt"].append(mon.tilt[k])
        t.samples["z"].append(mon.z[k])
        t.samples["phase"].append(phase)


class PlaceTray(SkillLeaf):
    """The target table's surface found in the depth cloud (default tree: GoToTable's look
    from the pre-stance, else a look from here), then the place skill on it from the believed
    base pose; then score the place against the truth."""

    keys = (("picked", Access.READ), ("base_belief", Access.READ), ("place_target", Access.READ),
            ("surface", Access.READ))

    def act(self):
        from waiter_cli.manipulation.skills import place

        from .surface import perceive_surface

        t = self.trial
        table = t.p.place.table
        surface_z = None  # the thesis's tree: the table's height from the map
        if t.p.tree.perceive_surface:
            surface_z = self.bb.surface  # GoToTable's look from the pre-stance
            t.metrics["surface_seen_from"] = "pre-stance"
            if surface_z is None or failed(surface_z):  # none: look from here (the tray may hide the top)
                first = surface_z
                surface_z = perceive_surface(t, table, self.bb.base_belief, self.bb.picked, "surface2",
                                             " from the stance")
                t.metrics["surface_seen_from"] = "stance"
                if failed(surface_z):  # both looks' reasons
                    return surface_z if first is None else Failure("surface", f"{first.reason}; {surface_z.reason}")
        t.scene.set_base_pose(*self.bb.base_belief)
        picked = self.bb.picked
        ex_t0 = picked.run.ex.time
        n0 = len(t.log.monitor.t)
        res = place(t.sim, t.scene, picked, table, surface_z)  # lowered onto the surface it saw
        _copy_arm_samples(t, n0, t.clock, "place", ex_t0)
        t.phase("place", picked.run.ex.time - ex_t0)
        self._score(t, table)
        return res if failed(res) else f"tray on {table}"

    def _score(self, t: Trial, table: str) -> None:
        from waiter_cli.sim.arm_exec import tilt_deg
        from waiter_cli.sim.contacts import collisions

        T = t.sim.tray_pose()  # ground truth, scoring only
        tx, ty = self.bb.place_target
        m = t.metrics
        m["place_error_mm"] = round(1000 * float(np.hypot(T[0, 3] - tx, T[1, 3] - ty)), 2)
        m["place_final_tilt_deg"] = round(tilt_deg(T), 3)
        m["place_height_err_mm"] = round(1000 * (T[2, 3] - t.sim.world.surface_height(table)), 2)
        m["released"] = int(not self.bb.picked.run.ex.tray_contacts())  # no finger on the tray after the retreat
        touching = collisions(t.sim.client, t.sim.robot, t.sim.bodies, {})
        m["place_contacts"] = ",".join(sorted({c.label for c in touching}))
