"""The manipulation skills: ``align`` (stance from the perceived handles, drive there, re-look),
``pick`` (up to holding the tray lifted) and ``place`` (set it down on a table, arms down),
each returning its result or ``waiter_cli.skills.Failure``.

    log = ArmLog()
    scene.set_base_pose(*belief)
    aligned = align(sim, scene, params, rng, est.right, est.left, belief, look, log)
    scene.set_base_pose(*aligned.base_belief)
    held = pick(sim, scene, params, rng, aligned.right, aligned.left, log)
    done = place(sim, scene, held) if not failed(held) else held

``place`` does not assume it runs right after ``pick``: the robot may have driven with the
tray held (then set the planning scene to the base pose it believes, ``scene.set_base_pose``)
and it may put the tray on another table (``table``). ``log`` keeps the metrics and the
tray's tilt samples of both skills, also when one fails (a campaign row needs them).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from waiter_cli.manipulation.params import ManipulationParams
from waiter_cli.manipulation.pick import Abort, ArmLog, Held, PickPlace
from waiter_cli.skills import Failure


@dataclass
class Aligned:
    """The robot standing at its stance: the re-perceived handles and what it believes."""

    right: np.ndarray          # re-perceived handle points after aligning (base frame)
    left: np.ndarray
    base_belief: tuple[float, float, float]  # (x, y, yaw) the robot believes (start belief + odometry)
    log: ArmLog                # stance_dx_mm, stance_dy_mm, stance_dyaw_deg, align_s, align_residual_* ...
    q_seed: np.ndarray | None = None  # the stance search's pre-grasp solution, right then left (seeds the pick's IK)


def _residual(tray_model, right, left, distance: float, lateral: float) -> tuple[float, float, float]:
    from waiter_cli.manipulation.stance import tray_in_base

    tx, ty, tyaw = tray_in_base(tray_model, right, left)
    return tx - distance, ty - lateral, tyaw


def align(sim, scene, params: ManipulationParams, rng: np.random.Generator, handles_right, handles_left,
          base_belief: tuple[float, float, float],
          look: Callable[[np.ndarray | None], tuple[np.ndarray, np.ndarray] | Failure],
          log: ArmLog | None = None) -> Aligned | Failure:
    """Search the stance from the perceived handles (``manipulation.stance``; no stance ->
    ``Failure("reach", ...)`` before any motion), drive there slowly on the wheels
    (turn-drive-turn on odometry, the swept base poses collision-checked in ``scene``,
    which is set to ``base_belief``), re-look with ``look(aim)`` (``aim``: where the tray centre
    should now be, base frame, for the PTU; None with ``drive.relook_aim`` off), and correct once more
    (``drive.corrections``) if the re-looked stance error exceeds ``drive.residual_m`` /
    ``residual_deg``. A failed drive or re-look is ``Failure("align", ...)``. With
    ``params.align`` false nothing moves and the handles are returned as given."""
    from waiter_cli.manipulation import stance as S
    from waiter_cli.sim.base_motion import BaseDriver, sample_poses, turn_drive_turn
    from waiter_cli.sim.odometry import WheelOdometry
    from waiter_cli.sim.robot import WHEEL_RADIUS, WHEEL_SEPARATION

    log = log if log is not None else ArmLog()
    m, dp = log.metrics, params.drive
    right, left = np.asarray(handles_right, float), np.asarray(handles_left, float)
    m.update({"stance_dx_mm": 0.0, "stance_dy_mm": 0.0, "stance_dyaw_deg": 0.0, "align_s": 0.0,
              "align_drives": 0})
    if not params.align:
        return Aligned(right, left, tuple(base_belief), log)
    st = S.search(scene, params, rng, sim.tray_model, right, left, base_belief)
    if isinstance(st, Failure):
        return st
    m.update({"stance_dx_mm": round(1000 * st.dx, 2), "stance_dy_mm": round(1000 * st.dy, 2),
              "stance_dyaw_deg": round(math.degrees(st.dyaw), 3), "stance_distance_m": st.distance,
              "stance_lateral_m": st.lateral, "stance_score": round(st.score, 4), "stance_grasp": st.check.targets.variant.name,
              "stance_candidates": st.evaluated, "stance_robust": st.robust,
              "stance_fragile": st.fragile})
    noise = sim.scenario.sensors.odometry
    if hasattr(WheelOdometry, "from_noise"):
        odom = WheelOdometry.from_noise(noise, rng, start=base_belief, wheel_angles=sim.robot.wheel_angles())
    else:
        odom = WheelOdometry(WHEEL_RADIUS, WHEEL_SEPARATION, noise.slip_sigma, rng, start=base_belief,
                             wheel_angles=sim.robot.wheel_angles())
    driver = BaseDriver(sim, odom, dp)
    goal = S.compose(base_belief, st.dx, st.dy, st.dyaw)
    res = (st.dx, st.dy, st.dyaw)
    for k in range(1 + dp.corrections):
        if math.hypot(res[0], res[1]) < dp.min_move_m and abs(math.degrees(res[2])) < dp.min_turn_deg:
            break
        segs, hits = None, []
        for back in dp.backoff_m:  # the first collision-free motion: turns at the goal, or further back
            cand = turn_drive_turn(odom.pose, goal, dp.min_move_m, back)
            hits = sorted({h for pose in sample_poses(odom.pose, cand, dp.path_step_m)
                           for h in scene.base_collisions(*pose, clearance=min(params.stance.base_clearance_m, 0.01))})
            if not hits:
                segs = cand
                break
        if segs is None:
            return Failure("align", f"every motion to the stance would bring the base against {', '.join(hits)}")
        before = odom.pose
        why = driver.run(segs)
        m["align_drives"] = k + 1
        m["align_s"] = round(driver.time, 3)
        if why:
            return Failure("align", why)
        z = 0.5 * float(right[2] + left[2])  # the handles' height: the tray stays where it was
        centre = np.array([st.distance, st.lateral, z])  # where the tray centre should now be
        aim = centre if dp.relook_aim else None
        seen = look(aim)
        if isinstance(seen, Failure):
            return Failure("align", f"re-look after driving: {seen.reason}")
        # the last estimate carried over by odometry predicts this one; a handle that disagrees
        # by more than relook_agree_m gets one more look, and each handle is the one of the three
        # that agrees best with the other two (one bad fit among them is outvoted)
        moved = S.relative(before, odom.pose)
        pred = [S.in_frame(v[None, :], *moved)[0] for v in (right, left)]
        seen = [np.asarray(v, float) for v in seen]
        off = [float(np.linalg.norm(a - b)) for a, b in zip(seen, pred)]
        if max(off) > dp.relook_agree_m:
            m["relook_extra"] = m.get("relook_extra", 0) + 1
            # from another viewpoint (the same one tends to repeat a bad fit): aimed towards the doubtful handle
            doubt = pred[int(np.argmax(off))]
            again = look(centre + dp.relook_shift_m * np.array([0.0, np.sign(doubt[1] - centre[1]), 0.0]))
            if not isinstance(again, Failure):
                seen = [_most_agreeing([a, b, np.asarray(c, float)]) for a, b, c in zip(pred, seen, again)]
        right, left = seen
        res = _residual(sim.tray_model, right, left, st.distance, st.lateral)
        m.update({"align_residual_x_mm": round(1000 * res[0], 2), "align_residual_y_mm": round(1000 * res[1], 2),
                  "align_residual_yaw_deg": round(math.degrees(res[2]), 3)})
        if math.hypot(res[0], res[1]) <= dp.residual_m and abs(math.degrees(res[2])) <= dp.residual_deg:
            break
        # the correction: the same stance relative to the re-perceived tray
        dx, dy, dyaw = S.stance_for(S.tray_in_base(sim.tray_model, right, left), st.distance, st.lateral)
        res = (dx, dy, dyaw)
        goal = S.compose(odom.pose, dx, dy, dyaw)
    return Aligned(right, left, odom.pose, log, np.concatenate([st.check.q_r, st.check.q_l]))


def _most_agreeing(points: list[np.ndarray]) -> np.ndarray:
    """The one of the points with the smallest summed distance to the others."""
    return min(points, key=lambda a: sum(float(np.linalg.norm(a - b)) for b in points))


@dataclass
class Picked:
    """The tray held lifted in both grippers."""

    held: Held      # the arms' joints, the perceived tray pose, the approach, the table it came from
    log: ArmLog
    run: PickPlace  # the executor and planning state place continues with


@dataclass
class Placed:
    """The tray resting level on ``table``, released, the arms down."""

    table: str
    log: ArmLog


def pick(sim, scene, params: ManipulationParams, rng: np.random.Generator, handles_right, handles_left,
         log: ArmLog | None = None, q_seed=None) -> Picked | Failure:
    """Grasp the tray at the perceived handle points (base_footprint) and lift it: grasp
    targets, IK candidates (first the one continuing ``q_seed``, e.g. ``Aligned.q_seed``),
    plan to pre-grasp, approach, close, grasp check, lift, hold."""
    cls = PickPlace
    if params.method == "thesis":  # the thesis's sequence step by step (thesis_method.md)
        from waiter_cli.manipulation.thesis_method import ThesisPickPlace as cls
    run = cls(sim, scene, params, rng, log)
    try:
        held = run.pick(handles_right, handles_left, q_seed)
    except Abort as a:
        return Failure(a.stage, a.reason)
    finally:
        run.summarise()
    return Picked(held, run.log, run)


def place(sim, scene, picked: Picked, table: str | None = None, surface_z: float | None = None) -> Placed | Failure:
    """Lower the held tray onto ``table`` (default: the table it came from) until it rests
    there, release, retreat, arms down, and check that it rests level on the table.
    ``surface_z``: the table's surface height as the caller perceived it (base frame, m);
    default: the map's height."""
    run = picked.run
    if run.sim is not sim:
        raise ValueError("place: the tray was picked in another simulation")
    table = table or picked.held.table
    try:
        run.place(scene, picked.held, table, surface_z)
    except Abort as a:
        return Failure(a.stage, a.reason)
    finally:
        run.summarise()
    return Placed(table, run.log)


__all__ = ["Aligned", "ArmLog", "Picked", "Placed", "align", "pick", "place"]
