"""The behaviour tree of the integrated task, built from the profile.

The thesis's tree (``original_setup.md``)::

    Sequence: LookAtTheTray (PTU 0, -0.7) -> RetryUntilSuccessful(3) DetectHandles -> PickTray
              -> LookUp (PTU 0, 0) -> MoveBack (0.5 m/s for 2 s) -> GoToTable -> PlaceTray

waiter's default tree is the same with AlignBase (drive to the stance from which both
grasps are reachable, then re-perceive the handles) between DetectHandles and PickTray
(``tree.align``; PickTray's IK first continues the stance's solution) and the place
table's surface found in the depth cloud (``tree.perceive_surface``: GoToTable looks from
the pre-stance before docking, PlaceTray lowers onto that height). The configuration
``from the cafe`` puts GoToTrayTable first.
"""

from __future__ import annotations

import py_trees

from .drive_leaves import GoToTable, GoToTrayTable, MoveBack
from .leaves import AlignBase, DetectHandles, Look, PickTray, PlaceTray, Trial


def leaves(trial: Trial, go_to_tray_table: bool) -> list:
    """The root sequence's children, in order."""
    p = trial.p
    seq = []
    if go_to_tray_table:
        seq.append(GoToTrayTable("GoToTrayTable", trial))
    seq.append(Look("LookAtTheTray", trial, p.look.pan, p.look.tilt))
    seq.append(py_trees.decorators.Retry("RetryUntilSuccessful", DetectHandles("DetectHandles", trial),
                                         p.tree.detect_retries))
    if p.tree.align:
        seq.append(AlignBase("AlignBase", trial))  # the re-look is inside the align skill (its look callback)
    seq += [PickTray("PickTray", trial),
            Look("LookUp", trial, p.look_up.pan, p.look_up.tilt),
            MoveBack("MoveBack", trial),
            GoToTable("GoToTable", trial),
            PlaceTray("PlaceTray", trial)]
    return seq


def build(trial: Trial, go_to_tray_table: bool, base_belief) -> py_trees.behaviour.Behaviour:
    """A fresh tree on a cleared blackboard holding the believed start pose."""
    py_trees.blackboard.Blackboard.clear()
    root = py_trees.composites.Sequence("ServeTray", memory=True, children=leaves(trial, go_to_tray_table))
    writer = root.attach_blackboard_client(name="start")
    for key in ("base_belief", "q_seed", "surface"):
        writer.register_key(key=key, access=py_trees.common.Access.WRITE)
    writer.base_belief = tuple(float(v) for v in base_belief)
    writer.q_seed = None  # AlignBase's stance solution, when the tree aligns
    writer.surface = None  # the place table's surface height, when GoToTable saw it
    return root
