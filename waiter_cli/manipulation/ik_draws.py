"""An IK call whose answer is not used, skipped without shifting the seeded stream.

``ArmModel.ik(T, q, rng, restarts)`` draws its ``restarts`` random seeds from ``rng`` up front
(none when the goal is beyond the arm's reach bound) and then iterates from each until one
converges. Where the caller already has its answer (``grasps._one``: the left arm continuing
the stance search's seeded solution), :func:`skip_ik` makes exactly the same draws and no
iterations, so every later draw of the stream, and every row, is what it was with the call.
"""

from __future__ import annotations


def skip_ik(arm, T_goal, rng, restarts: int = 8, pos_tol: float = 5e-4, margin: float = 0.05) -> None:
    """Consume ``rng`` as ``arm.ik(T_goal, q, rng, restarts, pos_tol=pos_tol, margin=margin)`` would."""
    if rng is None or arm._beyond_reach(arm._se3(T_goal)) > pos_tol:
        return
    lo, hi = arm.lower + margin, arm.upper - margin
    for _ in range(restarts):
        rng.uniform(lo, hi)
