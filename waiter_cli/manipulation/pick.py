"""The dual-arm pick and place sequence of the thesis, with its failure taxonomy (the
internals of ``manipulation.skills``; PyBullet only through ``sim.arm_exec`` and the
planning scene).

``PickPlace.pick``: perceived handles -> grasp targets (+ tray yaw) -> IK right pre-grasp ->
mirror (checked or strict) -> OMPL plan both arms to pre-grasp -> open -> Cartesian approach
-> close -> grasp check -> synchronous lift -> hold. ``PickPlace.place``: synchronous
lowering onto a table -> open -> retreat -> arms down (OMPL) -> final checks. Every failure
is decided by the simulation and raised as :class:`Abort` (stages ``ik``, ``planning``,
``cartesian_path``, ``handle_collision``, ``grasp``, ``unequal_arms``, ``dropped``,
``place_collision``); the skills return it as a ``waiter_cli.skills.Failure``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from waiter_cli.kinematics.phoebe import DOWN_RIGHT, mirror_right_to_left
from waiter_cli.manipulation import kinematics as K
from waiter_cli.manipulation.params import ManipulationParams
from waiter_cli.manipulation.planner import PlanResult, densify, path_valid, plan
from waiter_cli.manipulation.timing import parameterise
from waiter_cli.sim.arm_exec import Executor, Monitor, PeakProbe, tilt_deg


class Abort(Exception):
    """A stage failed (control flow inside the sequence; the skills return a Failure)."""

    def __init__(self, stage: str, reason: str):
        super().__init__(f"{stage}: {reason}")
        self.stage, self.reason = stage, reason


@dataclass
class ArmLog:
    """What pick and place measured, kept whether they succeed or fail: the metrics in the
    order they were measured (a campaign row's) and the tray's tilt/height samples."""

    metrics: dict = field(default_factory=dict)
    monitor: Monitor = field(default_factory=Monitor)


@dataclass
class Held:
    """The tray lifted in both grippers: the arms' joints and what the pick believed."""

    q_right: np.ndarray
    q_left: np.ndarray
    tray_in_base: np.ndarray  # perceived tray pose at the pick (base_footprint, on its table)
    approach: np.ndarray      # approach direction in base_footprint (the retreat is its opposite)
    table: str                # the table it was lifted from


def tray_pose_from_handles(right, left, handle_local_x: float, handle_z: float) -> tuple[np.ndarray, float]:
    """Tray frame (base coordinates) implied by the two handle reference points: centre
    between them, z from their height, yaw from their direction (right->left = tray -x->+x
    rotated; aligned tray: yaw 0 means the tray's long axis along base y)."""
    right, left = np.asarray(right, float), np.asarray(left, float)
    d = left - right
    yaw = math.atan2(-d[0], d[1])  # 0 when the handles differ only in +y
    c = 0.5 * (left + right)
    T = np.eye(4)
    # tray x axis points from its minus_x handle to its plus_x handle; which end is "left" is
    # irrelevant for a symmetric tray: take tray x = base -y direction turned by yaw
    T[:3, :3] = K.yaw_rot(yaw) @ np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    T[:3, 3] = (c[0], c[1], c[2] - handle_z)
    return T, yaw


class PickPlace:
    """One pick and place of one tray: the executor (its clock and monitor) and the planning
    state that ``place`` continues with after ``pick``."""

    def __init__(self, sim, scene, params: ManipulationParams, rng: np.random.Generator, log: ArmLog | None = None):
        self.sim, self.scene, self.p, self.rng = sim, scene, params, rng
        self.log = log if log is not None else ArmLog()
        self.ar, self.al = K.arm_model("right"), K.arm_model("left")
        self.ex = Executor(sim, params.record_every, self.log.monitor)
        self.ex.prepare_grippers(params.sequence.spinning_friction, params.sequence.couple_fingers)
        self.m: dict = self.log.metrics
        self.m.update({"plan_s": 0.0, "plan_length_rad": 0.0, "ik_s": 0.0, "exec_s": 0.0, "mirrored": 1})
        self.mirrored = True
        self.plans: list[PlanResult] = []
        self.first_plan = None

    # ------------------------------------------------------------------ helpers
    def _traj(self, path14, cartesian: bool):
        mp = self.p.motion
        ee = [np.array([self.ar.fk(q[:7])[:3, 3] for q in path14]),
              np.array([self.al.fk(q[7:])[:3, 3] for q in path14])]
        if cartesian:
            return parameterise(path14, ee, mp.qd_max, min(mp.v_lin, mp.cartesian_speed))
        return parameterise(path14, ee, mp.qd_max, mp.v_lin, speed_scale=mp.free_speed_scale)

    def _both(self, path_r, path_l=None) -> np.ndarray:
        if path_l is None:
            path_l = K.mirrored_path(path_r)
        n = max(len(path_r), len(path_l))
        pad = lambda a: np.vstack([a, np.repeat(a[-1:], n - len(a), axis=0)])
        return np.hstack([pad(np.asarray(path_r)), pad(np.asarray(path_l))])

    def _plan(self, q_r0, q_l0, q_r1, q_l1, what: str) -> np.ndarray:
        pp = self.p.planner
        mirror = self.mirrored and np.allclose(q_l0, mirror_right_to_left(q_r0), atol=1e-6) \
            and np.allclose(q_l1, mirror_right_to_left(q_r1), atol=1e-6)
        lo = np.concatenate([self.ar.lower, self.al.lower]) if not mirror else self.ar.lower
        hi = np.concatenate([self.ar.upper, self.al.upper]) if not mirror else self.ar.upper
        start = q_r0 if mirror else np.concatenate([q_r0, q_l0])
        goal = q_r1 if mirror else np.concatenate([q_r1, q_l1])
        checker = self.scene.checker("mirror" if mirror else "both")
        res = None
        for _ in range(pp.attempts):
            res = plan(start, goal, lo, hi, checker, pp.name, pp.time_limit, pp.resolution, pp.simplify)
            self.m["plan_s"] += res.plan_s + res.simplify_s
            if res.ok and path_valid(checker, res.path, pp.resolution)[0]:
                break
            if res.ok:
                res = PlanResult(False, planner=pp.name, reason="path failed the dense re-check")
        if not res.ok:
            raise Abort("planning", f"{what}: {res.reason}")
        self.plans.append(res)
        self.m["plan_length_rad"] += res.length
        path = densify(res.path, 0.05)
        if self.first_plan is None:
            self.first_plan = (res.path, "mirror" if mirror else "both")
        return self._both(path[:, :7], path[:, 7:]) if not mirror else self._both(path)

    def _cartesian(self, q_r, q_l, delta_r, what: str) -> np.ndarray:
        mp = self.p.motion
        delta_r = np.asarray(delta_r, float)
        cr = K.cartesian_path(self.ar, q_r, delta_r, mp.eef_step, mp.jump_threshold)
        if not cr.ok:
            raise Abort("cartesian_path", f"{what} (right arm): {cr.reason}, fraction {cr.fraction:.2f}")
        if self.mirrored:
            return self._both(cr.path)
        delta_l = delta_r.copy()
        cl = K.cartesian_path(self.al, q_l, delta_l, mp.eef_step, mp.jump_threshold)
        if not cl.ok:
            raise Abort("cartesian_path", f"{what} (left arm): {cl.reason}, fraction {cl.fraction:.2f}")
        return self._both(cr.path, cl.path)

    def _exec(self, path14, stage, cartesian, probe=None):
        t0 = time.perf_counter()
        self.ex.follow(self._traj(path14, cartesian), stage, probe=probe)
        self.m["exec_s"] += time.perf_counter() - t0
        return path14[-1, :7], path14[-1, 7:]

    # ----------------------------------------------------------------- sequence
    def targets(self, handles_right, handles_left):
        info = self.sim.tray_model
        style = K.STYLE_FOR_HANDLE[info.handle_style]
        h = np.asarray(info.handles.plus_x, float)
        g = np.asarray(info.grasp.plus_x, float)
        inward = abs(h[0]) - abs(g[0])
        T_tray, yaw = tray_pose_from_handles(handles_right, handles_left, abs(h[0]), h[2])
        self.m["perceived_yaw_deg"] = round(math.degrees(yaw), 3)
        r, l = np.asarray(handles_right, float), np.asarray(handles_left, float)
        d = (l - r)[:2] / max(1e-9, np.linalg.norm((l - r)[:2]))
        g_r = r + inward * np.array([d[0], d[1], 0.0]) + np.array([0, 0, g[2] - h[2]])
        g_l = l - inward * np.array([d[0], d[1], 0.0]) + np.array([0, 0, g[2] - h[2]])
        use_yaw = yaw if self.p.follow_tray_yaw else 0.0
        T_r, T_l = K.dual_grasp_targets(g_r, g_l, style, use_yaw)
        approach = K.yaw_rot(use_yaw) @ np.array([1.0, 0.0, 0.0])
        return T_tray, T_r, T_l, approach

    def summarise(self) -> None:
        """(Re)write the carry maxima and the simulated time at the end of the metrics."""
        mon = self.ex.mon
        carry = ("lift", "hold", "place")
        last = {"max_tilt_deg": round(mon.stage_max(carry), 4),
                "max_roll_deg": round(max([abs(v) for v, s in zip(mon.roll, mon.stage) if s in carry] or [0.0]), 4),
                "max_pitch_deg": round(max([abs(v) for v, s in zip(mon.pitch, mon.stage) if s in carry] or [0.0]), 4),
                "sim_time_s": round(self.ex.time, 3)}
        for k, v in last.items():
            self.m.pop(k, None)
            self.m[k] = v

    def pick(self, handles_right, handles_left) -> Held:
        """Everything up to holding the tray lifted; raises Abort."""
        p, seq, tol = self.p, self.p.sequence, self.p.tolerances
        T_tray, T_r, T_l, approach = self.targets(handles_right, handles_left)
        self.scene.set_tray(self.sim.tray_model.urdf, self.scene.base_to_world(T_tray))
        T_r_pre = K.offset_pose(T_r, -seq.approach_m * approach)
        T_l_pre = K.offset_pose(T_l, -seq.approach_m * approach)
        # --- IK candidates: right pre-grasp (random restarts), the mirror or the left arm's own
        # IK, and approach + lift paths that are collision-free in the planning scene
        t0 = time.perf_counter()
        q_r0, q_l0 = self.sim.robot.arm_positions("right"), self.sim.robot.arm_positions("left")
        valid, pe, re = K.mirror_valid(T_r_pre, T_l_pre, tol.mirror_pos_m, tol.mirror_rot_deg)
        self.m["mirror_err_mm"] = round(1000 * pe, 3)
        self.m["mirror_err_deg"] = round(re, 3)
        self.mirrored = p.mirror == "strict" or valid
        self.m["mirrored"] = int(self.mirrored)
        cand = self._candidate(T_r_pre, T_l_pre, approach)
        self.m["ik_s"] = round(time.perf_counter() - t0, 4)
        ik, q_l, approach_path = cand
        # --- plan to pre-grasp with the fingers as they physically are, execute
        self.scene.set_fingers(self.sim.robot.gripper_position("right"))
        path = self._plan(q_r0, q_l0, ik, q_l, "to pre-grasp")
        self.scene.set_fingers(-0.010)
        q_r, q_l = self._exec(path, "pregrasp", False)
        self.ex.grippers(False, seq.gripper_force, seq.open_s, "open")
        # --- Cartesian approach, watching for hits on the handles
        path = approach_path
        probe = PeakProbe(self.ex)
        q_r, q_l = self._exec(path, "approach", True, probe)
        self.m["approach_max_force_n"] = round(probe.max_force, 3)
        self.m["approach_tray_shift_mm"] = round(1000 * probe.max_shift, 3)
        if probe.max_force > tol.hit_force_n or probe.max_shift > tol.hit_shift_m:
            raise Abort("handle_collision", f"{probe.max_link or 'gripper'} hit the tray handle during the approach "
                        f"({probe.max_force:.1f} N, tray pushed {1000 * probe.max_shift:.1f} mm)")
        # --- close and check the grasp
        self.ex.grippers(True, seq.gripper_force, seq.close_s, "close")
        for side in ("right", "left"):
            f1, f2 = self.ex.fingers_on_tray(side)
            if not (f1 and f2):
                which = "no finger" if not (f1 or f2) else "only one finger"
                raise Abort("grasp", f"{side} handle not between the fingers when closed ({which} touching)")
        z0 = self.sim.tray_pose()[2, 3]
        # --- lift, hold, watch tilt and height
        path = self._cartesian(q_r, q_l, (0.0, 0.0, seq.lift_m), "lift")
        q_r, q_l = self._exec(path, "lift", True)
        self.ex.wait(seq.hold_s, "hold")
        z1 = self.sim.tray_pose()[2, 3]
        self.m["lift_height_m"] = round(float(z1 - z0), 5)
        lift_tilt = self.ex.mon.stage_max(("lift", "hold"))
        if z1 - z0 < seq.lift_m - tol.drop_m:
            raise Abort("dropped", f"tray rose only {1000 * (z1 - z0):.0f} mm of {1000 * seq.lift_m:.0f} mm (slipped out)")
        if lift_tilt > tol.tilt_deg:
            raise Abort("unequal_arms", f"tray tilted {lift_tilt:.1f} deg > {tol.tilt_deg:.1f} during the lift "
                        f"(mirror error {self.m['mirror_err_mm']:.0f} mm)")
        return Held(q_r, q_l, T_tray, approach, self.sim.scenario.tray.table)

    def place(self, scene, held: Held, table: str) -> None:
        """Lower the held tray onto ``table`` (the robot in front of it), release, retreat,
        arms down, final checks; raises Abort. The lowering is ``place_m`` plus the
        difference of the two tables' surface heights (from the map)."""
        seq, tol, world = self.p.sequence, self.p.tolerances, self.sim.world
        self.scene = scene
        if table not in scene.obstacles:
            scene.add_obstacle(table)
        self.ex.use_table(table)
        dz = world.surface_height(table) - world.surface_height(held.table)  # 0.0 on the same table
        q_r, q_l = held.q_right, held.q_left
        path = self._cartesian(q_r, q_l, (0.0, 0.0, -(seq.place_m - dz)), "place")
        probe = PeakProbe(self.ex)
        q_r, q_l = self._exec(path, "place", True, probe)
        self.m["place_table_force_n"] = round(probe.max_table, 3)
        if probe.max_table > tol.place_force_n:
            raise Abort("place_collision", f"gripper pressed on the table with {probe.max_table:.0f} N during the place")
        place_tilt = self.ex.mon.stage_max(("place",))
        if place_tilt > tol.tilt_deg:
            raise Abort("unequal_arms", f"tray tilted {place_tilt:.1f} deg during the place")
        self.ex.grippers(False, seq.gripper_force, seq.open_s, "release")
        # --- retreat, arms down
        path = self._cartesian(q_r, q_l, -seq.retreat_m * held.approach, "retreat")
        q_r, q_l = self._exec(path, "retreat", True)
        T_placed = held.tray_in_base.copy()
        T_placed[2, 3] += dz
        self.scene.set_tray(self.sim.tray_model.urdf, self.scene.base_to_world(T_placed))
        path = self._plan(q_r, q_l, DOWN_RIGHT, mirror_right_to_left(DOWN_RIGHT), "arms down")
        self._exec(path, "down", False)
        self._final_checks(world.surface_height(table))

    def _candidate(self, T_r_pre, T_l_pre, approach, tries: int = 6):
        """First IK candidate whose pre-grasp, approach and lift are collision-free in the
        planning scene (the tray ignored for the lift). Raises the furthest failure."""
        seq, sc = self.p.sequence, self.scene
        down_l = mirror_right_to_left(DOWN_RIGHT)
        failures = [(0, Abort("ik", "no IK solution for the right pre-grasp pose"))]  # (how far it got, why)
        seed = None
        for k in range(tries):
            res = self.ar.ik(T_r_pre, seed, self.rng, restarts=self.p.ik_restarts)
            seed = None
            if res is None or not res.ok:
                continue
            q_r = res.q
            if not sc.valid(q_r, down_l):
                failures.append((1, Abort("ik", "no collision-free IK solution for the right pre-grasp pose")))
                continue
            q_l = K.mirror_joints(q_r)
            if not self.mirrored:
                rl = self.al.ik(T_l_pre, q_l, self.rng, restarts=self.p.ik_restarts)
                if not rl.ok:
                    failures.append((2, Abort("ik", "no IK solution for the left pre-grasp pose (mirror invalid)")))
                    continue
                q_l = rl.q
            if not sc.valid(q_r, q_l):
                failures.append((3, Abort("ik", "pre-grasp configuration of the two arms in collision")))
                continue
            try:
                ap = self._cartesian(q_r, q_l, seq.approach_m * approach, "approach")
                lift = self._cartesian(ap[-1, :7], ap[-1, 7:], (0.0, 0.0, seq.lift_m), "lift")
            except Abort as f:
                failures.append((4, f))
                continue
            ok_a, _ = path_valid(sc.checker("both"), ap, 0.02)
            ok_l, _ = path_valid(sc.checker("both", ignore=("tray",)), lift, 0.02)
            if ok_a and ok_l:
                return q_r, q_l, ap
            failures.append((5, Abort("cartesian_path",
                                      f"{'approach' if not ok_a else 'lift'} path collides in the planning scene")))
        raise max(failures, key=lambda df: df[0])[1]  # the first of the candidates that got furthest

    def _final_checks(self, table_z: float) -> None:
        tol = self.p.tolerances
        T = self.sim.tray_pose()
        tilt = tilt_deg(T)
        self.m["final_tilt_deg"] = round(tilt, 4)
        self.m["final_height_err_mm"] = round(1000 * (T[2, 3] - table_z), 3)
        touching = [c for c in self.ex.tray_contacts()]
        if touching:
            raise Abort("place_collision", f"the gripper did not let go ({touching[0][0]} still touches the tray)")
        if abs(T[2, 3] - table_z) > tol.on_table_m or self.ex.tray_table_force() <= 0.0:
            raise Abort("place_collision", f"tray not resting on the table (height error {1000 * (T[2, 3] - table_z):.0f} mm)")
        if tilt > tol.level_deg:
            raise Abort("place_collision", f"tray not level on the table ({tilt:.1f} deg)")
