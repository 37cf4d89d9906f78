"""Stance from perception: the base pose from which both grasps and the whole approach ->
grasp -> lift -> hold -> place -> retreat sequence are reachable with margin.

Online search, not a cached reachability map. Why: the question depends on the perceived
handle heights (the table's height), the tray model and its handle style, the grasp
family, the sequence lengths (approach, lift, place) and the world around the table (the
base's clearance), i.e. on nearly every parameter a campaign varies; a map over all of
them would be large, keyed on many hashes and stale after any change, while the search
needs only a few dozen evaluations of ``grasps.SequenceChecker`` (the very IK/FK and
Cartesian checks the pick runs, at a coarser Cartesian step) because the candidates are
one-dimensional in practice: the base faces the perceived tray squarely (then the tray
is symmetric about the base's xz-plane and the mirror method holds) at a distance from a
grid, laterally centred first and offset only if no centred stance works; the distances
are tried nearest to the current one first and the first candidate scoring
``good_enough``, or the ``enough_feasible``-th feasible one, ends the scan (the least motion
with enough margin; a full scan costs several seconds).

Robustness: the drive ends within ``drive.residual_m`` / ``residual_deg`` of the stance,
so among the feasible candidates (best score first, at most ``robust_candidates``) the
first whose sequence also holds from the stance moved by that residual (six corners) wins
(``stance_robust`` 1); without one (also after the lateral/grasp-family round) the best
feasible stance is taken (``stance_robust`` 0; the failed corner in ``stance_fragile``).

Candidates: for every distance d in ``stance.distance_m`` (step ``distance_step_m``) and
lateral offset l (0 first), the base pose (in the current base frame) that puts the
perceived tray centre at (d, l) with the tray square to the base. A candidate is feasible
if the base (arms down) keeps ``base_clearance_m`` from every object of the map (the
planning scene holds the world the robot knows from its map) and the nominal grasp's
sequence passes ``SequenceChecker.check`` with the planning scene's robot moved there (the
other grasps of the family only if no nominal stance works). Without a ``good_enough``
candidate the best score wins (ties: the shorter motion). Deterministic for a seed: the grid is fixed and the IK
seeds draw from the given generator in a fixed order. The chosen stance's pre-grasp joints
(both arms) seed the pick's IK after the drive, so the pick continues the checked branch.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from waiter_cli.manipulation import grasps as G
from waiter_cli.skills import Failure


def compose(pose, dx: float, dy: float, dyaw: float) -> tuple[float, float, float]:
    """World pose of the base after moving by (dx, dy, dyaw) in its own frame from ``pose``."""
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    return (x + c * dx - s * dy, y + s * dx + c * dy, math.atan2(math.sin(yaw + dyaw), math.cos(yaw + dyaw)))


def relative(pose, target) -> tuple[float, float, float]:
    """``target`` (world) in the frame of ``pose`` (world): the inverse of ``compose``."""
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    ex, ey = target[0] - x, target[1] - y
    d = target[2] - yaw
    return (c * ex + s * ey, -s * ex + c * ey, math.atan2(math.sin(d), math.cos(d)))


def in_frame(points, dx: float, dy: float, dyaw: float) -> np.ndarray:
    """Points given in the current base frame, expressed in the base frame moved by (dx, dy, dyaw)."""
    c, s = math.cos(dyaw), math.sin(dyaw)
    R = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    return (np.asarray(points, float) - np.array([dx, dy, 0.0])) @ R.T


def tray_in_base(tray_model, right, left) -> tuple[float, float, float]:
    """(x, y, yaw) of the perceived tray centre in the base frame (yaw 0 = square to the base)."""
    T, yaw = G.tray_pose_from_handles(right, left, float(tray_model.handles.plus_x[2]))
    return float(T[0, 3]), float(T[1, 3]), float(yaw)


def stance_for(tray_xy_yaw, distance: float, lateral: float) -> tuple[float, float, float]:
    """Base motion (dx, dy, dyaw) that puts the tray centre at (distance, lateral), square."""
    tx, ty, tyaw = tray_xy_yaw
    c, s = math.cos(tyaw), math.sin(tyaw)
    return (tx - c * distance + s * lateral, ty - s * distance - c * lateral, tyaw)


@dataclass
class Stance:
    dx: float
    dy: float
    dyaw: float
    distance: float
    lateral: float
    score: float
    check: G.SequenceCheck
    evaluated: int
    robust: int = 0  # 1: feasible at every corner of the alignment residual
    fragile: str = ""  # not robust: what failed at a corner of the residual


def _reach_reason(tray_model, right, left, blocked: dict, failures: list, p) -> str:
    z = 0.5 * (float(right[2]) + float(left[2]))
    lo, hi = p.stance.distance_m
    where = f"{tray_model.urdf.removesuffix('.urdf')} handles at {z:.2f} m height"
    if not failures:
        names = ", ".join(sorted({n for hs in blocked.values() for n in hs})) or "?"
        return f"stance blocked: every stance {lo:.2f}-{hi:.2f} m in front of the tray puts the base against {names}"
    worst = max(failures, key=lambda c: c.depth)
    what = {0: "right pre-grasp pose", 1: "right pre-grasp pose (collision-free)", 2: "left pre-grasp pose",
            3: "pre-grasp poses of both arms", 4: "Cartesian approach/lift/place/retreat",
            5: "collision-free approach/lift/place", 6: "sequence within the joint limits"}[worst.depth]
    return (f"{what} out of reach from every stance {lo:.2f}-{hi:.2f} m in front of the tray ({where}); "
            f"furthest: {worst.reason}")


def search(scene, params, rng: np.random.Generator, tray_model, right, left,
           base_belief: tuple[float, float, float]) -> Stance | Failure:
    """The best stance (relative to the current base) for the perceived handles, or
    ``Failure("reach", <what was out of reach>)``. ``scene`` is set to ``base_belief`` and
    is left so (its tray set to the perceived pose)."""
    sp = params.stance
    tray = tray_in_base(tray_model, right, left)
    T_tray, _ = G.tray_pose_from_handles(right, left, float(tray_model.handles.plus_x[2]))
    if params.planning_scene == "table":
        scene.remove_tray()
    else:
        scene.set_tray(tray_model.urdf, scene.base_to_world(T_tray))
    checker = G.SequenceChecker(scene, params, rng, eef_step=sp.cartesian_step_m)
    lo, hi = sp.distance_m
    distances = [round(float(d), 4) for d in np.arange(lo, hi + 1e-9, sp.distance_step_m)]
    distances.sort(key=lambda d: (abs(d - math.hypot(tray[0], tray[1])), d))  # the least motion first
    lateral = [0.0] + [float(v) for v in sp.lateral_m if v != 0.0]
    nominal = params.model_copy(update={"grasps": params.grasps.model_copy(update={"search": False})})
    nominal_only = len(G.family(tray_model, params.grasps)) == 1  # the family round would repeat the nominal one
    blocked, failures, n, chosen, fragile, corner = {}, [], 0, None, [], ""
    for pr, lats in ((nominal, [0.0]), (params, lateral)):
        checker.p = pr
        feasible = []
        for lat in lats:
            for d in distances:
                if pr is params and lat == 0.0 and nominal_only:
                    continue  # the nominal round already did this
                dx, dy, dyaw = stance_for(tray, d, lat)
                world = compose(base_belief, dx, dy, dyaw)
                hits = scene.base_collisions(*world, clearance=sp.base_clearance_m)
                if hits:
                    blocked[(d, lat)] = hits
                    continue
                scene.set_base_pose(*world)
                try:
                    c, _ = G.search(checker, tray_model, in_frame(right, dx, dy, dyaw), in_frame(left, dx, dy, dyaw),
                                    sp.ik_tries)
                finally:
                    scene.set_base_pose(*base_belief)
                n += 1
                if not c.ok:
                    failures.append(c)
                    continue
                move = math.hypot(dx, dy) + 0.2 * abs(dyaw)
                feasible.append(((round(c.score, 3), -move), Stance(dx, dy, dyaw, d, lat, c.score, c, 0)))
                if c.score >= sp.good_enough or len(feasible) >= sp.enough_feasible:
                    break  # the nearest stance with (nearly) full margin, or enough to choose from
            if any(f[1].score >= sp.good_enough for f in feasible) or len(feasible) >= sp.enough_feasible:
                break
        ranked = [f[1] for f in sorted(feasible, key=lambda f: f[0], reverse=True)]
        if ranked and not sp.robust:
            chosen = ranked[0]
            break
        # the alignment ends within drive.residual_m / residual_deg of the stance: the best
        # stance whose sequence also holds at the corners of that residual wins
        for cand in ranked[:sp.robust_candidates]:
            ok, k, why = _holds_within_residual(scene, checker, tray_model, right, left, base_belief, cand, params)
            n += k
            if ok:
                chosen, cand.robust = cand, 1
                break
            corner = corner or why
        fragile += ranked
        if chosen is not None or not (ranked or any(c.depth > 0 for c in failures)):
            break  # found, or no arm pose reaches the pre-grasp from any centred stance
    checker.p = params
    if chosen is None and fragile:  # feasible, but not at every corner of the residual: the best one
        chosen = max(fragile, key=lambda c: c.score)
        chosen.fragile = corner
    if chosen is None:
        return Failure("reach", _reach_reason(tray_model, right, left, blocked, failures, params))
    chosen.evaluated = n
    return chosen


def _holds_within_residual(scene, checker, tray_model, right, left, base_belief, st: Stance, params):
    """Is the sequence feasible from the stance moved by +-residual_m along and across and
    turned by +-residual_deg? (verdict, checks run, why not)"""
    r, a = params.drive.residual_m, math.radians(params.drive.residual_deg)
    n = 0
    for ex, ey, ea in ((r, 0.0, 0.0), (-r, 0.0, 0.0), (0.0, r, 0.0), (0.0, -r, 0.0), (0.0, 0.0, a), (0.0, 0.0, -a)):
        dx, dy, dyaw = compose((st.dx, st.dy, st.dyaw), ex, ey, ea)
        scene.set_base_pose(*compose(base_belief, dx, dy, dyaw))
        try:
            c, _ = G.search(checker, tray_model, in_frame(right, dx, dy, dyaw), in_frame(left, dx, dy, dyaw),
                            params.stance.ik_tries, seed=np.concatenate([st.check.q_r, st.check.q_l]))
        finally:
            scene.set_base_pose(*base_belief)
        n += 1
        if not c.ok:
            return False, n, f"{c.reason} (stance moved {1000 * ex:+.0f}/{1000 * ey:+.0f} mm, {math.degrees(ea):+.1f} deg)"
    return True, n, ""

