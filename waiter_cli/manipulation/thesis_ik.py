"""MoveIt's goal sampler as the thesis used it (thesis_method.md, "Motion planning"): a pose
goal becomes a joint goal by IK from random seeds (KDL, ``kinematics.yaml``: attempts 40,
timeout 0.5 s), solutions in collision rejected, retried until it gives up. So the chosen
arm configuration is random from trial to trial ("IK solvers produce random solution",
thesis section 4.2.2.2), here drawn from the trial's own ``ik`` stream.

The timeout is counted in tries (``attempts``), not wall-clock seconds, so a trial's seed
gives the same row on any machine.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class GoalSample:
    ok: bool
    q: np.ndarray | None
    tries: int          # IK seeds drawn
    rejected: int       # converged solutions rejected as in collision
    reason: str = ""


def sample_goal(arm, T_goal, rng: np.random.Generator, valid, attempts: int = 40) -> GoalSample:
    """Joints of ``arm`` reaching ``T_goal`` (base frame): for up to ``attempts`` seeds drawn
    uniformly within the joint limits, one IK solve each (the clipped damped least squares of
    ``ArmModel.ik``, like KDL's joint-limited Newton-Raphson); the first converged solution
    with ``valid(q)`` (collision-free in the planning scene) is the goal."""
    rejected = 0
    for k in range(1, attempts + 1):
        seed = rng.uniform(arm.lower, arm.upper)
        res = arm.ik(T_goal, seed, None, restarts=0)
        if not res.ok:
            continue
        if valid(res.q):
            return GoalSample(True, np.asarray(res.q, float), k, rejected)
        rejected += 1
    why = f"no collision-free IK in {attempts} random seeds ({rejected} solutions in collision)"
    return GoalSample(False, None, attempts, rejected, why)


def euler_sxyz(r: float, p: float, y: float) -> np.ndarray:
    """The rotation of ROS tf's ``quaternion_from_euler(r, p, y)`` (static axes x, y, z)."""
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def cartesian_kdl(arm, q_start, delta, eef_step: float, rng: np.random.Generator, attempts: int = 40):
    """MoveIt's ``compute_cartesian_path(eef_step, jump_threshold=0.0)`` with the KDL plugin: a
    straight ee line by IK at every ``eef_step``, each seeded with the previous solution; where
    that fails KDL re-seeds at random until its timeout (here ``attempts`` random seeds), and with
    a jump threshold of 0 any solution is taken, a change of branch included. Stops (fraction < 1)
    at the first step no seed solves. Returns a ``kinematics.CartesianResult`` and the largest
    joint jump between two steps (rad)."""
    from waiter_cli.manipulation.kinematics import CartesianResult, offset_pose

    q = np.asarray(q_start, dtype=float)
    T0 = arm.fk(q)
    delta = np.asarray(delta, dtype=float)
    n = max(1, int(np.ceil(np.linalg.norm(delta) / eef_step)))
    path, jump = [q.copy()], 0.0
    for i in range(1, n + 1):
        T = offset_pose(T0, delta * i / n)
        res = arm.ik(T, q, None, restarts=0, iters=60, rot_tol=3e-3)
        k = 0
        while not res.ok and k < attempts:
            res = arm.ik(T, rng.uniform(arm.lower, arm.upper), None, restarts=0, iters=60, rot_tol=3e-3)
            k += 1
        if not res.ok:
            return CartesianResult(False, np.array(path), (i - 1) / n, f"no IK at {100 * i / n:.0f}% of the line"), jump
        jump = max(jump, float(np.max(np.abs(res.q - q))))
        q = np.asarray(res.q, float)
        path.append(q.copy())
    return CartesianResult(True, np.array(path), 1.0), jump
