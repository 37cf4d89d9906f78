"""Where the base stands to put the held tray on a table of any shape: round tops, small
high tables, a table in a corner (issue 28).

The tray is held where the pick left it (``tray_in_base``: x, y in the base frame), so a
base pose fixes where the tray comes down. Centred over the top is best, but on a small or
round top the base (its body rises to the top's height) cannot come that close: the tray
then lands off the centre, towards the robot, or the robot faces the table from another
side or turned. A stance is accepted if the tray's centre of mass (the tray and what it
carries, taken at the tray's centre) stays ``com_margin`` inside the top's outline: the
tray then rests stably whatever overhangs (the support region is the tray's bottom
intersected with the top, both convex, so the centre of mass is at least
min(com_margin, the tray's half depth) inside it). The simulator checks the rest after the
release (``manipulation.pick``'s final checks: resting, level, no finger on it).

Candidates: ``headings`` directions around the table (for a rectangular top its face
normals first), at lateral offsets of the base across its heading (0 first), and along
each such ray the base as close to the table as the planning scene's 3D check of the base
allows (``base_free``; the body may stand under a top it clears), first with the tray
centred, then stepping back ``step_m`` at a time while the centre of mass keeps its margin.
The pose and the pre-stance ``back_m`` behind it keep ``margin`` (plan view) from every
other object and the walls. Ranked by the centre of mass's margin (capped at ``good_m``:
beyond it every stance is as good), then face normals before turned headings, then the
pre-stance nearest the robot; on the shipped cafe's serving table the first stance is the
centred face stance of :func:`.geometry.stances`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from waiter_cli.config.world import World

from .geometry import FOOTPRINT, Stance, clearance, outline, table_top


@dataclass(frozen=True)
class PlaceSearch:
    """The search's grid and the stability margin (see the module docstring)."""

    com_margin: float = 0.06     # the tray's centre of mass at least this inside the top's outline
    good_m: float = 0.12         # margins beyond this rank equal
    headings: int = 16           # directions around the table
    lateral_m: tuple[float, ...] = (0.0, -0.06, 0.06, -0.12, 0.12, -0.18, 0.18)
    step_m: float = 0.02         # the step back along a ray
    max_back_m: float = 0.5      # how far back along a ray from the centred stance
    swing_m: float = 0.0         # the held tray's reach from the base centre (0: not checked)
    tray_bottom_m: float = 0.0   # the carried tray's bottom height: what is lower it passes over


def _off_normal(top, yaw: float) -> float:
    """The heading's angle from the nearest face normal of a rectangular top (0 for a round one)."""
    if top.radius > 0:
        return 0.0
    d = (yaw - top.yaw) % (math.pi / 2)
    return min(d, math.pi / 2 - d)


def place_stances(world: World, table: str, tray_in_base: tuple[float, float], back_m: float,
                  from_xy: tuple[float, float], margin: float, base_free,
                  search: PlaceSearch = PlaceSearch()) -> list[Stance]:
    """Stances for putting the tray on ``table``, best first (empty: none keeps the tray
    stable on the top and the base free); ``Stance.target``: where the tray's centre comes
    down (world, plan view)."""
    top = table_top(world, table)
    tx, ty = tray_in_base
    yaws = [top.yaw + math.pi + 2 * math.pi * k / search.headings for k in range(search.headings)]
    normals = [a for a in yaws if _off_normal(top, a) < 1e-6]
    found: dict = {}
    for rays in ([(a, 0.0) for a in normals], [(a, lat) for a in yaws for lat in search.lateral_m]):
        for yaw, lat in rays:
            if (round(yaw, 6), lat) not in found:
                found[(round(yaw, 6), lat)] = _along(world, table, top, (tx, ty), yaw, lat, back_m, margin, base_free,
                                                     search)
        good = [v for v in found.values() if v is not None and v[0] >= search.good_m]
        if good:
            break  # centred enough from a face: the turned and shifted stances are not needed
    out = [(com, _off_normal(top, st.pose[2]), st) for com, st in (v for v in found.values() if v is not None)]

    def rank(o):
        com, off, st = o
        return (-round(min(com, search.good_m), 3), off > 1e-6,
                math.hypot(st.pre[0] - from_xy[0], st.pre[1] - from_xy[1]))

    return [o[2] for o in sorted(out, key=rank)]


def _along(world, table, top, tray, yaw, lat, back_m, margin, base_free, search):
    """(the centre of mass's margin, the stance) nearest the table along one ray, or None."""
    tx, ty = tray
    c, s = math.cos(yaw), math.sin(yaw)
    for k in range(int(round(search.max_back_m / search.step_m)) + 1):
        back = k * search.step_m
        # the base shifted across its heading by ``lat`` and back along it by ``back``
        x = top.x - (c * tx - s * ty) - back * c - lat * s
        y = top.y - (s * tx + c * ty) - back * s + lat * c
        target = (x + c * tx - s * ty, y + s * tx + c * ty)
        com = top.inside_margin(target)
        if com < search.com_margin:
            return None  # further back only moves the tray off the top
        pose = (x, y, math.atan2(s, c))
        pre = (x - back_m * c, y - back_m * s, pose[2])
        m_pose, _ = clearance(world, outline(FOOTPRINT, pose), skip=(table,))
        if m_pose < margin:
            continue  # against another object or a wall: further back may clear it
        m_pre, _ = clearance(world, outline(FOOTPRINT, pre))
        if m_pre >= margin and _swings(world, table, pre, search) and base_free(pose):
            return com, Stance(pose, pre, target, min(m_pose, m_pre))
    return None


def _swings(world, table, pre, search) -> bool:
    """Can the robot turn on the spot at the pre-stance without the held tray touching a wall or
    anything higher than its bottom? (The navigator turns there to the stance's heading: a
    stance facing a table in a corner, the tray's end swept into the wall, was measured.)"""
    if search.swing_m <= 0:
        return True
    a = [2 * math.pi * k / 48 for k in range(48)]
    ring = [(pre[0] + search.swing_m * math.cos(v), pre[1] + search.swing_m * math.sin(v)) for v in a]
    d, _ = clearance(world, np.asarray(ring), skip=(table,), above=search.tray_bottom_m)
    return d >= 0.02


__all__ = ["PlaceSearch", "place_stances"]

