"""The thesis's pick and place, step by step as its published code ran it (``method: thesis``;
docs: /work/shared/reference/thesis_method.md, ``ManipulaitonServers.py`` / ``demo.py``).

1. both arms to ``both_home`` (all joints 0) by a joint-space plan;
2. the right arm's pose goal at the FIXED point ``thesis.pregrasp_point`` with the code's
   orientation: a random-seeded, collision-rejecting IK goal (``thesis_ik``), the right
   joints mirrored to the left (every other joint negated) and one joint-space RRTConnect
   plan of both arms there;
3. grippers open; the Cartesian approach forward in x, right arm first, then the left, each
   planned from the measured joints after the previous motion ran (eef step 0.01, no jump
   check; whatever part of the line the IK reached is executed, its fraction recorded);
   depth: the perceived right handle x - 0.515 within ``depth_range``, else the fixed depths
   (Table 9: waiter.cpp's hard-coded handles);
4. grippers close (the thesis's grip force), no grasp check;
5. lift: the right arm's Cartesian end point +0.075 m, mirrored, one joint-space plan of both;
6. place: the same with -0.060 m, grippers open, each arm backs off in x by its own Cartesian
   path, right then left, then both to ``both_down``.

Nothing is checked before it moves; what the simulation then observes decides the outcome
(contacts on the tray during the approach, the tray's rise and tilt, where it ends), with the
same stages as ``pick.PickPlace`` so ``campaigns.failure_kinds`` reads both alike.
"""

from __future__ import annotations

import time

import numpy as np

from waiter_cli.kinematics.phoebe import DOWN_RIGHT, mirror_right_to_left
from waiter_cli.manipulation import kinematics as K
from waiter_cli.manipulation.pick import Abort, Held, PickPlace
from waiter_cli.manipulation.thesis_ik import cartesian_kdl, euler_sxyz, sample_goal
from waiter_cli.sim.arm_exec import PeakProbe

HOME = np.zeros(7)
ARM_BODY_M = 0.15  # beyond an arm's reach (shoulder to end effector): its fingers, link radii, the octomap cell
START_BOUNDS_RAD = 0.05  # MoveIt's default start_state_max_bounds_error (FixStartStateBounds)


