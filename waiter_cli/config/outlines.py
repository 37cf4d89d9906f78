"""Plan-view outlines of a world's objects, read from the world file: a rectangle (centre,
half sizes, yaw) or a circle. One reading of a table's top for every user: the workspace
sampling (how far a table's edge is from its centre), the integration's place stances and
surface check, the carry's clearance."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from waiter_cli.config.world import Box, Cylinder, Table, World


@dataclass(frozen=True)
class Shape:
    """A plan-view outline: a rectangle (centre, half sizes, yaw) or a circle (radius)."""

    name: str
    x: float
    y: float
    half: tuple[float, float] = (0.0, 0.0)
    yaw: float = 0.0
    radius: float = 0.0

    def distance(self, pts: np.ndarray) -> np.ndarray:
        """Distance from each point (N, 2) to the shape (0 inside)."""
        d = np.asarray(pts, float) - (self.x, self.y)
        if self.radius > 0:
            return np.maximum(np.hypot(d[:, 0], d[:, 1]) - self.radius, 0.0)
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        local = np.abs(np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=1))
        out = np.maximum(local - self.half, 0.0)
        return np.hypot(out[:, 0], out[:, 1])

    def inside_margin(self, xy) -> float:
        """How far the point ``xy`` (plan view) is inside the outline (negative: outside by that
        much along the nearer axis for a rectangle)."""
        x, y = xy
        if self.radius > 0:
            return self.radius - math.hypot(x - self.x, y - self.y)
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        lx, ly = c * (x - self.x) + s * (y - self.y), -s * (x - self.x) + c * (y - self.y)
        return min(self.half[0] - abs(lx), self.half[1] - abs(ly))

    def boundary(self, n: int = 40) -> np.ndarray:
        """Points along the outline, closed (the first repeated last), plan view (N, 2)."""
        if self.radius > 0:
            a = np.linspace(0.0, 2 * math.pi, n + 1)
            return np.stack([self.x + self.radius * np.cos(a), self.y + self.radius * np.sin(a)], -1)
        hx, hy = self.half
        loc = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy], [-hx, -hy]])
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.stack([self.x + c * loc[:, 0] - s * loc[:, 1], self.y + s * loc[:, 0] + c * loc[:, 1]], -1)

    def edge_distance(self, u) -> float:
        """From the centre to the outline along the unit vector ``u`` (plan view)."""
        if self.radius > 0:
            return self.radius
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        proj = np.abs(np.array([[c, s], [-s, c]]) @ np.asarray(u, float))
        return float(min(h / p for h, p in zip(self.half, proj) if p > 1e-9))


def top_outline(world: World, name: str) -> Shape:
    """The outline of what an object carries things on: a table's top, a box's or a
    cylinder's upper face."""
    o = world.object(name)
    if isinstance(o, Table):
        tt = world.table_types[o.type]
        if tt.top == "round":
            return Shape(o.name, o.pose.x, o.pose.y, radius=tt.top_size[0] / 2)
        return Shape(o.name, o.pose.x, o.pose.y, (tt.top_size[0] / 2, tt.top_size[1] / 2), o.pose.yaw)
    if isinstance(o, Box):
        return Shape(o.name, o.pose.x, o.pose.y, (o.size[0] / 2, o.size[1] / 2), o.pose.yaw)
    return Shape(o.name, o.pose.x, o.pose.y, radius=float(o.radius))


def shapes(world: World) -> list[Shape]:
    """Every object's plan-view outline (a table: its top and its foot, whichever is larger)."""
    out = []
    for o in world.objects:
        if isinstance(o, Table):
            tt = world.table_types[o.type]
            if tt.top == "round":
                out.append(Shape(o.name, o.pose.x, o.pose.y, radius=max(tt.top_size[0], tt.foot[0]) / 2))
            else:
                half = (max(tt.top_size[0], tt.foot[0]) / 2, max(tt.top_size[1], tt.foot[1]) / 2)
                out.append(Shape(o.name, o.pose.x, o.pose.y, half, o.pose.yaw))
        elif isinstance(o, (Box, Cylinder)):
            out.append(top_outline(world, o.name))
    return out
