"""Joint-space motion planning with OMPL 2.x (pure: the validity check is a callable).

``plan(start, goal, lower, upper, is_valid, planner=..., time_limit=..., seed=...)`` plans
a collision-free joint path with RRTConnect (default), PRM*, RRT* or BIT*, simplifies it,
and returns a ``PlanResult`` (waypoints, planning and simplification time, path length);
``path_valid(is_valid, path, max_step)`` re-checks a path densely.

OMPL's motion check and the dense re-check agree: OMPL's own discrete motion validator
checks a segment at an L2 step of ``resolution / maximum extent`` x the extent (=
``resolution`` rad over all joints), the re-check at ``densify``'s points (no joint moving
more than ``resolution`` between two); the two sets of points differ, so a path OMPL
accepted could touch an obstacle at a re-check point (a shortcut of the simplifier grazing
a link). ``plan`` therefore gives OMPL a motion validator (``ReCheckValidator``) that checks
both sets: a path OMPL returns passes ``path_valid(is_valid, path, resolution)``, and where
the re-check would not have failed OMPL decides exactly as its own validator did.

OMPL's global RNG can only be seeded before any OMPL RNG exists in the process:
``seed_ompl(seed)`` must be the first OMPL call of a process (the manipulation kind runs
every trial in a fresh process, ``fresh_process = True``). For the asymptotically optimal
planners (PRM*, RRT*, BIT*) planning stops at the first exact solution when
``stop_at_first`` is True, otherwise they use the whole time budget.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass, field

import numpy as np

PLANNERS = ("RRTConnect", "PRMstar", "RRTstar", "BITstar")
_SEEDED: list[int] = []


def seed_ompl(seed: int) -> bool:
    """Seed OMPL's global RNG; True if it took effect (first call in this process)."""
    from ompl import util as ou

    if _SEEDED:
        return _SEEDED[0] == int(seed)
    if hasattr(ou, "setLogLevel") and hasattr(ou, "LogLevel"):
        ou.setLogLevel(ou.LogLevel.LOG_ERROR)
    ou.RNG.setSeed(int(seed))
    _SEEDED.append(int(seed))
    return True


@dataclass
class PlanResult:
    ok: bool
    path: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    planner: str = ""
    plan_s: float = 0.0
    simplify_s: float = 0.0
    length: float = 0.0          # joint-space length (rad) of the simplified path
    reason: str = ""
    segment_fraction: float = 0.0  # OMPL's state validity checking resolution (fraction of the extent)
    max_extent: float = 0.0        # the state space's maximum extent (rad, L2)
    check_step: float = 0.0        # the largest per-joint step between checked points OMPL's motions had


def _validator_class():
    """The ``ReCheckValidator`` class (built here: OMPL is imported inside functions)."""
    from ompl import base as ob

    class ReCheckValidator(ob.MotionValidator):
        """OMPL's motion check: the points OMPL's discrete validator checks (L2 step
        ``segment length``, ``validSegmentCount`` of the space) and the dense re-check's
        (``densify(.., max_step)``), the end state first."""

        def __init__(self, si, is_valid, n: int, max_step: float):
            super().__init__(si)
            self.space, self.is_valid, self.n, self.max_step = si.getStateSpace(), is_valid, n, max_step
            self.check_step = 0.0

        def checkMotion(self, s1, s2) -> bool:
            a = np.array([s1[i] for i in range(self.n)])
            b = np.array([s2[i] for i in range(self.n)])
            if not self.is_valid(b):
                return False
            d = b - a
            nd = int(self.space.validSegmentCount(s1, s2))
            k = motion_steps(a, b, self.max_step)
            self.check_step = max(self.check_step, float(np.max(np.abs(d))) / k)
            # OMPL's own points (a + (b - a) t, t = j / nd), then densify's (j / k), the end excluded
            for fr in (_fractions(nd), _fractions(k)):
                for q in a + np.outer(fr, d):
                    if not self.is_valid(q):
                        return False
            return True

    return ReCheckValidator


@functools.lru_cache(maxsize=512)
def _fractions(k: int) -> np.ndarray:
    """j / k for j = 1 .. k-1, the midpoints of ever finer halvings first (a collision is
    found early, as in OMPL's validator)."""
    order, seen, stride = [], {0, k}, 1
    while stride * 2 <= k:
        stride *= 2
    while stride >= 1:
        for j in range(stride, k, stride):
            if j not in seen:
                seen.add(j)
                order.append(j)
        stride //= 2
    return np.array(order, dtype=float) / k


def motion_steps(a, b, max_step: float) -> int:
    """Sub-steps of the segment a -> b so that no joint moves more than ``max_step`` rad."""
    return max(1, int(np.ceil(np.max(np.abs(np.asarray(b, float) - np.asarray(a, float))) / max_step)))


