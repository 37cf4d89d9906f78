"""A memo for ``ArmModel._solve`` (damped least-squares IK from one seed).

``_solve`` is a pure function of the arm, the goal pose, the seed and its settings (Pinocchio's
kinematics are deterministic), so a call repeated with the same arguments, bit for bit, gets the
same answer from the memo without iterating: the stance search and the pick check the same
grasp sequences from the same seeds, and a Cartesian line re-solves the poses it solved before.
Rows are unchanged by construction (the same floats are returned; ``q`` as a copy).
``memo_stats()``: hits and calls of this process (for benchmarks).
"""

from __future__ import annotations

import functools

import numpy as np

MAX_ENTRIES = 20000  # per arm model (~200 bytes each); the memo starts again when full
_STATS = {"hits": 0, "calls": 0}


def memoised(solve):
    @functools.wraps(solve)
    def wrapper(arm, T_goal, q0, iters, damping, pos_tol, rot_tol, rot_weight, saturate: bool = False):
        q0 = np.asarray(q0, dtype=float)
        key = (T_goal.homogeneous.tobytes(), q0.tobytes(), iters, damping, pos_tol, rot_tol, rot_weight, saturate)
        memo = arm.__dict__.setdefault("_ik_memo", {})
        _STATS["calls"] += 1
        hit = memo.get(key)
        if hit is not None:
            _STATS["hits"] += 1
            return (hit[0].copy(), *hit[1:])
        out = solve(arm, T_goal, q0, iters, damping, pos_tol, rot_tol, rot_weight, saturate)
        if len(memo) >= MAX_ENTRIES:
            memo.clear()
        memo[key] = (np.array(out[0], dtype=float), *out[1:])
        return out
    return wrapper


def memo_stats() -> dict:
    return dict(_STATS)
