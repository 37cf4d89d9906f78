"""The overview's paragraph on method against simulator (issue 23 item 3): for Tables 6 and 9,
what moves the count from the thesis to waiter's ``thesis`` profile (the same method in another
simulator) and from there to waiter's ``default`` profile (another method in the same simulator),
with each column's failure kinds (the thesis's CSV; waiter's rows' ``failure_kind``)."""

from __future__ import annotations

from collections import Counter

PARAGRAPH = (
    "Method against simulator (Tables 6 and 9): the `thesis` profile runs the thesis's own method "
    "(docs/fidelity.md, \"The thesis's method\": the fixed pre-grasp, random-seeded IK, the joint mirror on the "
    "thesis's arm model, Cartesian moves without a jump check, the thesis's grip, speeds and tree), so from the "
    "thesis's column to it what changes is the simulator (PyBullet for Gazebo, waiter's tray models and arm "
    "geometry: where the handles stand against the fixed pre-grasp); from the `thesis` to the `default` column the "
    "simulator stays and the method changes (perceived stance and alignment, grasp search, the whole sequence "
    "checked before it moves, a guarded place).")


def _kinds(rows) -> str:
    c = Counter(r.get("failure_kind") or "unclassified" for r in rows if r.get("status") == "fail")
    return ", ".join(f"{k} {v}" for k, v in c.most_common()) or "none"


def _thesis_kinds(name: str) -> str:
    from waiter_cli.thesis import configurations, failure_kind

    c: Counter = Counter()
    for conf in configurations(name).values():
        for count, text in conf["failures"]:
            c[failure_kind(text)] += count
    return ", ".join(f"{k} {v}" for k, v in c.most_common())


def method_notes(picks: dict[int, list]) -> list[str]:
    """The paragraph, then per table its columns' failure kinds (``picks``: table number ->
    [(profile, campaign or None), ...])."""
    out = [PARAGRAPH]
    for number, csv in ((6, "table6_manipulation"), (9, "table9_integration")):
        cols = [f"thesis: {_thesis_kinds(csv)}"]
        cols += [f"`{p}`: {_kinds(c.rows)}" for p, c in picks.get(number, []) if c is not None]
        out.append(f"Table {number} failure kinds, " + "; ".join(cols) + ".")
    return out
