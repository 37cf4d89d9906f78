"""What every skill returns when it cannot do its job: ``Failure(stage, reason)``.

The skills (``perception.skill.perceive``, ``manipulation.skills.pick`` / ``place``,
``navigation.skill.drive``) each return their result or a :class:`Failure`; a campaign (or a
behaviour-tree leaf) turns the first Failure into the trial's ``failure_stage`` and
``failure_reason``. A base module: every layer may import it.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Failure:
    stage: str  # e.g. perception, ik, planning, grasp, dropped, global_planner, collision
    reason: str  # one line a researcher can read

    def __str__(self) -> str:
        return f"{self.stage}: {self.reason}"


def failed(result) -> bool:
    """True if a skill's result is a Failure."""
    return isinstance(result, Failure)
