"""Grasp search: a small family of grasps per handle style and the feasibility and margin
of the whole arm sequence for one of them (pure Pinocchio + the planning scene passed in).

A grasp variant turns the style's nominal right-arm orientation (``kinematics.GRASP_ROT``,
already turned with the perceived tray yaw) by a yaw about the vertical (the approach
direction), a pitch about the horizontal across the approach (tilted down) and a roll about
the approach axis; the left arm gets the mirror image (toe-in mirrored, so the mirror
method stays valid when the base is aligned with the tray). ``STYLE_LIMITS`` bounds the
offsets by what the handle allows: both handles are bars across the approach held between
two obstacles (tray1's tab between the short wall and its end lip, tray2's bar between its
posts), so the approach may not turn about the vertical (a turned approach and its retreat
run diagonally into the wall or lip: measured, a +8 deg variant dragged tray1 3 cm on the
retreat); the flat tab must be pinched level (a 6 deg pitch tilted tray1 7.5 deg in the
lift), so tray1's family turns nothing; tray2's bar may be taken tilted down a little more
(pitch) and with the gripper rolled a little. A variant may also slide the grasp point
outward along the tray's long axis (both handles alike) as far as the tray's
``grasp_slide`` allows with ``slide_clearance_m`` to spare: tray1's tab is free over 8.8
cm, and a grasp 2 cm further out keeps the inner arm's elbow off a small table when the
tray stands near one of its sides (the elbow of an arm reaching 4 cm in over the top of a
0.70 m table otherwise has to pass below the table's surface); tray2's fingers close across
its bar, which allows no slide.

``SequenceChecker.check`` decides one variant: right pre-grasp IK (the default profile: the
distinct branches of the arm's redundancy from ``grasps.ik_seeds`` seeds, each moved along
its self-motion away from the joint limits, widest margin first, until ``tries`` of them got
collision-free lines; a branch whose arms collide is also tried with the elbows swung along
the arms' self-motion, ``swivel_steps`` of ``swivel_rad`` each way, nearest first: the
centring maximises the joint margin only and may leave an elbow low over the table; the
thesis: the solution nearest the zero seed per try), the mirror or
the left arm's own IK (its other branches when the mirror image collides with a table the
right arm clears), the Cartesian approach, lift, place and retreat of both arms
(saturation-aware IK), collision checks of each in the planning scene (a failure names the
colliding pair), and a margin
``score`` = the worst of three normalised margins along the sequence (joint-limit
distance / ``joint_margin_ref``, Yoshikawa manipulability / ``manipulability_ref``,
arm-table clearance / ``clearance_ref``); 1.0 means full margin everywhere. The stance
search (``manipulation.stance``) and the pick (``manipulation.pick``) both use it, so the
stance is chosen by exactly the kinematics the pick then runs.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from waiter_cli.kinematics.phoebe import DOWN_RIGHT, mirror_pose, mirror_right_to_left
from waiter_cli.manipulation import kinematics as K
from waiter_cli.manipulation.ik_draws import skip_ik
from waiter_cli.manipulation.planner import densify, path_valid

# |yaw|, |pitch|, |roll| (deg) a style allows around its nominal grasp
STYLE_LIMITS = {"horizontal": (0.0, 0.0, 0.0), "bridge": (0.0, 6.0, 4.0), "top_down": (10.0, 0.0, 10.0)}


@dataclass(frozen=True)
class GraspVariant:
    style: str
    yaw_deg: float = 0.0
    pitch_deg: float = 0.0
    roll_deg: float = 0.0
    slide_m: float = 0.0  # the grasp point moved outward (+) along the tray's long axis, both handles

    @property
    def name(self) -> str:
        if not (self.yaw_deg or self.pitch_deg or self.roll_deg or self.slide_m):
            return f"{self.style}"
        turn = f"y{self.yaw_deg:+.0f},p{self.pitch_deg:+.0f},r{self.roll_deg:+.0f}"
        return f"{self.style}({turn}{f',s{1000 * self.slide_m:+.0f}mm' if self.slide_m else ''})"


def family(tray_model, gp) -> list[GraspVariant]:
    """The nominal grasp first, then every allowed combination of ``gp``'s offsets: the
    turns within the handle style's ``STYLE_LIMITS``, the slides along the handle within
    the tray's ``grasp_slide`` less ``gp.slide_clearance_m``."""
    style = K.STYLE_FOR_HANDLE[tray_model.handle_style]
    if not gp.search:
        return [GraspVariant(style)]
    ly, lp, lr = STYLE_LIMITS.get(style, (0.0, 0.0, 0.0))
    ls = float(tray_model.grasp_slide) - gp.slide_clearance_m
    out = [GraspVariant(style)]
    for sl, y, pt, r in itertools.product(gp.slide_m, gp.yaw_deg, gp.pitch_deg, gp.roll_deg):
        v = GraspVariant(style, float(y), float(pt), float(r), float(sl))
        if abs(y) <= ly and abs(pt) <= lp and abs(r) <= lr and (sl == 0 or abs(sl) <= ls + 1e-9) and v not in out:
            out.append(v)
    return out


