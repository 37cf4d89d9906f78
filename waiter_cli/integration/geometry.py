"""Plan-view geometry of a world from its map file (the world YAML): where the robot stands
to put the tray on a table, and how far the robot and the carried tray are from everything.

``stances`` chooses the base pose in front of a table from which the tray, held where the
pick left it in the base frame, is centred over the table's surface: for a square top the
four faces, for a round one eight directions; the ones whose footprint (and the pre-stance
the navigator drives to, ``back_m`` behind) keeps ``margin`` from every other object and
stays inside the walls, nearest to the robot first. ``clearance`` is the plan-view distance
between points (the robot's footprint and the tray's outline, true poses: scoring only) and
every world object's outline (tables' tops and feet, boxes, cylinders, walls), for the tray
only the objects that rise above its bottom (it is carried over table tops).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from waiter_cli.config.outlines import Shape, shapes, top_outline
from waiter_cli.config.world import Table, World

# Phoebe's footprint with the arms folded (as navigation.costmap.PHOEBE_FOOTPRINT)
FOOTPRINT = np.array([[0.045, -0.46], [-0.278, -0.218], [-0.278, 0.218],
                      [0.045, 0.46], [0.278, 0.218], [0.278, -0.218]])


def wall_distance(world: World, pts: np.ndarray) -> np.ndarray:
    (x0, x1), (y0, y1) = world.interior.x, world.interior.y
    p = np.asarray(pts, float)
    return np.min(np.stack([p[:, 0] - x0, x1 - p[:, 0], p[:, 1] - y0, y1 - p[:, 1]]), axis=0)


def outline(polygon: np.ndarray, pose, spacing: float = 0.03) -> np.ndarray:
    """Points along a closed polygon (base frame) placed at ``pose`` (x, y, yaw)."""
    poly = np.asarray(polygon, float)
    pts = []
    for a, b in zip(poly, np.roll(poly, -1, axis=0)):
        n = max(1, int(math.ceil(np.linalg.norm(b - a) / spacing)))
        pts.append(a + (b - a) * (np.arange(n)[:, None] / n))
    pts = np.vstack(pts)
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    return np.stack([x + c * pts[:, 0] - s * pts[:, 1], y + s * pts[:, 0] + c * pts[:, 1]], axis=1)


def clearance(world: World, pts: np.ndarray, skip: tuple[str, ...] = (), above: float | None = None,
              outlines: list[Shape] | None = None) -> tuple[float, str]:
    """(smallest plan-view distance from ``pts`` to any object or wall, its name); ``above``:
    only objects whose top is higher (what a tray carried at that height could touch);
    ``outlines``: ``shapes(world)`` if already computed."""
    best, name = float(np.min(wall_distance(world, pts))), "wall"
    for sh in outlines if outlines is not None else shapes(world):
        if sh.name in skip or (above is not None and world.surface_height(sh.name) < above):
            continue
        d = float(np.min(sh.distance(pts)))
        if d < best:
            best, name = d, sh.name
    return best, name


def table_top(world: World, table: str) -> Shape:
    if not isinstance(world.object(table), Table):
        raise ValueError(f"{table!r} is not a table of world {world.name!r}")
    return top_outline(world, table)


@dataclass(frozen=True)
class Stance:
    pose: tuple[float, float, float]      # where the base stands to place (x, y, yaw)
    pre: tuple[float, float, float]       # the navigation goal, ``back_m`` behind it
    target: tuple[float, float]           # the tray centre's target on the surface
    margin_m: float                       # the stance's clearance to other objects


def stances(world: World, table: str, tray_in_base: tuple[float, float], back_m: float,
            from_xy: tuple[float, float], margin: float = 0.1, base_free=None) -> list[Stance]:
    """Base poses that put the tray (held at ``tray_in_base``: x, y in the base frame) over
    the centre of ``table``'s top, free of other objects by ``margin``, nearest to ``from_xy``
    first (empty: the table cannot be reached from any side). Against ``table`` itself the
    base must be ``base_free(pose)`` (e.g. the planning scene's 3D check of the base, as the
    pick's stance search: the base may stand partly under a top it clears), else (None) its
    footprint stays out from under the top."""
    top = table_top(world, table)
    n = 8 if top.radius > 0 else 4
    tx, ty = tray_in_base
    out = []
    for k in range(n):
        yaw = top.yaw + math.pi + 2 * math.pi * k / n  # the robot faces the table from direction k
        c, s = math.cos(yaw), math.sin(yaw)
        x, y = top.x - (c * tx - s * ty), top.y - (s * tx + c * ty)
        pre = (x - back_m * c, y - back_m * s, math.atan2(s, c))
        pose = (x, y, math.atan2(s, c))
        m_pose, _ = clearance(world, outline(FOOTPRINT, pose), skip=(table,))
        m_pre, _ = clearance(world, outline(FOOTPRINT, pre))
        if min(m_pose, m_pre) < margin:
            continue
        if base_free is not None:
            ok = base_free(pose)
        else:  # the base stays out from under the top
            ok = float(np.min(top.distance(outline(FOOTPRINT, pose)))) > 0.005
        if ok:
            out.append(Stance(pose, pre, (top.x, top.y), min(m_pose, m_pre)))
    return sorted(out, key=lambda st: math.hypot(st.pre[0] - from_xy[0], st.pre[1] - from_xy[1]))
