"""The manipulation skills: ``pick`` (up to holding the tray lifted) and ``place`` (set it
down on a table, arms down), each returning its result or ``waiter_cli.skills.Failure``.

    log = ArmLog()
    held = pick(sim, scene, params, rng, est.right, est.left, log)
    done = place(sim, scene, held) if not failed(held) else held

``place`` does not assume it runs right after ``pick``: the robot may have driven with the
tray held (then set the planning scene to the base pose it believes, ``scene.set_base_pose``)
and it may put the tray on another table (``table``). ``log`` keeps the metrics and the
tray's tilt samples of both skills, also when one fails (a campaign row needs them).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from waiter_cli.manipulation.params import ManipulationParams
from waiter_cli.manipulation.pick import Abort, ArmLog, Held, PickPlace
from waiter_cli.skills import Failure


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
         log: ArmLog | None = None) -> Picked | Failure:
    """Grasp the tray at the perceived handle points (base_footprint) and lift it: grasp
    targets, IK candidates, plan to pre-grasp, approach, close, grasp check, lift, hold."""
    run = PickPlace(sim, scene, params, rng, log)
    try:
        held = run.pick(handles_right, handles_left)
    except Abort as a:
        return Failure(a.stage, a.reason)
    finally:
        run.summarise()
    return Picked(held, run.log, run)


def place(sim, scene, picked: Picked, table: str | None = None) -> Placed | Failure:
    """Lower the held tray onto ``table`` (default: the table it came from), release,
    retreat, arms down, and check that it rests level on the table."""
    run = picked.run
    if run.sim is not sim:
        raise ValueError("place: the tray was picked in another simulation")
    table = table or picked.held.table
    try:
        run.place(scene, picked.held, table)
    except Abort as a:
        return Failure(a.stage, a.reason)
    finally:
        run.summarise()
    return Placed(table, run.log)


__all__ = ["ArmLog", "Picked", "Placed", "pick", "place"]
