"""Failure kinds like the thesis's (issue 23 item 2): one word per failed manipulation or
integration row, in the ``failure_kind`` column, beside the thesis's own kinds.

A kind is decided from what the simulator observed, never from the profile:

* the stage at which the sequence stopped, itself decided by the simulation (a contact force on
  the tray during the approach: ``handle_collision``; a Cartesian line whose IK broke part-way:
  ``cartesian_path``; the tray tilting while lifted: ``unequal_arms``; ...),
* which motions the executor actually ran (``stages_run``: no approach executed means the arms
  never got to the tray: ``approach_planning``),
* the robot-tray contact force measured during the approach, the Cartesian fractions the thesis
  method executed (``approach_fraction_*``, the plan's own return value),
* where the tray is at the end (``tray_z_m`` against the table it should stand on: on the floor
  is ``tray_dropped``) and how hard anything pressed on the table during the place.

The thesis's kinds (``thesis/table6_manipulation.csv``, ``table9_integration.csv``) are free
text; ``thesis_kind`` (``waiter_cli.thesis.failure_kind``) maps each to the same words.
"""

from __future__ import annotations

from waiter_cli.manipulation.params import Tolerances
from waiter_cli.thesis import failure_kind as thesis_kind  # the thesis's text as one of KINDS

KINDS = ("handle_collision", "cartesian_path", "unequal_arms", "place_collision", "approach_planning",
         "place_failed", "tray_dropped", "reach", "other")

HIT_N = Tolerances().hit_force_n  # N of robot-tray force during the approach that is a hit
PRESS_N = Tolerances().place_force_n  # N on the table during the place that is a collision
FLOOR_M = 0.25  # a tray whose frame is more than this below the table it should be on has fallen


def observe(sim, table: str | None) -> dict:
    """The end state the kinds need (ground truth, scoring only): the tray's height and how far
    it is below ``table``'s surface."""
    if getattr(sim, "tray_id", None) is None:
        return {}
    z = float(sim.tray_pose()[2, 3])
    out = {"tray_z_m": round(z, 4)}
    if table:
        out["tray_below_table_m"] = round(float(sim.world.surface_height(table)) - z, 4)
    return out


def _on_floor(obs: dict) -> bool:
    return obs.get("tray_below_table_m", 0.0) > FLOOR_M


def _fraction_short(m: dict) -> bool:
    """A Cartesian line the thesis method executed as far as its IK went (fraction < 1)."""
    return any(float(v) < 0.999 for k, v in m.items() if k.startswith("cart_fraction_") and v == v)


def manipulation_kind(stage: str, m: dict, obs: dict, stages_run=()) -> str:
    """The kind of a failed pick/place whose first failure was ``stage`` (the Abort's, decided
    by the simulation); ``m`` the arm's metrics, ``obs`` :func:`observe`'s, ``stages_run`` the
    executor's stages (the monitor's). Empty for no failure."""
    if not stage:
        return ""
    ran = set(stages_run)
    if stage in ("reach", "align"):
        return "reach"
    if stage in ("perception", "surface", "collision"):
        return "other"
    force = float(m.get("approach_max_force_n", 0.0) or 0.0)
    if stage == "handle_collision" or (stage == "grasp" and force > HIT_N):
        return "handle_collision"
    if stage in ("grasp", "dropped", "unequal_arms") and _fraction_short(m):
        return "cartesian_path"  # the approach or lift executed only part of its line
    if stage == "grasp":
        return "other"  # the handle not between the fingers, nothing hit on the way
    if stage in ("ik", "planning", "cartesian_path") and "approach" not in ran:
        return "approach_planning" if stage != "cartesian_path" else "cartesian_path"
    if stage == "cartesian_path":
        return "cartesian_path"
    if stage in ("ik", "planning") and "place" not in ran:
        return "other"  # the lift's joint-space plan (the thesis's method) found no path
    if stage == "dropped" and m.get("grasp_fingers_r") == 0 and m.get("grasp_fingers_l") == 0:
        return "other"  # closed on nothing: the handles were not in the grippers (nor hit on the way)
    if stage == "dropped":
        return "tray_dropped"
    if stage == "unequal_arms":
        return "unequal_arms"
    if _on_floor(obs):
        return "tray_dropped"
    if stage == "place_collision" and float(m.get("place_table_force_n", 0.0) or 0.0) > PRESS_N:
        return "place_collision"  # the gripper or the tray pressed on the table during the lowering
    if stage in ("place_collision", "planning", "ik", "cartesian_path"):
        return "place_failed"  # after the lift: the place, the release, the retreat or the arms down
    return "other"


def integration_kind(leaf: str, skill_stage: str, m: dict, arm: dict, obs: dict, stages_run=()) -> str:
    """The kind of a failed Table 9 trial: the leaf that failed (``failure_stage``), the skill's
    own stage, the trial's and the arm's metrics, the tray's end state."""
    if not leaf:
        return ""
    if arm.get("pick_silent_stage"):  # the thesis's Pick reported success although it had failed
        return manipulation_kind(arm["pick_silent_stage"], arm, obs, stages_run)
    if leaf == "PickTray":
        return manipulation_kind(skill_stage or "other", arm, obs, stages_run)
    if leaf == "PlaceTray":
        if _on_floor(obs):
            return "tray_dropped"
        if float(arm.get("place_table_force_n", 0.0) or 0.0) > PRESS_N:
            return "place_collision"
        return "place_failed"
    if leaf == "AlignBase":
        return "reach"
    if _on_floor(obs):
        return "tray_dropped"  # fell during the carry
    return "other"


def kind_counts(rows: list[dict]) -> dict[str, int]:
    """failure_kind -> count over the failed rows (most frequent first)."""
    from collections import Counter

    c = Counter(r.get("failure_kind") or "other" for r in rows if r.get("status") == "fail")
    return dict(c.most_common())


def thesis_kind_counts(failures) -> dict[str, int]:
    """The thesis's ``[(count, text), ...]`` (``waiter_cli.thesis.configurations``) as kind -> count."""
    out: dict[str, int] = {}
    for count, text in failures:
        k = thesis_kind(text)
        out[k] = out.get(k, 0) + int(count)
    return dict(sorted(out.items(), key=lambda kv: -kv[1]))


def counts_text(counts: dict[str, int]) -> str:
    return ", ".join(f"{k} {v}" for k, v in counts.items()) or "none"


def kinds_table(rows: list[dict], thesis: dict[str, dict], thesis_for=None):
    """A table per configuration: each failure kind's count in the thesis and in these rows
    (``thesis``: ``waiter_cli.thesis.configurations(...)``; ``thesis_for(conf)`` names the
    thesis's configuration for ours, default the same name; none: the thesis column is empty)."""
    from collections import defaultdict

    from waiter_cli.report.table import Table

    by = defaultdict(list)
    for r in rows:
        by[r.get("configuration", "?")].append(r)
    body = []
    for conf, rs in by.items():
        th = thesis.get(thesis_for(conf) if thesis_for else conf)
        ours = kind_counts(rs)
        theirs = thesis_kind_counts(th["failures"]) if th else {}
        kinds = list(dict.fromkeys(list(theirs) + list(ours)))
        for i, k in enumerate(kinds or ["none"]):
            body.append([conf if i == 0 else "", k, theirs.get(k, 0) if th else None, ours.get(k, 0)])
    return Table(["configuration", "failure kind", "thesis", "waiter"], body, align=["l", "l", "r", "r"])
