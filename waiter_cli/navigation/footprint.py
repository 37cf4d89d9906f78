"""The cells under a footprint's outline, looked up in a table instead of transformed pose
by pose (DWA checks tens of thousands of rollout poses a second).

For every heading bin (``headings`` per turn) and every sub-cell position of the robot
centre (``sub`` x ``sub`` per cell) the table holds the grid offsets (row, column) of the
cells the outline crosses, relative to the centre's cell; the outline is sampled every
``resolution / 4`` for that reference pose. A pose is looked up by its cell, its sub-cell
position and its heading bin, so the outline used is off from the exact one by at most
half a sub-cell diagonal plus half a heading bin at the circumscribed radius: with the
defaults (8 x 8, 256) and Phoebe's 0.48 m radius, 0.4 + 0.6 = 1.0 cm on a 5 cm grid, the
footprint padding. Against the outline sampled every millimetre at the exact pose, random
poses miss 4 of its ~59 cells (grazed corners), where sampling the exact outline every half
cell (this planner before the table) missed 7. ROS's ``CostmapModel`` rasterises the
outline from the cell of each vertex (errors up to a cell). Building the table for Phoebe
takes ~0.1 s, once per process and grid resolution (:func:`outline_table`).
"""

from __future__ import annotations

import functools

import numpy as np

from .costmap import polygon_outline


class OutlineTable:
    def __init__(self, polygon: np.ndarray, resolution: float, sub: int = 8, headings: int = 256):
        self.resolution, self.sub, self.headings = float(resolution), int(sub), int(headings)
        outline = polygon_outline(polygon, 0.25 * resolution) / resolution  # in cells
        th = np.arange(headings) * (2.0 * np.pi / headings)
        c, s = np.cos(th)[:, None], np.sin(th)[:, None]
        rx = c * outline[:, 0] - s * outline[:, 1]  # (K, M) outline in the grid frame, cells
        ry = s * outline[:, 0] + c * outline[:, 1]
        f = (np.arange(sub) + 0.5) / sub  # sub-cell centres
        dc = np.floor(f[:, None, None] + rx[None]).astype(np.int32)  # (sub, K, M)
        dr = np.floor(f[:, None, None] + ry[None]).astype(np.int32)
        self.reach = int(max(np.abs(dc).max(), np.abs(dr).max()))  # cells from the centre cell
        span = 2 * self.reach + 1
        # code of every (sub_y, sub_x, heading) row: offsets packed into one int
        code = ((dr[:, None] + self.reach) * span + (dc[None] + self.reach)).reshape(sub * sub * headings, -1)
        # the outline visits cells in order: drop repeats of the previous cell and compact
        keep = np.ones(code.shape, dtype=bool)
        keep[:, 1:] = code[:, 1:] != code[:, :-1]
        keep[:, -1] &= code[:, -1] != code[:, 0]
        pos = np.cumsum(keep, axis=1) - 1
        width = int(pos[:, -1].max()) + 1
        packed = np.repeat(code[:, :1], width, axis=1)  # padding repeats the first cell
        rows = np.broadcast_to(np.arange(code.shape[0])[:, None], code.shape)
        packed[rows[keep], pos[keep]] = code[keep]
        self._dr = (packed // span - self.reach).astype(np.int32)
        self._dc = (packed % span - self.reach).astype(np.int32)
        self._flat: dict[int, np.ndarray] = {}

    @property
    def cells_per_pose(self) -> int:
        return self._dr.shape[1]

    def flat_offsets(self, row_stride: int) -> np.ndarray:
        """(rows, cells) offsets into a C-ordered grid ``row_stride`` cells wide."""
        t = self._flat.get(row_stride)
        if t is None:
            t = self._flat[row_stride] = self._dr * row_stride + self._dc
        return t

    def codes(self, fx: np.ndarray, fy: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """Table rows for poses at fractional cell coordinates ``fx, fy`` with heading ``theta``."""
        sx = ((fx - np.floor(fx)) * self.sub).astype(np.int32)
        sy = ((fy - np.floor(fy)) * self.sub).astype(np.int32)
        np.minimum(sx, self.sub - 1, out=sx)
        np.minimum(sy, self.sub - 1, out=sy)
        h = np.rint(theta * (self.headings / (2.0 * np.pi))).astype(np.int32) % self.headings
        return (sy * self.sub + sx) * self.headings + h


@functools.lru_cache(maxsize=8)
def _cached(vertices: tuple, resolution: float) -> OutlineTable:
    return OutlineTable(np.array(vertices), resolution)


def outline_table(polygon: np.ndarray, resolution: float) -> OutlineTable:
    """The table for ``polygon`` on a ``resolution`` grid, built once per process."""
    return _cached(tuple(map(tuple, np.round(np.asarray(polygon, float), 9))), float(resolution))