class ThesisPickPlace(PickPlace):
    """``PickPlace`` with the thesis's sequence (its executor, planner and metrics)."""

    # ----------------------------------------------------------------- helpers
    def _now(self):
        """The measured joints, as MoveIt's start state: a joint up to ``START_BOUNDS_RAD`` beyond its
        limit (a position controller's overshoot) is put back on it (MoveIt's FixStartStateBounds
        adapter, start_state_max_bounds_error 0.05 rad); further out it stays (the plan fails)."""
        out = []
        for side, arm in (("right", self.ar), ("left", self.al)):
            q = np.asarray(self.sim.robot.arm_positions(side), float)
            near = (q > arm.upper - 1e-9) & (q < arm.upper + START_BOUNDS_RAD) | \
                   (q < arm.lower + 1e-9) & (q > arm.lower - START_BOUNDS_RAD)
            out.append(np.where(near, np.clip(q, arm.lower, arm.upper), q))
        return out[0], out[1]

    def _see(self) -> None:
        """One update of the planning scene's octomap (``thesis.octomap``; thesis_method.md "Planning
        scene", sim/octomap.py): the depth camera's cloud as it is now, self-filtered at the measured
        joints. Skipped when nothing moved since the last update of this scene."""
        tp = self.p.thesis
        octo = getattr(self, "_octo", None)
        if not tp.octomap or (octo is not None and octo.scene is self.scene and not getattr(self, "_moved", True)):
            return
        from waiter_cli.kinematics.phoebe import shared_kinematics
        from waiter_cli.sim.camera import DepthCamera, camera_pose_world, to_frame
        from waiter_cli.sim.octomap import Octomap, cells, off_tables

        t0 = time.perf_counter()
        if octo is None or octo.scene is not self.scene:
            octo = self._octo = Octomap(self.scene, tp.octomap_resolution, tp.octomap_padding)
        T_cam = shared_kinematics().camera_pose(*self.sim.robot.ptu_angles())
        frame = DepthCamera(self.sim.client, self.sim.scenario.sensors.camera).capture(camera_pose_world(self.sim), self.rng)
        q_r, q_l = self._now()
        pts = to_frame(frame.points, T_cam)
        tables = [n for n in self.scene.obstacles if n in self.sim.world.tables()]  # held as boxes already
        pts = off_tables(pts, self.sim.world, tables, self.scene.T_world_base, tp.octomap_resolution / 2)
        c = cells(pts, tp.octomap_resolution, tp.octomap_range, T_cam[:3, 3])
        # only cells an arm can touch (its reach from the shoulder plus ARM_BODY_M of links and fingers):
        # leaving out the rest changes no collision check, and keeps each check cheap
        reach = max(self.ar.reach, self.al.reach) + ARM_BODY_M
        c = c[np.minimum(np.linalg.norm(c - self.ar.shoulder, axis=1), np.linalg.norm(c - self.al.shoulder, axis=1))
              <= reach]
        n = octo.update(c, q_r, q_l)
        self._moved = False
        self.m["octomap_cells_max"] = max(int(self.m.get("octomap_cells_max", 0)), n)
        self.m["octomap_s"] = round(float(self.m.get("octomap_s", 0.0)) + time.perf_counter() - t0, 4)

    def _run(self, path14, stage, cartesian, probe=None):
        self._moved = True
        t0 = time.perf_counter()
        self.ex.follow(self._traj(path14, cartesian), stage, settle_s=self.p.thesis.settle_s, probe=probe)
        self.m["exec_s"] += time.perf_counter() - t0

    def _joint_move(self, q_r1, q_l1, what: str, stage: str) -> None:
        """A joint-space plan of both arms from the measured joints to (q_r1, q_l1), executed."""
        self._see()
        q_r0, q_l0 = self._now()
        path = self._plan(q_r0, q_l0, np.asarray(q_r1, float), np.asarray(q_l1, float), what)
        self._run(path, stage, False)

    def _line(self, side: str, delta, what: str):
        """One arm's Cartesian line from its measured joints (the other arm still), as far as
        the IK reaches (no jump check, KDL's random re-seeding); returns the (n, 14) path and the fraction."""
        mp = self.p.motion  # eef_step 0.01; no jump check (thesis_ik.cartesian_kdl)
        arm = self.ar if side == "right" else self.al
        q_r, q_l = self._now()
        q0 = q_r if side == "right" else q_l
        cr, jump = cartesian_kdl(arm, q0, np.asarray(delta, float), mp.eef_step, self.rng, self.p.thesis.ik_attempts)
        self.m[f"cart_fraction_{what}_{side[0]}"] = round(float(cr.fraction), 3)
        self.m[f"cart_jump_{what}_{side[0]}"] = round(jump, 3)
        other = q_l if side == "right" else q_r
        fixed = np.repeat(np.asarray(other, float)[None], len(cr.path), axis=0)
        path = np.hstack([cr.path, fixed]) if side == "right" else np.hstack([fixed, cr.path])
        return path, cr

    def _mirrored_end(self, dz: float, what: str):
        """The right arm's Cartesian end point ``dz`` up, mirrored: (q_r, q_l) goal joints; the
        line's IK fraction recorded (MoveIt returned a partial path: its last point is used)."""
        path, cr = self._line("right", (0.0, 0.0, dz), what)
        if len(cr.path) < 2:
            raise Abort("cartesian_path", f"{what} (right arm): {cr.reason or 'no point'}, fraction {cr.fraction:.2f}")
        q_r = cr.path[-1]
        return q_r, mirror_right_to_left(q_r)

    # -------------------------------------------------------------------- pick
    def pick(self, handles_right, handles_left, q_seed=None) -> Held:
        tp = self.p.thesis
        try:
            return self._pick(handles_right, handles_left)
        except Abort as a:
            if not tp.pick_reports_success:
                raise
            # the integration tree's Pick answered success: record what went wrong, go on
            self.m["pick_silent_stage"] = a.stage
            self.m["pick_silent_reason"] = a.reason
            q_r, q_l = self._now()
            return Held(q_r, q_l, self._T_tray, np.array([1.0, 0.0, 0.0]), self.sim.scenario.tray.table)

    def _pick(self, handles_right, handles_left) -> Held:
        tp, seq, tol = self.p.thesis, self.p.sequence, self.p.tolerances
        self.scene.remove_tray()  # the thesis's planning scene: the table only (and the octomap)
        if tp.scene_margin_m is not None:
            self.scene.margin = tp.scene_margin_m
        self.mirrored = True
        from waiter_cli.manipulation.grasps import tray_pose_from_handles

        self._T_tray, _ = tray_pose_from_handles(handles_right, handles_left,
                                                 float(self.sim.tray_model.handles.plus_x[2]))
        # 1. both_home
        self._joint_move(HOME, HOME, "both_home", "home")
        # 2. the fixed pre-grasp: random-seeded IK goal, mirrored, one plan of both arms
        self._see()  # the octomap as the goal sampler finds it
        t0 = time.perf_counter()
        T_pre = K.pose(euler_sxyz(*tp.grasp_euler), np.asarray(tp.pregrasp_point, float))
        check = self.scene.checker("mirror")  # the right goal with the mirrored left (the dual-arm goal)
        goal = sample_goal(self.ar, T_pre, self.rng, check, tp.ik_attempts)
        self.m["ik_s"] = round(time.perf_counter() - t0, 4)
        self.m["ik_tries"] = goal.tries
        self.m["ik_rejected"] = goal.rejected
        if not goal.ok:
            raise Abort("ik", f"right pre-grasp: {goal.reason}")
        self.m["pregrasp_q"] = " ".join(f"{v:.3f}" for v in goal.q)
        self._joint_move(goal.q, mirror_right_to_left(goal.q), "to pre-grasp", "pregrasp")
        # 3. open, approach right then left (depth from the right handle or the fixed depths)
        self.ex.grippers(False, seq.gripper_force, seq.open_s, "open")
        right = np.asarray(tp.hardcoded_right if tp.handles == "hardcoded" else handles_right, float)
        if tp.control_exact_perception:  # the negative control only: the true handle, not the estimate
            right = np.asarray(self.sim.handles_in_base()["right"], float)
        tx = float(right[0] - tp.pregrasp_point[0])
        lo, hi = tp.depth_range
        if lo <= tx <= hi:
            d_r, d_l = tx, tx + tp.left_extra[0]
        else:
            d_r, d_l = tp.depth_fixed_right, tp.depth_fixed_left
        self.m["approach_depth_r_mm"] = round(1000 * d_r, 2)
        probe = PeakProbe(self.ex)
        path, _ = self._line("right", (d_r, 0.0, 0.0), "approach")
        self._run(path, "approach", True, probe)
        path, _ = self._line("left", (d_l, 0.0, tp.left_extra[1]), "approach")
        self._run(path, "approach", True, probe)
        self.m["approach_max_force_n"] = round(probe.max_force, 3)
        self.m["approach_tray_shift_mm"] = round(1000 * probe.max_shift, 3)
        self.m["approach_hit_link"] = probe.max_link or ""
        # 4. close (no grasp check in the thesis's code)
        self.ex.grippers(True, seq.gripper_force, seq.close_s, "close")
        for side in ("right", "left"):  # observed, not checked (the thesis's code lifts regardless)
            self.m[f"grasp_fingers_{side[0]}"] = int(sum(self.ex.fingers_on_tray(side)))
        z0 = self.sim.tray_pose()[2, 3]
        # 5. lift: the right arm's end point mirrored, a joint-space plan of both
        q_r, q_l = self._mirrored_end(seq.lift_m, "lift")
        self._joint_move(q_r, q_l, "lift", "lift")
        self.ex.wait(seq.hold_s, "hold")
        z1 = self.sim.tray_pose()[2, 3]
        self.m["lift_height_m"] = round(float(z1 - z0), 5)
        lift_tilt = self.ex.mon.stage_max(("lift", "hold"))
        hit = probe.max_force > tol.hit_force_n or probe.max_shift > tol.hit_shift_m
        if z1 - z0 < seq.lift_m - tol.drop_m:
            stage = "handle_collision" if hit else "dropped"
            raise Abort(stage, f"tray rose only {1000 * (z1 - z0):.0f} mm of {1000 * seq.lift_m:.0f} mm"
                        + (f" ({probe.max_link or 'gripper'} hit the tray during the approach, {probe.max_force:.1f} N)"
                           if hit else ""))
        if lift_tilt > tol.tilt_deg:
            raise Abort("unequal_arms", f"tray tilted {lift_tilt:.1f} deg > {tol.tilt_deg:.1f} during the lift")
        q_r, q_l = self._now()
        return Held(q_r, q_l, self._T_tray, np.array([1.0, 0.0, 0.0]), self.sim.scenario.tray.table)

    # ------------------------------------------------------------------- place
    def place(self, scene, held: Held, table: str, surface_z: float | None = None) -> None:
        """The thesis's place_tray: the right end point -0.060 m mirrored and a joint plan of
        both, open, each arm back in x (right, then left), both_down; then the final checks."""
        tp, seq, tol, world = self.p.thesis, self.p.sequence, self.p.tolerances, self.sim.world
        self.scene = scene
        if tp.scene_margin_m is not None:
            scene.margin = tp.scene_margin_m
        if table not in scene.obstacles:
            scene.add_obstacle(table)
        self.ex.use_table(table)
        self.ex_table = table
        probe = PeakProbe(self.ex)
        q_r, q_l = self._mirrored_end(-seq.place_m, "place")
        self._see()
        q_r0, q_l0 = self._now()
        path = self._plan(q_r0, q_l0, q_r, q_l, "place")
        self._run(path, "place", False, probe)
        self.m["place_table_force_n"] = round(probe.max_table, 3)
        self.m["release_height_mm"] = round(1000 * (self.sim.tray_pose()[2, 3] - world.surface_height(table)), 2)
        if probe.max_table > tol.place_force_n:
            raise Abort("place_collision", f"gripper pressed on the table with {probe.max_table:.0f} N during the place")
        self.ex.grippers(False, seq.gripper_force, seq.open_s, "release")
        for side in ("right", "left"):
            path, _ = self._line(side, (-tp.retreat_m, 0.0, 0.0), "retreat")
            self._run(path, "retreat", True)
        self._joint_move(DOWN_RIGHT, mirror_right_to_left(DOWN_RIGHT), "both_down", "down")
        self._final_checks(world.surface_height(table))
