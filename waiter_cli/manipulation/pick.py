"""The dual-arm pick and place sequence of the thesis, with its failure taxonomy (the
internals of ``manipulation.skills``; PyBullet only through ``sim.arm_exec`` and the
planning scene).

``PickPlace.pick``: perceived handles -> grasp search (``manipulation.grasps``: a family of
grasp orientations per handle style, IK right pre-grasp, mirror (checked or strict) or the
left arm's own IK, the whole Cartesian sequence checked, the best margin wins) -> OMPL plan both arms to pre-grasp -> open -> Cartesian approach
-> close -> grasp check -> synchronous lift -> hold. ``PickPlace.place``: the place checked
before anything moves (``_check_place``: the lowering, the release and the retreat at the
target table reachable along their Cartesian lines and clear in the planning scene) ->
synchronous lowering onto a table -> open -> retreat (the one executed checked first) ->
arms down (OMPL) -> final checks. Every failure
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
from waiter_cli.manipulation import grasps as G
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
    approach_left: np.ndarray | None = None  # the left arm's approach (None: the same as ``approach``)


class PickPlace:
    """One pick and place of one tray: the executor (its clock and monitor) and the planning
    state that ``place`` continues with after ``pick``."""

    def __init__(self, sim, scene, params: ManipulationParams, rng: np.random.Generator, log: ArmLog | None = None):
        self.sim, self.scene, self.p, self.rng = sim, scene, params, rng
        self.log = log if log is not None else ArmLog()
        self.ar, self.al = K.arm_model("right"), K.arm_model("left")
        self.ex = Executor(sim, params.record_every, self.log.monitor)
        self.ex.prepare_grippers(params.sequence.spinning_friction, params.sequence.couple_fingers)
        self.ex_table = sim.scenario.tray.table if sim.scenario.tray else ""  # the table being worked at
        self.m: dict = self.log.metrics
        self.m.update({"plan_s": 0.0, "plan_length_rad": 0.0, "ik_s": 0.0, "exec_s": 0.0, "mirrored": 1})
        self.mirrored = True
        self.plans: list[PlanResult] = []
        self.first_plan = None
        self.margin_share = 1.0  # the share of the scene margin to the tables the pick's sequence check kept

    # ------------------------------------------------------------------ helpers
    def _traj(self, path14, cartesian: bool):
        mp = self.p.motion
        ee = [np.array([self.ar.fk(q[:7])[:3, 3] for q in path14]),
              np.array([self.al.fk(q[7:])[:3, 3] for q in path14])]
        if cartesian:
            return parameterise(path14, ee, mp.cartesian_qd_share * mp.qd_max, min(mp.v_lin, mp.cartesian_speed))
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
        # free-space motions keep ``tray_padding_m`` from the perceived tray (its pose is
        # only as good as the perception, and the arms track their path with some error),
        # as much of it as the start and the goal allow
        padding = {}
        for name, want in (("tray", pp.tray_padding_m), (self.ex_table, pp.table_padding_m)):
            if want > 0 and name in self.scene.obstacles:
                room = min(self.scene.distance_to(name, q_r0, q_l0), self.scene.distance_to(name, q_r1, q_l1))
                padding[name] = max(0.0, min(want, room - self.scene.margin - 0.001))
        mode = "mirror" if mirror else "both"
        # the attempts with the padding, and if none finds a path one more without it
        tries = [self.scene.checker(mode, padding=padding or None)] * pp.attempts
        if any(v > 0 for v in padding.values()):
            tries.append(self.scene.checker(mode))
        res = None
        for k, checker in enumerate(tries):
            res = plan(start, goal, lo, hi, checker, pp.name, pp.time_limit, pp.resolution, pp.simplify)
            self.m["plan_s"] += res.plan_s + res.simplify_s
            if res.ok and path_valid(checker, res.path, pp.resolution)[0]:
                break
            if res.ok:
                res = PlanResult(False, planner=pp.name, reason="path failed the dense re-check")
        if not res.ok:
            why = res.reason
            if why.startswith(("start", "goal")):
                q0, q1 = (q_r0, q_l0) if why.startswith("start") else (q_r1, q_l1)
                why += f" ({', '.join(self.scene.collisions(q0, q1)[:2])})"
            raise Abort("planning", f"{what}: {why}")
        self.plans.append(res)
        self.m["plans_unpadded"] = self.m.get("plans_unpadded", 0) + int(k >= pp.attempts)
        self.m["plan_length_rad"] += res.length
        path = densify(res.path, 0.05)
        if self.first_plan is None:
            self.first_plan = (res.path, "mirror" if mirror else "both")
        return self._both(path[:, :7], path[:, 7:]) if not mirror else self._both(path)

    def _cartesian(self, q_r, q_l, delta_r, what: str, delta_l=None) -> np.ndarray:
        mp = self.p.motion
        delta_r = np.asarray(delta_r, float)
        cr = K.cartesian_path(self.ar, q_r, delta_r, mp.eef_step, mp.jump_threshold, saturate=mp.saturate,
                              subdivide=mp.subdivide_jumps)
        if not cr.ok:
            raise Abort("cartesian_path", f"{what} (right arm): {cr.reason}, fraction {cr.fraction:.2f}")
        if self.mirrored:
            return self._both(cr.path)
        delta_l = delta_r.copy() if delta_l is None else np.asarray(delta_l, float)
        cl = K.cartesian_path(self.al, q_l, delta_l, mp.eef_step, mp.jump_threshold, saturate=mp.saturate,
                              subdivide=mp.subdivide_jumps)
        if not cl.ok:
            raise Abort("cartesian_path", f"{what} (left arm): {cl.reason}, fraction {cl.fraction:.2f}")
        return self._both(cr.path, cl.path)

    def _exec(self, path14, stage, cartesian, probe=None):
        t0 = time.perf_counter()
        self.ex.follow(self._traj(path14, cartesian), stage, probe=probe)
        self.m["exec_s"] += time.perf_counter() - t0
        return path14[-1, :7], path14[-1, 7:]

    # ----------------------------------------------------------------- sequence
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

    def pick(self, handles_right, handles_left, q_seed=None) -> Held:
        """Everything up to holding the tray lifted; raises Abort."""
        seq, tol = self.p.sequence, self.p.tolerances
        # --- grasp search: every grasp of the handle style's family, IK candidates (right
        # pre-grasp from seeded restarts, the mirror or the left arm's own IK) whose approach,
        # lift, place and retreat are feasible and collision-free; the best margin wins
        t0 = time.perf_counter()
        T_tray0, yaw = G.tray_pose_from_handles(handles_right, handles_left, float(self.sim.tray_model.handles.plus_x[2]))
        self.m["perceived_yaw_deg"] = round(math.degrees(yaw), 3)
        if self.p.planning_scene == "table":
            self.scene.remove_tray()
        else:
            self.scene.set_tray(self.sim.tray_model.urdf, self.scene.base_to_world(T_tray0))
        q_r0, q_l0 = self.sim.robot.arm_positions("right"), self.sim.robot.arm_positions("left")
        # after the stance search (``q_seed``) the re-check at the reached stance accepts a share
        # of the joint-limit margin and of the table clearance the search demanded (hysteresis:
        # the re-perceived scene moved a little); the perceived tray keeps the full margin
        gp, share = self.p.grasps, (self.p.grasps.pick_margin_share if q_seed is not None else 1.0)
        pp = self.p.model_copy(update={"grasps": gp.model_copy(update={"min_joint_margin": gp.min_joint_margin * share})})
        relax = {n: -(1.0 - share) * self.scene.margin for n in self.scene.obstacles if n != "tray"}
        self.margin_share = share
        checker = G.SequenceChecker(self.scene, pp, self.rng, padding=relax if share < 1.0 else None,
                                    start=np.concatenate([q_r0, q_l0]))
        best, verdicts = G.search(checker, self.sim.tray_model, handles_right, handles_left, gp.ik_tries,
                                  self.p.stance.good_enough, seed=q_seed)
        tg = best.targets
        T_r_pre = K.offset_pose(tg.T_r, -seq.approach_m * tg.approach_r)
        T_l_pre = K.offset_pose(tg.T_l, -seq.approach_m * tg.approach_l)
        _, pe, re = K.mirror_valid(T_r_pre, T_l_pre, tol.mirror_pos_m, tol.mirror_rot_deg)
        self.m["mirror_err_mm"] = round(1000 * pe, 3)
        self.m["mirror_err_deg"] = round(re, 3)
        self.mirrored = best.mirrored
        self.m["mirrored"] = int(self.mirrored)
        self.m["grasp"] = tg.variant.name
        self.m["grasps_feasible"] = sum(v.ok for v in verdicts)
        self.m["grasp_score"] = round(best.score, 4) if best.ok else float("nan")
        self.m.update({f"grasp_{k}": v for k, v in best.terms.items()})
        self.m["ik_s"] = round(time.perf_counter() - t0, 4)
        if not best.ok:
            raise Abort(best.stage, best.reason)
        T_tray, approach, approach_l = tg.T_tray, tg.approach_r, tg.approach_l
        self.approach_l = approach_l
        ik, q_l, approach_path = best.q_r, best.q_l, best.approach_path
        # --- plan to pre-grasp with the fingers as they physically are, execute
        self.scene.set_fingers(self.sim.robot.gripper_position("right"))
        path = self._plan(q_r0, q_l0, ik, q_l, "to pre-grasp")
        self.scene.set_fingers(-0.010)
        q_r, q_l = self._exec(path, "pregrasp", False)
        self.ex.grippers(False, seq.gripper_force, seq.open_s, "open")
        # --- Cartesian approach, watching for hits on the handles
        path = approach_path
        if self.p.servo.enabled:  # look again: the grippers against the handles (manipulation/servo.py)
            from waiter_cli.manipulation.servo import corrected_approach, corrected_tray

            path = corrected_approach(self, q_r, q_l, path, seq.approach_m * tg.approach_r, seq.approach_m * tg.approach_l,
                                      T_tray)
            T_tray = corrected_tray(self, T_tray, handles_right, handles_left)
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
        return Held(q_r, q_l, T_tray, approach, self.sim.scenario.tray.table, approach_l)

    def place(self, scene, held: Held, table: str, surface_z: float | None = None) -> None:
        """Lower the held tray onto ``table`` (the robot in front of it), release, retreat,
        arms down, final checks; raises Abort. The lowering is ``place_m`` minus the rise
        of the target surface over the one the tray was lifted from: ``surface_z`` (the
        target's height as the caller perceived it, base frame) against the perceived tray
        bottom at the pick, or without it the two tables' heights in the map. With
        ``place_until_contact`` the lowering is a guarded move: it stops as soon as the
        table carries ``place_contact_frac`` of the tray's weight (the load the arms feel
        drop), so the tray rests on the table before it is released."""
        seq, tol, world = self.p.sequence, self.p.tolerances, self.sim.world
        self.scene = scene
        if table not in scene.obstacles:
            scene.add_obstacle(table)
        self.ex.use_table(table)
        self.ex_table = table
        if surface_z is None:
            dz = world.surface_height(table) - world.surface_height(held.table)  # 0.0 on the same table
        else:
            dz = float(surface_z) - float(held.tray_in_base[2, 3])
        q_r, q_l = held.q_right, held.q_left
        extra = seq.place_overtravel_m if seq.place_until_contact else 0.0
        path = self._cartesian(q_r, q_l, (0.0, 0.0, -(seq.place_m + extra - dz)), "place")
        T_placed = held.tray_in_base.copy()  # where the tray will stand, relative to the base (the grasp held it)
        T_placed[2, 3] += dz
        nominal_end = self._check_place(q_r, q_l, held, dz, T_placed)
        probe = PeakProbe(self.ex)
        guard = None
        if seq.place_until_contact:
            load = seq.place_contact_frac * float(self.sim.tray_model.mass) * 9.81
            guard = lambda: self.ex.tray_table_force() >= load  # noqa: E731
        t0 = time.perf_counter()
        q = self.ex.follow(self._traj(path, True), "place", probe=probe, until=guard)
        self.m["exec_s"] += time.perf_counter() - t0
        self.m["place_lowered_mm"] = round(1000 * float(self.ar.fk(q_r)[2, 3] - self.ar.fk(q[:7])[2, 3]), 2)
        q_r, q_l = q[:7], q[7:]
        self.m["place_table_force_n"] = round(probe.max_table, 3)
        if probe.max_table > tol.place_force_n:
            raise Abort("place_collision", f"gripper pressed on the table with {probe.max_table:.0f} N during the place")
        place_tilt = self.ex.mon.stage_max(("place",))
        if place_tilt > tol.tilt_deg:
            raise Abort("unequal_arms", f"tray tilted {place_tilt:.1f} deg during the place")
        # scoring only: how high above its surface the tray was let go
        self.m["release_height_mm"] = round(1000 * (self.sim.tray_pose()[2, 3] - world.surface_height(table)), 2)
        self.ex.grippers(False, seq.gripper_force, seq.open_s, "release")
        # --- retreat, arms down
        app_l = held.approach if held.approach_left is None else held.approach_left
        path = self._cartesian(q_r, q_l, -seq.retreat_m * held.approach, "retreat", -seq.retreat_m * app_l)
        # the retreat as executed, checked from where the lowering stopped (the tray where the
        # fingers let it go: the grasp's pose relative to them, as the pre-check assumed)
        T_rel = T_placed.copy()
        T_rel[2, 3] -= float(self.ar.fk(nominal_end[:7])[2, 3] - self.ar.fk(q_r)[2, 3])
        self._clear(path, T_rel, "retreat from where the lowering stopped")
        q_r, q_l = self._exec(path, "retreat", True)
        if self.p.planning_scene != "table":
            self.scene.set_tray(self.sim.tray_model.urdf, self.scene.base_to_world(T_placed))
        path = self._plan(q_r, q_l, DOWN_RIGHT, mirror_right_to_left(DOWN_RIGHT), "arms down")
        self._exec(path, "down", False)
        self._final_checks(world.surface_height(table))

    def _check_place(self, q_r, q_l, held: Held, dz: float, T_placed: np.ndarray) -> np.ndarray:
        """Before the lowering starts: the lowering to where the tray meets the table (``place_m``
        less the target's rise ``dz``; the guarded overtravel's reach is the lowering path's
        own), the release there (the fingers open) and the retreat from it, each reachable
        along its Cartesian line (else ``cartesian_path``) and clear of the tables in the
        planning scene (the pick's sequence check's margins), the release and the retreat
        not touching the tray at ``T_placed`` either (else ``place_collision``); raises Abort naming
        the segment. Returns the joints (14) at the end of that lowering."""
        seq = self.p.sequence
        app_l = held.approach if held.approach_left is None else held.approach_left
        down = self._cartesian(q_r, q_l, (0.0, 0.0, -(seq.place_m - dz)), "place (checked before lowering)")
        self._clear(down, None, "checked before lowering: the lowering", ignore=("tray",))
        back = self._cartesian(down[-1, :7], down[-1, 7:], -seq.retreat_m * held.approach,
                               "retreat (checked before lowering)", -seq.retreat_m * app_l)
        self._clear(back, T_placed, "checked before lowering: the release and retreat")
        return down[-1]

    def _clear(self, path, T_tray, what: str, ignore=()) -> None:
        """``path`` (n x 14, the fingers open) collision-free in the planning scene at the
        pick's margins to the tables, not touching the tray (if the scene holds it) at
        ``T_tray`` (base frame; None: where it is); else Abort("place_collision", ...) naming
        ``what`` and the pair."""
        sc = self.scene
        if T_tray is not None and self.p.planning_scene != "table":
            sc.set_tray(self.sim.tray_model.urdf, sc.base_to_world(T_tray))
        sc.set_fingers(-0.010)
        relax = {n: -(1.0 - self.margin_share) * sc.margin for n in sc.obstacles if n != "tray"}
        # the tray: contact only (no margin); the open fingers start around its handle, where
        # the believed tray (the pick's perception, carried) is only as good as a few mm
        relax["tray"] = -sc.margin
        ok, bad = path_valid(sc.checker("both", ignore=ignore, padding=relax), path, 0.02)
        if not ok:
            q = densify(path, 0.02)[bad]
            pairs = ", ".join(sorted(set(sc.collisions(q[:7], q[7:], ignore, relax)))[:2])
            raise Abort("place_collision", f"{what} collides in the planning scene "
                        f"{'at its start' if bad == 0 else f'{bad} steps in'} ({pairs})")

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