@dataclass
class Targets:
    """ee goals of both arms at the grasp, their approach directions (base frame) and the
    tray pose (base frame) implied by the perceived handles."""

    T_tray: np.ndarray
    yaw: float
    T_r: np.ndarray
    T_l: np.ndarray
    approach_r: np.ndarray
    approach_l: np.ndarray
    variant: GraspVariant


def tray_pose_from_handles(right, left, handle_z: float) -> tuple[np.ndarray, float]:
    """Tray frame (base coordinates) implied by the two handle reference points: centre
    between them, z from their height, yaw from their direction (aligned tray: yaw 0 means
    the tray's long axis along base y)."""
    right, left = np.asarray(right, float), np.asarray(left, float)
    d = left - right
    yaw = math.atan2(-d[0], d[1])
    c = 0.5 * (left + right)
    T = np.eye(4)
    T[:3, :3] = K.yaw_rot(yaw) @ np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    T[:3, 3] = (c[0], c[1], c[2] - handle_z)
    return T, yaw


def targets(tray_model, handles_right, handles_left, variant: GraspVariant, follow_yaw: bool = True) -> Targets:
    """Grasp targets for ``variant`` from the perceived handle points (base frame)."""
    h = np.asarray(tray_model.handles.plus_x, float)
    g = np.asarray(tray_model.grasp.plus_x, float)
    inward = abs(h[0]) - abs(g[0]) - variant.slide_m
    T_tray, yaw = tray_pose_from_handles(handles_right, handles_left, h[2])
    r, l = np.asarray(handles_right, float), np.asarray(handles_left, float)
    d = (l - r)[:2] / max(1e-9, np.linalg.norm((l - r)[:2]))
    g_r = r + inward * np.array([d[0], d[1], 0.0]) + np.array([0, 0, g[2] - h[2]])
    g_l = l - inward * np.array([d[0], d[1], 0.0]) + np.array([0, 0, g[2] - h[2]])
    use = yaw if follow_yaw else 0.0
    st = variant.style
    dy, dp, dr = (math.radians(a) for a in (variant.yaw_deg, variant.pitch_deg, variant.roll_deg))
    R_var = lambda y: K.yaw_rot(y) @ K._rot("y", dp) @ K.GRASP_ROT[st] @ K.yaw_rot(dr)  # noqa: E731
    T_r = K.pose(R_var(use + dy), g_r + K.yaw_rot(use) @ K.GRASP_OFFSET[st])
    refl = np.array([1.0, -1.0, 1.0])
    T_l = mirror_pose(K.pose(R_var(-use + dy), refl * g_l + K.yaw_rot(-use) @ K.GRASP_OFFSET[st]))
    return Targets(T_tray, yaw, T_r, T_l, T_r[:3, 2].copy(), T_l[:3, 2].copy(), variant)


@dataclass
class SequenceCheck:
    """One grasp's verdict: feasible or how far it got (``depth``) and why; the pre-grasp
    joints, the approach path (n x 14) and the margins when feasible."""

    ok: bool
    depth: int = 0
    stage: str = "ik"
    reason: str = ""
    score: float = -math.inf
    q_r: np.ndarray | None = None
    q_l: np.ndarray | None = None
    approach_path: np.ndarray | None = None
    mirrored: bool = True
    terms: dict = field(default_factory=dict)
    targets: Targets | None = None


