"""The sentence under each plot of the report, by campaign kind and plot file name.

The kinds draw their plots into ``plots/`` when a campaign runs (their ``report.py``); the
report reads the folder later, so the captions live here, one line per file, beside the
kinds' failure-breakdown plots (drawn only when a trial did not pass).
"""

from __future__ import annotations

from pathlib import Path

_NAV = {
    "paths.png": "The navigation map (white free, black occupied, grey unknown) with each trial's planned path "
                 "(dashed) and driven path (solid, ground truth) in the map frame; the circle marks the start, "
                 "the red star the goal.",
    "achieved_poses.png": "Where the robot stopped around the goal (mm), heading as an arrow, beside the thesis's "
                          "Table 7 poses (grey circles).",
    "guest_tracks.png": "The robot's path (black) and the guests' true tracks in the map frame, one panel per "
                        "trial; the dots mark where the guests were at the end.",
}
CAPTIONS: dict[str, dict[str, str]] = {
    "perception": {
        "variation.png": "Fig. 25 redrawn: each handle's computed minus actual position (x, y, z and 3D, mm) "
                         "per trial, left and right handle.",
        "segmented_cloud.png": "The first trial's depth cloud from above and from the robot: the tray cluster, the "
                               "two handles' points, computed (x) and actual (+) handle positions.",
    },
    "manipulation": {
        "tilt.png": "Tray tilt and height change over the pick, lift, hold and place of the first recorded trials.",
        "failures.png": "The failed trials per configuration, stacked by the stage that failed.",
        "workspace.png": "The workspace study: each trial's tray offset seen from above, one panel per table "
                         "height, coloured by outcome (pass, reach, or the stage that failed); the line is the "
                         "tray's long axis.",
    },
    "navigation": dict(_NAV),
    "navigation_scenarios": dict(_NAV),
    "navigation_guests": dict(_NAV),
    "integration": {
        "paths.png": "The driven paths across the cafe, coloured by the tray's tilt while carried (grey: driving "
                     "without the tray).",
        "tilt_height.png": "Tray tilt and height over each recorded trial, one line per trial, the first trial's "
                           "pick, carry and place phases shaded.",
        "failures_by_node.png": "The failed trials by the behaviour-tree node that failed.",
    },
}
# each kind's failure breakdown: drawn only when a trial failed or erred; the report says so otherwise
FAILURE_PLOTS = {"manipulation": "failures.png", "integration": "failures_by_node.png"}
NO_FAILURES = "Every trial passed, so there is no failure breakdown to plot."


def caption(kind: str, filename: str) -> str:
    """The sentence for plot ``filename`` of a campaign of ``kind`` (its name in words when unknown)."""
    known = CAPTIONS.get(kind, {}).get(filename)
    if known:
        return known
    return Path(filename).stem.replace("_", " ").capitalize() + "."
