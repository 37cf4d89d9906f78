"""Where a navigation map's frame lies in the world (issue 15 item 3).

A map made by ``waiter map`` is in its own frame, the robot's base pose when the mapping run
took its first scan, as gmapping's. Navigation goals, the particle filter's initial pose and
every estimate are in that frame; the world file's coordinates mean nothing to the robot.

Two map -> world transforms come with the map (``WORLD.json`` beside ``WORLD.yaml``, written by
``waiter map`` from ground truth after the run, for scoring only):

* ``frame`` (``registration.from_start``): the map frame's true place in the world, the base
  pose at the first scan. A goal's *world* position is ``frame`` applied to it; the world-frame
  error of a navigation trial (``pos_error_mm``) is measured against that point, so it includes
  whatever the map got wrong.
* ``content`` (``registration.best``): the rigid transform that best lays the map's drawn
  surfaces onto the world's. It is how a person places something on the map by eye (RViz's
  "2D Pose Estimate", a table drawn onto the map), so the nominal start pose and the tables'
  poses enter the map frame through it; ``content`` applied to a goal is where the map's
  drawing puts it. ``|content(goal) - frame(goal)|`` is the part of the error due to the map
  (``map_error_mm``); the rest, ``|achieved - content(goal)|``, is navigation (``nav_error_mm``).

A map without that file (a map made in the world frame by other means) has the identity for
both; :attr:`MapFrame.registered` says which.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .localisation import compose, relative, wrap

IDENTITY = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class MapFrame:
    frame: tuple[float, float, float] = IDENTITY    # map -> world: the true start of the mapping run
    content: tuple[float, float, float] = IDENTITY  # map -> world: the best fit of the map's surfaces
    registered: bool = False                        # False: the map is taken to be in the world frame

    @classmethod
    def from_summary(cls, summary: dict) -> "MapFrame":
        """From ``waiter map``'s ``WORLD.json`` (its ``registration`` block)."""
        reg = summary["registration"]
        pose = lambda r: (float(r["x"]), float(r["y"]), float(r["yaw"]))  # noqa: E731
        return cls(pose(reg["from_start"]), pose(reg["best"]), True)

    @classmethod
    def load(cls, json_path: Path | None) -> "MapFrame":
        """The map's registration file, or the identity when there is none. A file that is
        there but is not a registration raises ValueError (bad input)."""
        if json_path is None or not Path(json_path).is_file():
            return cls()
        try:
            return cls.from_summary(json.loads(Path(json_path).read_text()))
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise ValueError(f"{json_path}: not a map registration written by 'waiter map' ({exc})") from None

    # ---- conversions (poses x, y, yaw) ------------------------------------------------------
    def to_world(self, pose_map, via: str = "frame") -> tuple[float, float, float]:
        return _t(compose(self._pick(via), _p(pose_map)))

    def to_map(self, pose_world, via: str = "frame") -> tuple[float, float, float]:
        return _t(relative(self._pick(via), _p(pose_world)))

    def points_to_map(self, xy, via: str = "frame") -> np.ndarray:
        """(N, 2) world points in the map frame."""
        x, y, yaw = self._pick(via)
        d = np.asarray(xy, float).reshape(-1, 2) - (x, y)
        c, s = math.cos(yaw), math.sin(yaw)
        return np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], -1)

    def poses_to_map(self, poses, via: str = "frame") -> np.ndarray:
        """(N, 3) world poses in the map frame (``to_map`` for many)."""
        q = np.asarray(poses, float).reshape(-1, 3)
        return np.column_stack([self.points_to_map(q[:, :2], via), wrap(q[:, 2] - self._pick(via)[2])])

    def map_error_m(self, point_map) -> float:
        """How far the map's drawing puts ``point_map`` from where the map frame does (the
        map's own error at that point)."""
        q = (float(point_map[0]), float(point_map[1]), 0.0)
        a, b = self.to_world(q, "content"), self.to_world(q, "frame")
        return math.hypot(a[0] - b[0], a[1] - b[1])

    def _pick(self, via: str):
        if via not in ("frame", "content"):
            raise ValueError(f"unknown registration {via!r} (frame, content)")
        return np.asarray(self.frame if via == "frame" else self.content, float)


def _p(pose) -> np.ndarray:
    return np.asarray(pose, float)[:3]


def _t(a) -> tuple[float, float, float]:
    return float(a[0]), float(a[1]), float(a[2])