def _pair(path_r, path_l):
    n = max(len(path_r), len(path_l))
    pad = lambda a: np.vstack([a, np.repeat(a[-1:], n - len(a), axis=0)])  # noqa: E731
    return np.hstack([pad(np.asarray(path_r)), pad(np.asarray(path_l))])


class SequenceChecker:
    """``check(tg, mirrored)``: the sequence of one grasp at the scene's current base pose."""

    def __init__(self, scene, params, rng: np.random.Generator, eef_step: float | None = None,
                 padding: dict | None = None, start: np.ndarray | None = None):
        self.scene, self.p, self.rng = scene, params, rng
        self.ar, self.al = K.arm_model("right"), K.arm_model("left")
        self.eef_step = eef_step or params.motion.eef_step
        self.padding = padding  # per obstacle, on top of the scene's margin (negative: less)
        self.start = start  # the arms' joints (14) the motion to the pre-grasp starts from (None: arms down)

    def _line(self, q_r, q_l, d_r, d_l, mirrored, what):
        mp = self.p.motion
        cr = K.cartesian_path(self.ar, q_r, d_r, self.eef_step, mp.jump_threshold, saturate=mp.saturate,
                              subdivide=mp.subdivide_jumps)
        if not cr.ok:
            return None, f"{what} (right arm): {cr.reason}, fraction {cr.fraction:.2f}"
        if mirrored:
            return _pair(cr.path, K.mirrored_path(cr.path)), ""
        cl = K.cartesian_path(self.al, q_l, d_l, self.eef_step, mp.jump_threshold, saturate=mp.saturate,
                              subdivide=mp.subdivide_jumps)
        if not cl.ok:
            return None, f"{what} (left arm): {cl.reason}, fraction {cl.fraction:.2f}"
        return _pair(cr.path, cl.path), ""

    def check(self, tg: Targets, mirrored: bool, tries: int, seed=None) -> SequenceCheck:
        seq, sc, gp = self.p.sequence, self.scene, self.p.grasps
        T_r_pre = K.offset_pose(tg.T_r, -seq.approach_m * tg.approach_r)
        T_l_pre = K.offset_pose(tg.T_l, -seq.approach_m * tg.approach_l)
        down_l = mirror_right_to_left(DOWN_RIGHT)
        best = SequenceCheck(False, 0, "ik", "no IK solution for the right pre-grasp pose", targets=tg, mirrored=mirrored)
        margin = gp.ik_select == "margin"
        if seed is not None:  # first the solution continuing ``seed`` (the stance search's: 7 right or 14 joints)
            seed = np.asarray(seed, dtype=float)
            res = self.ar.ik(T_r_pre, seed[:7], None, restarts=0, saturate=margin)
            if res.ok:
                best = max(best, self._one(tg, res.q, T_l_pre, down_l, mirrored, seq, sc, gp,
                                           seed[7:] if len(seed) == 14 else None),
                           key=lambda c: (c.ok, c.depth, c.score))
                if best.ok:
                    tries -= 1
        if margin:  # several branches of the redundancy, widest margin first;
            used, feasible = 0, [best] if best.ok else []  # ``tries`` counts those with collision-free lines
            for q in self.ar.ik_solutions(T_r_pre, self.rng, gp.ik_seeds):
                if used >= tries:
                    break
                out = self._one(tg, q, T_l_pre, down_l, mirrored, seq, sc, gp)
                if not out.ok and out.depth in (1, 3, 5) and gp.swivel_steps:  # an arm in collision: swing the elbows
                    for qs in self.ar.swivel(q, T_r_pre, gp.swivel_rad, gp.swivel_steps):
                        alt = self._one(tg, qs, T_l_pre, down_l, mirrored, seq, sc, gp)
                        if (alt.ok, alt.depth, alt.score) > (out.ok, out.depth, out.score):
                            out = alt
                        if alt.ok:
                            break
                used += out.depth >= 6
                feasible += [out] if out.ok else []
                if (out.ok, out.depth, out.score) > (best.ok, best.depth, best.score):
                    best = out
            if len(feasible) > 1:  # the least arm motion among those with enough of the best margin
                start = self.start if self.start is not None else np.concatenate([DOWN_RIGHT, down_l])
                good = [c for c in feasible if c.score >= gp.least_motion_share * best.score]
                best = min(good, key=lambda c: float(np.linalg.norm(np.concatenate([c.q_r, c.q_l]) - start)))
            return best
        for _ in range(tries):
            res = self.ar.ik(T_r_pre, None, self.rng, restarts=self.p.ik_restarts)
            if res is None or not res.ok:
                break  # none of the seed + restarts converged: more draws rarely do
            out = self._one(tg, res.q, T_l_pre, down_l, mirrored, seq, sc, gp)
            if (out.ok, out.depth, out.score) > (best.ok, best.depth, best.score):
                best = out
        return best

    def _one(self, tg, q_r, T_l_pre, down_l, mirrored, seq, sc, gp, q_l_seed=None) -> SequenceCheck:
        fail = lambda d, st, why: SequenceCheck(False, d, st, why, targets=tg, mirrored=mirrored)  # noqa: E731
        pad = self.padding
        if not sc.valid(q_r, down_l, padding=pad):
            return fail(1, "ik", "no collision-free IK solution for the right pre-grasp pose")
        margin = gp.ik_select == "margin"
        seeded = None  # the left arm continuing the given seed (the stance search's left solution)
        if q_l_seed is not None and self.p.mirror != "strict":
            rs = self.al.ik(T_l_pre, q_l_seed, None, restarts=0, saturate=margin)
            seeded = rs.q if rs.ok else None
        q_l = K.mirror_joints(q_r)
        if not mirrored and seeded is not None:  # taken as it is: the restart IK's answer was unused
            skip_ik(self.al, T_l_pre, self.rng, restarts=self.p.ik_restarts)  # its seeds drawn all the same
            q_l = seeded
        elif not mirrored:
            rl = self.al.ik(T_l_pre, q_l, self.rng, restarts=self.p.ik_restarts)
            if not rl.ok:
                return fail(2, "ik", "no IK solution for the left pre-grasp pose (mirror invalid)")
            q_l = self.al.center(rl.q, T_l_pre) if margin else rl.q
        hits = sc.collisions(q_r, q_l, padding=pad)
        if hits and margin and self.p.mirror != "strict":
            # the left arm collides (the world is not symmetric about the base: a table
            # off to one side): the seeded solution, then its other IK branches, widest margin first
            for cand in ([seeded] if seeded is not None else []) + self.al.ik_solutions(T_l_pre, self.rng, gp.ik_seeds):
                if sc.valid(q_r, cand, padding=pad):
                    q_l, hits, mirrored = cand, [], False
                    break
        if hits:
            return fail(3, "ik", f"pre-grasp configuration of the two arms in collision ({', '.join(sorted(set(hits))[:3])})")
        up, down = np.array([0.0, 0.0, seq.lift_m]), np.array([0.0, 0.0, -seq.place_m])
        lines, paths = [("approach", seq.approach_m * tg.approach_r, seq.approach_m * tg.approach_l),
                        ("lift", up, up), ("place", down, down),
                        ("retreat", -seq.retreat_m * tg.approach_r, -seq.retreat_m * tg.approach_l)], []
        a, b = q_r, q_l
        for what, d_r, d_l in lines:
            path, why = self._line(a, b, d_r, d_l, mirrored, what)
            if path is None:
                return fail(4, "cartesian_path", why)
            deeper_m = (seq.place_overtravel_m if seq.place_until_contact else 0.0) + seq.place_below_m
            if what == "place" and deeper_m > 0:
                # the guarded lowering is planned place_overtravel_m deeper (it stops at the
                # table), onto a table place_below_m lower than this one: that end must be
                # reachable too; the retreat is checked from this table's height
                ext = np.array([0.0, 0.0, -deeper_m])
                deeper, why = self._line(path[-1, :7], path[-1, 7:], ext, ext, mirrored, "place (overtravel)")
                if deeper is None:
                    return fail(4, "cartesian_path", why)
                jm = min(self.ar.margin(deeper[:, :7]), self.al.margin(deeper[:, 7:]))
                if jm < gp.min_joint_margin:
                    return fail(6, "cartesian_path", f"{_tightest(self, [deeper], ['place overtravel'])} within "
                                f"{math.degrees(max(jm, 0)):.1f} deg of its limit")
            paths.append(path)
            a, b = path[-1, :7], path[-1, 7:]
        ok_a, bad = path_valid(sc.checker("both", padding=pad), paths[0], 0.02)
        ok_l, ignore = ok_a, ()
        if ok_a:
            ignore = ("tray",)
            ok_l, bad = path_valid(sc.checker("both", ignore=ignore, padding=pad), np.vstack(paths[1:]), 0.03)
        if not (ok_a and ok_l):
            q = densify(np.vstack(paths[1:]) if ok_a else paths[0], 0.03 if ok_a else 0.02)[bad]
            pairs = ", ".join(sorted(set(sc.collisions(q[:7], q[7:], ignore, pad)))[:2])
            return fail(5, "cartesian_path", f"{'approach' if not ok_a else 'lift, place or retreat'} path collides "
                        f"in the planning scene{f' ({pairs})' if pairs else ''}")
        allq = np.vstack(paths)
        jm = min(self.ar.margin(allq[:, :7]), self.al.margin(allq[:, 7:]))
        if jm < gp.min_joint_margin:
            return fail(6, "cartesian_path", f"{_tightest(self, paths, ('approach', 'lift', 'place', 'retreat'))} within "
                        f"{math.degrees(max(jm, 0)):.1f} deg of its limit")
        keys = [paths[0][0], paths[0][-1], paths[1][-1], paths[2][-1]]
        w = min(min(K.manipulability(self.ar, q[:7]), K.manipulability(self.al, q[7:])) for q in keys)
        clr = min(sc.clearance(q[:7], q[7:], ("tray",), gp.clearance_ref * 2) for q in keys)
        terms = {"joint_margin_rad": round(jm, 4), "manipulability": round(w, 5), "clearance_m": round(clr, 4)}
        score = min(jm / gp.joint_margin_ref, w / gp.manipulability_ref, clr / gp.clearance_ref)
        return SequenceCheck(True, 7, "", "", float(score), q_r, q_l, paths[0], mirrored, terms, tg)


