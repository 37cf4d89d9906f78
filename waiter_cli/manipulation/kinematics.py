"""Arm kinematics for the pick (pure Pinocchio + numpy, no PyBullet).

* ``ArmModel``: one 7-DOF arm of Phoebe as a reduced Pinocchio model (every other joint
  locked at 0), FK of ``{side}_arm_ee_link`` in base_footprint, damped least-squares IK
  with joint limits and seeded restarts.
* Grasp orientations: ``GRASP_ROT['horizontal']`` is the thesis's right-arm grasp
  (quaternion xyzw (-0.00028, 0.70711, -0.00028, 0.70711): approach +x, fingers closing
  vertically); ``GRASP_ROT['bridge']`` takes tray2's bar along its length, fingers across it.
* ``mirror_joints`` / ``mirror_valid``: the thesis mirror method and its validity check;
  ``cartesian_path``: a straight ee line by interpolated IK (MoveIt's eef_step / jump_threshold).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from waiter_cli.kinematics.phoebe import ARM_JOINTS, mirror_pose, mirror_right_to_left, urdf_path

SIDES = ("right", "left")
IK_STALL = 0.98  # _solve stops when 25 iterations cut the error by less than 2 %


def quat_xyzw_to_matrix(q) -> np.ndarray:
    x, y, z, w = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _orthonormal(R) -> np.ndarray:
    u, _, vt = np.linalg.svd(R)
    return u @ vt


def _rot(axis: str, a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return {"y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


_THESIS = _orthonormal(quat_xyzw_to_matrix((-0.00028, 0.70711, -0.00028, 0.70711)))
GRASP_ROT: dict[str, np.ndarray] = {
    # thesis: approach +x, fingers closing vertically on a flat tab
    "horizontal": _THESIS,
    # tray2 bridge bar (runs along base x): approach +x along the bar, the gripper turned
    # -90 deg about its approach axis (fingers closing along base y, across the bar) and
    # pitched 15 deg down so the wrist passes above the short wall under the bar
    "bridge": _rot("y", np.radians(15.0)) @ _THESIS @ _rot("z", -np.pi / 2),
    "top_down": np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]),
}
# ee target relative to the catalogue grasp point, per style (base frame at yaw 0,
# x along the approach): the bridge grasp holds the near end of the bar, 4 cm before its
# centre, at its height (the fingers then pinch the bar and the top of its near post, a 2-D
# contact patch that resists the tray's torque about the closing axis, and
# the wrist clears the wall; from a scan of the approach in the planning scene).
GRASP_OFFSET: dict[str, np.ndarray] = {
    "horizontal": np.zeros(3), "bridge": np.array([-0.040, 0.0, 0.0]), "top_down": np.zeros(3)}
STYLE_FOR_HANDLE = {"tab": "horizontal", "bridge": "bridge"}
# Approach direction (base frame, right arm) of each grasp style: the ee z axis.
APPROACH = {k: R[:, 2].copy() for k, R in GRASP_ROT.items()}


def pose(R, t) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = t
    return T


def yaw_rot(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def pose_error(T, T_goal) -> tuple[float, float]:
    """(position error m, rotation error rad) between two 4x4 poses."""
    dp = float(np.linalg.norm(T[:3, 3] - T_goal[:3, 3]))
    dR = T[:3, :3].T @ T_goal[:3, :3]
    return dp, float(np.linalg.norm(pin.log3(_orthonormal(dR))))


@dataclass
class IKResult:
    ok: bool
    q: np.ndarray
    pos_err: float
    rot_err: float
    iterations: int
    restarts: int


class ArmModel:
    """Reduced 7-DOF Pinocchio model of one arm (base = base_footprint)."""

    def __init__(self, side: str):
        if side not in SIDES:
            raise ValueError(f"side must be right or left, got {side!r}")
        self.side = side
        full = pin.buildModelFromUrdf(str(urdf_path()))
        keep = set(ARM_JOINTS[side])
        lock = [j for j in range(1, full.njoints) if full.names[j] not in keep]
        self.model = pin.buildReducedModel(full, lock, pin.neutral(full))
        self.data = self.model.createData()
        order = [self.model.names[j] for j in range(1, self.model.njoints)]
        if order != ARM_JOINTS[side]:
            raise RuntimeError(f"unexpected joint order {order}")
        self.fid = self.model.getFrameId(f"{side}_arm_ee_link")
        self.lower = np.array(self.model.lowerPositionLimit)
        self.upper = np.array(self.model.upperPositionLimit)
        self.frame_ids = {self.model.frames[i].name: i for i in range(len(self.model.frames))}
        # the arm's reach bound: no configuration puts the ee farther from the first joint
        # than the sum of the link lengths between the joints and on to the ee (triangle
        # inequality), so a goal beyond it is out of reach without any iteration
        pin.framesForwardKinematics(self.model, self.data, pin.neutral(self.model))
        self.shoulder = np.array(self.data.oMi[1].translation)
        lengths = [np.linalg.norm(self.model.jointPlacements[j].translation) for j in range(2, self.model.njoints)]
        self.reach = float(sum(lengths) + np.linalg.norm(self.model.frames[self.fid].placement.translation))

    @staticmethod
    def _se3(T) -> pin.SE3:
        T = np.asarray(T, dtype=float)
        return pin.SE3(T[:3, :3].copy(), T[:3, 3].copy())

    def _beyond_reach(self, goal: pin.SE3) -> float:
        """How far (m) ``goal`` lies beyond the arm's reach bound (<= 0: within it)."""
        return float(np.linalg.norm(goal.translation - self.shoulder)) - self.reach

    def fk(self, q) -> np.ndarray:
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        return np.array(self.data.oMf[self.fid].homogeneous)

    def frame_fk(self, name: str, q) -> np.ndarray:
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        return np.array(self.data.oMf[self.frame_ids[name]].homogeneous)

    def _saturated(self, q, dq, Jw, ew, damping):
        """The DLS step with every joint that would cross its limit held at the limit and the
        task re-solved with the remaining joints (redundancy resolution by saturation)."""
        free = np.ones(7, bool)
        fixed = np.zeros(7)
        for _ in range(7):
            qn = q + np.where(free, dq, fixed)
            over = free & ((qn < self.lower) | (qn > self.upper))
            if not over.any() or free.sum() - over.sum() < 1:
                break
            fixed[over] = np.clip(qn[over], self.lower[over], self.upper[over]) - q[over]
            free &= ~over
            Jf = Jw[:, free]
            r = ew - Jw[:, ~free] @ fixed[~free]
            dq = np.zeros(7)
            dq[free] = Jf.T @ np.linalg.solve(Jf @ Jf.T + damping ** 2 * np.eye(6), r)
        return np.where(free, dq, fixed)

    def _solve(self, T_goal: pin.SE3, q0, iters, damping, pos_tol, rot_tol, rot_weight, saturate: bool = False):
        """DLS iterations from ``q0`` (joints clipped to their limits; ``saturate``: see ``_saturated``)."""
        q = np.clip(np.asarray(q0, dtype=float), self.lower, self.upper)
        W = np.diag([1.0, 1.0, 1.0, rot_weight, rot_weight, rot_weight])
        last = np.inf
        for it in range(iters):
            pin.framesForwardKinematics(self.model, self.data, q)
            cur = self.data.oMf[self.fid]
            err = np.concatenate([T_goal.translation - cur.translation,
                                  cur.rotation @ pin.log3(cur.rotation.T @ T_goal.rotation)])
            pe, re = np.linalg.norm(err[:3]), np.linalg.norm(err[3:])
            if pe < pos_tol and re < rot_tol:
                return q, pe, re, it
            cost = pe + 0.1 * re
            if it % 25 == 0:  # stuck in a local minimum (at a limit or a singularity): stop early
                if it > 0 and cost > IK_STALL * last:
                    return q, pe, re, it
                last = cost
            pin.computeJointJacobians(self.model, self.data, q)
            J = pin.getFrameJacobian(self.model, self.data, self.fid, pin.LOCAL_WORLD_ALIGNED)
            Jw, ew = W @ J, W @ err
            A = Jw @ Jw.T + damping ** 2 * np.eye(6)
            dq = Jw.T @ np.linalg.solve(A, ew)
            if saturate and not np.all((q + dq >= self.lower) & (q + dq <= self.upper)):
                dq = self._saturated(q, dq, Jw, ew, damping)  # a joint at its limit stops there, the others take over
            n = np.linalg.norm(dq)
            if n > 0.3:
                dq *= 0.3 / n
            q = np.clip(q + dq, self.lower, self.upper)
        return q, pe, re, iters

    def ik(self, T_goal, q_seed=None, rng: np.random.Generator | None = None, restarts: int = 8,
           iters: int = 150, damping: float = 0.02, pos_tol: float = 5e-4, rot_tol: float = 5e-3,
           rot_weight: float = 0.3, margin: float = 0.05, saturate: bool = False) -> IKResult:
        """Damped least-squares IK: the seed first, then ``restarts`` random seeds (from
        ``rng``) inside the limits shrunk by ``margin``; among the solutions the one closest
        to the seed wins."""
        goal = self._se3(T_goal)
        seeds = [np.zeros(7) if q_seed is None else np.asarray(q_seed, dtype=float)]
        gap = self._beyond_reach(goal)
        if gap > pos_tol:  # beyond the arm's reach bound: no seed can converge
            return IKResult(False, np.clip(seeds[0], self.lower, self.upper), gap, float("inf"), 0, 0)
        if rng is not None:
            lo, hi = self.lower + margin, self.upper - margin
            seeds += [rng.uniform(lo, hi) for _ in range(restarts)]
        best, best_res = None, None
        for k, s in enumerate(seeds):
            q, pe, re, it = self._solve(goal, s, iters, damping, pos_tol, rot_tol, rot_weight, saturate)
            ok = pe < pos_tol and re < rot_tol
            res = IKResult(ok, q, float(pe), float(re), it, k)
            if ok:
                d = float(np.linalg.norm(q - seeds[0]))
                if best is None or d < best:
                    best, best_res = d, res
                if k == 0:
                    break
            elif best_res is None or (not best_res.ok and pe + 0.05 * re < best_res.pos_err + 0.05 * best_res.rot_err):
                best_res = res
        return best_res

    def margin(self, q) -> float:
        """Smallest distance (rad) of any joint of ``q`` from its limits."""
        q = np.asarray(q, dtype=float)
        return float(np.min(np.minimum(q - self.lower, self.upper - q)))

    def center(self, q, T_goal, iters: int = 15, gain: float = 0.1) -> np.ndarray:
        """``q`` moved along the arm's self-motion (the null space of the ee pose: the
        seventh joint's redundancy) away from its joint limits, the ee kept at ``T_goal``:
        gradient steps on sum(((q - mid) / half_range)^4) projected into the Jacobian's
        null space, each followed by a few IK iterations back onto the pose. Returns ``q``
        unchanged if the pose is lost."""
        goal = self._se3(T_goal)
        mid, half = 0.5 * (self.lower + self.upper), 0.5 * (self.upper - self.lower)
        q0 = q = np.asarray(q, dtype=float).copy()
        for _ in range(iters):
            pin.computeJointJacobians(self.model, self.data, q)
            pin.framesForwardKinematics(self.model, self.data, q)
            J = pin.getFrameJacobian(self.model, self.data, self.fid, pin.LOCAL_WORLD_ALIGNED)
            N = np.eye(7) - np.linalg.pinv(J) @ J
            x = (q - mid) / half
            q = np.clip(q - gain * N @ (4.0 * x ** 3 / half), self.lower, self.upper)
            q, pe, re, _ = self._solve(goal, q, 30, 0.02, 5e-4, 5e-3, 0.3, saturate=True)
        return q if (pe < 5e-4 and re < 5e-3 and self.margin(q) >= self.margin(q0)) else q0

    def swivel(self, q, T_goal, step: float = 0.2, steps: int = 2, margin: float = 0.05) -> list[np.ndarray]:
        """``q`` swung along its self-motion (the ee kept at ``T_goal``) by +-``step`` rad, up to ``steps``
        times each way, nearest first; a step losing the pose or within ``margin`` of a limit ends that side."""
        goal = self._se3(T_goal)
        out: list[tuple[int, np.ndarray]] = []
        for sign in (1.0, -1.0):
            cur = np.asarray(q, dtype=float).copy()
            for k in range(steps):
                pin.computeJointJacobians(self.model, self.data, cur)
                pin.framesForwardKinematics(self.model, self.data, cur)
                J = pin.getFrameJacobian(self.model, self.data, self.fid, pin.LOCAL_WORLD_ALIGNED)
                n = np.linalg.svd(J)[2][-1]
                n = n if n[3] >= 0 else -n  # one sign along the branch (the elbow joint's share)
                nxt, pe, re, _ = self._solve(goal, cur + sign * step * n, 30, 0.02, 5e-4, 5e-3, 0.3, saturate=True)
                if not (pe < 5e-4 and re < 5e-3) or self.margin(nxt) < margin:
                    break
                out.append((k, nxt))
                cur = nxt
        return [q for _, q in sorted(out, key=lambda t: t[0])]

    def ik_solutions(self, T_goal, rng: np.random.Generator, seeds: int = 16, distinct: float = 0.25,
                     center_iters: int = 15, margin: float = 0.05, most: int = 6) -> list[np.ndarray]:
        """The distinct IK solutions (joint distance > ``distinct`` rad) reached from the zero
        seed and up to ``seeds`` random ones (stopping at ``most`` solutions), each centred by
        ``center``, widest joint-limit margin first. Unlike ``ik`` (the solution closest to the
        seed: one branch of the arm's redundancy, often the one at a limit), this lets the
        caller try several branches."""
        goal = self._se3(T_goal)
        if self._beyond_reach(goal) > 5e-4:
            return []
        lo, hi = self.lower + margin, self.upper - margin
        starts = [np.zeros(7)] + [rng.uniform(lo, hi) for _ in range(seeds)]
        found: list[np.ndarray] = []
        for s in starts:
            q, pe, re, _ = self._solve(goal, s, 150, 0.02, 5e-4, 5e-3, 0.3, saturate=True)
            if pe < 5e-4 and re < 5e-3 and all(np.max(np.abs(q - f)) > distinct for f in found):
                found.append(q)
                if len(found) >= most:
                    break
        out = [self.center(q, T_goal, center_iters) for q in found]
        return sorted(out, key=self.margin, reverse=True)