def path_length(path) -> float:
    path = np.asarray(path)
    return float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1))) if len(path) > 1 else 0.0


def plan(start, goal, lower, upper, is_valid, planner: str = "RRTConnect", time_limit: float = 2.0,
         resolution: float = 0.01, simplify: bool = True, stop_at_first: bool = True,
         range_: float | None = None) -> PlanResult:
    """Plan from ``start`` to ``goal`` (n joint values each) inside [lower, upper].

    ``is_valid(q) -> bool`` is the collision check; ``resolution`` is the joint-space step
    (rad) between motion-validation checks: OMPL's fraction of the space's maximum extent is
    ``resolution / extent`` (its L2 step over all joints is ``resolution``; a fixed fraction
    would be ~16x coarser in 14-D), and its motion validator also checks the dense re-check's
    points (no joint moving more than ``resolution``), so the path returned passes
    ``path_valid(is_valid, path, resolution)``.
    """
    from ompl import base as ob, geometric as og

    start, goal = np.asarray(start, float), np.asarray(goal, float)
    n = len(start)
    if planner not in PLANNERS:
        raise ValueError(f"unknown planner {planner!r} (known: {', '.join(PLANNERS)})")
    if not is_valid(start):
        return PlanResult(False, planner=planner, reason="start configuration in collision")
    if not is_valid(goal):
        return PlanResult(False, planner=planner, reason="goal configuration in collision")
    space = ob.RealVectorStateSpace(n)
    bounds = ob.RealVectorBounds(n)
    for i in range(n):
        bounds.setLow(i, float(lower[i]))
        bounds.setHigh(i, float(upper[i]))
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    buf = np.zeros(n)

    def check(state) -> bool:
        for i in range(n):
            buf[i] = state[i]
        return bool(is_valid(buf))

    ss.setStateValidityChecker(check)
    si = ss.getSpaceInformation()
    extent = space.getMaximumExtent()
    si.setStateValidityCheckingResolution(min(0.5, resolution / extent))
    validator = _validator_class()(si, is_valid, n, resolution)
    si.setMotionValidator(validator)
    st, gl = space.allocState(), space.allocState()
    for i in range(n):
        st[i], gl[i] = float(start[i]), float(goal[i])
    ss.setStartAndGoalStates(st, gl)
    alg = {"RRTConnect": og.RRTConnect, "PRMstar": og.PRMstar, "RRTstar": og.RRTstar,
           "BITstar": og.BITstar}[planner](si)
    if range_ is not None and hasattr(alg, "setRange"):
        alg.setRange(range_)
    ss.setPlanner(alg)
    if planner != "RRTConnect":
        obj = ob.PathLengthOptimizationObjective(si)
        if stop_at_first:  # any exact solution satisfies the objective -> stop at the first
            obj.setCostThreshold(ob.Cost(float("inf")))
        ss.setOptimizationObjective(obj)
    ss.setup()
    t0 = time.perf_counter()
    solved = ss.solve(time_limit)
    plan_s = time.perf_counter() - t0
    checked = {"segment_fraction": si.getStateValidityCheckingResolution(), "max_extent": extent}
    if not solved or not ss.haveExactSolutionPath():
        return PlanResult(False, planner=planner, plan_s=plan_s, reason=f"{planner}: no path within {time_limit:.1f} s",
                          **checked, check_step=validator.check_step)
    t1 = time.perf_counter()
    if simplify:
        ss.simplifySolution()
    simplify_s = time.perf_counter() - t1
    gp = ss.getSolutionPath()
    pts = np.array([[gp.getState(k)[i] for i in range(n)] for k in range(gp.getStateCount())])
    pts[0], pts[-1] = start, goal
    return PlanResult(True, pts, planner, plan_s, simplify_s, path_length(pts), **checked,
                      check_step=validator.check_step)


def densify(path, max_step: float = 0.02) -> np.ndarray:
    """Insert waypoints so no joint moves more than ``max_step`` rad between two of them."""
    path = np.asarray(path, float)
    out = [path[0]]
    for a, b in zip(path[:-1], path[1:]):
        k = motion_steps(a, b, max_step)
        out.extend(a + (b - a) * (j / k) for j in range(1, k + 1))
    return np.array(out)


def path_valid(is_valid, path, max_step: float = 0.01) -> tuple[bool, int]:
    """Dense re-check of a joint path (every ``max_step`` rad); (valid, first bad index)."""
    for i, q in enumerate(densify(path, max_step)):
        if not is_valid(q):
            return False, i
    return True, -1