def _tightest(ck: SequenceChecker, paths, names) -> str:
    """'<joint> (<segment>)': the joint closest to its limit along the sequence and where."""
    best = (math.inf, "", "")
    for what, path in zip(names, paths):
        for arm, q, lo, hi in (("right", path[:, :7], ck.ar.lower, ck.ar.upper), ("left", path[:, 7:], ck.al.lower, ck.al.upper)):
            m = np.minimum(q - lo, hi - q)
            j = int(np.argmin(np.min(m, axis=0)))
            if float(np.min(m)) < best[0]:
                best = (float(np.min(m)), f"{arm} arm joint {j + 1}", what)
    return f"{best[1]} ({best[2]})"


def search(checker: SequenceChecker, tray_model, handles_right, handles_left, tries: int,
           good_enough: float = math.inf, seed=None) -> tuple[SequenceCheck, list[SequenceCheck]]:
    """Every grasp of the handle style's family at the scene's base pose: (the feasible one
    with the best score, or the one that got furthest; all verdicts)."""
    p = checker.p
    verdicts = []
    for v in family(tray_model, p.grasps):
        tg = targets(tray_model, handles_right, handles_left, v, p.follow_tray_yaw)
        T_r_pre = K.offset_pose(tg.T_r, -p.sequence.approach_m * tg.approach_r)
        T_l_pre = K.offset_pose(tg.T_l, -p.sequence.approach_m * tg.approach_l)
        valid, _, _ = K.mirror_valid(T_r_pre, T_l_pre, p.tolerances.mirror_pos_m, p.tolerances.mirror_rot_deg)
        verdicts.append(checker.check(tg, p.mirror == "strict" or valid, tries, seed))
        if verdicts[-1].ok and verdicts[-1].score >= good_enough:
            break
    best = max(verdicts, key=lambda c: (c.ok, c.depth, c.score))
    return best, verdicts