def manipulability(arm: ArmModel, q) -> float:
    """Yoshikawa's index of the ee's translation, sqrt(det(J J^T)) (m^3; 0 at a singularity)."""
    q = np.asarray(q, dtype=float)
    pin.computeJointJacobians(arm.model, arm.data, q)
    pin.framesForwardKinematics(arm.model, arm.data, q)
    J = pin.getFrameJacobian(arm.model, arm.data, arm.fid, pin.LOCAL_WORLD_ALIGNED)[:3]
    return float(np.sqrt(max(0.0, np.linalg.det(J @ J.T))))


def arm_model(side: str, _cache: dict = {}) -> ArmModel:  # noqa: B006 -- one per process and robot model (phoebe.use_model)
    key = (side, str(urdf_path()))
    return _cache[key] if key in _cache else _cache.setdefault(key, ArmModel(side))


# ---------------------------------------------------------------- grasp targets
def grasp_pose(point, style: str, yaw: float = 0.0) -> np.ndarray:
    """Right-arm ee pose at ``point`` (base frame) with the style's fixed orientation,
    turned by ``yaw`` about base z (to follow a tray that is not square to the base)."""
    return pose(yaw_rot(yaw) @ GRASP_ROT[style], point)


def dual_grasp_targets(p_right, p_left, style: str, yaw: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """ee goal poses of both arms for grasp points ``p_right``/``p_left`` (base frame): the
    style's orientation and offset turned by the tray's ``yaw``; the left goal is the mirror
    image of a right-arm goal at the reflected point (so both approach along the same
    real direction, Rz(yaw) x)."""
    off = yaw_rot(yaw) @ GRASP_OFFSET[style]
    T_r = grasp_pose(np.asarray(p_right, float) + off, style, yaw)
    refl = np.array([1.0, -1.0, 1.0])
    off_l = yaw_rot(-yaw) @ GRASP_OFFSET[style]
    T_l = mirror_pose(grasp_pose(refl * np.asarray(p_left, float) + off_l, style, -yaw))
    return T_r, T_l


def offset_pose(T, d) -> np.ndarray:
    """``T`` translated by the base-frame vector ``d``."""
    out = np.array(T, dtype=float)
    out[:3, 3] = out[:3, 3] + np.asarray(d, dtype=float)
    return out


# ----------------------------------------------------------------------- mirror
def mirror_joints(q_right) -> np.ndarray:
    """The thesis mirror method: left q = [-r1, r2, -r3, r4, -r5, r6, -r7]."""
    return mirror_right_to_left(q_right)


def mirror_valid(T_right_goal, T_left_goal, pos_tol: float = 0.004, rot_tol_deg: float = 2.0):
    """Is the mirror method valid here? It reaches ``mirror_pose(T_right_goal)``, so it is
    valid when the left arm's real goal is that pose within the tolerances, i.e. the tray's
    handles are symmetric about the base's xz-plane (base aligned with the tray).
    Returns (valid, position error m, rotation error deg)."""
    pe, re = pose_error(mirror_pose(T_right_goal), T_left_goal)
    return (pe <= pos_tol and np.degrees(re) <= rot_tol_deg), pe, float(np.degrees(re))


# -------------------------------------------------------------------- Cartesian
@dataclass
class CartesianResult:
    ok: bool
    path: np.ndarray          # (n, 7) joint waypoints, the start included
    fraction: float           # achieved fraction of the line (MoveIt's return value)
    reason: str = ""


def cartesian_path(arm: ArmModel, q_start, delta, eef_step: float = 0.005,
                   jump_threshold: float = 0.15, pos_tol: float = 5e-4, saturate: bool = False,
                   subdivide: bool = False) -> CartesianResult:
    """Straight line of the ee from FK(q_start) by ``delta`` (base frame, orientation kept):
    IK at every ``eef_step``, each seeded with the previous solution; stops (fraction < 1)
    if a step fails IK or any joint jumps more than ``jump_threshold`` rad. ``saturate``: a
    joint reaching its limit stops there and the others take up its share (plain clipped
    DLS, like seeded KDL in MoveIt, stalls at the limit and the line fails part-way).
    ``subdivide``: a step that jumps is retried in sub-steps, and passes if none of them
    jumps (a joint moving fast near a singularity or a limit, not a change of branch)."""
    q = np.asarray(q_start, dtype=float)
    T0 = arm.fk(q)
    delta = np.asarray(delta, dtype=float)
    n = max(1, int(np.ceil(np.linalg.norm(delta) / eef_step)))
    path = [q.copy()]
    for i in range(1, n + 1):
        T = offset_pose(T0, delta * i / n)
        res = arm.ik(T, q, None, iters=60, pos_tol=pos_tol, rot_tol=3e-3, saturate=saturate)
        if not res.ok:
            return CartesianResult(False, np.array(path), (i - 1) / n, f"no IK at {100 * i / n:.0f}% of the line")
        jump = float(np.max(np.abs(res.q - q)))
        if jump > jump_threshold:  # a fast joint (near a singularity or a limit) or a flip to another branch:
            sub = _substeps(arm, q, T0, delta, i, n, jump_threshold, pos_tol, saturate) if subdivide else None
            if sub is None:
                return CartesianResult(False, np.array(path), (i - 1) / n,
                                       f"joint jump {jump:.2f} rad > {jump_threshold} at {100 * i / n:.0f}% of the line")
            path += sub
            q = sub[-1]
            continue
        q = res.q
        path.append(q.copy())
    return CartesianResult(True, np.array(path), 1.0)


def _substeps(arm, q, T0, delta, i: int, n: int, jump_threshold: float, pos_tol: float, saturate: bool,
              k: int = 4) -> list[np.ndarray] | None:
    """Step ``i`` of the line in ``k`` sub-steps; None if one still jumps (a change of branch)."""
    out = []
    for j in range(1, k + 1):
        T = offset_pose(T0, delta * (i - 1 + j / k) / n)
        res = arm.ik(T, q, None, iters=60, pos_tol=pos_tol, rot_tol=3e-3, saturate=saturate)
        if not res.ok or float(np.max(np.abs(res.q - q))) > jump_threshold:
            return None
        q = res.q
        out.append(q.copy())
    return out


def mirrored_path(path_right) -> np.ndarray:
    return np.array([mirror_joints(q) for q in path_right])
