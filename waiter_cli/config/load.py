"""The tray's load: cups and glasses standing on it (``tray: load:`` in a scenario).

Each item is a free rigid cylinder (``sim/cups.py``) of the given outer ``radius`` and
``height``, ``mass`` with its liquid, ``friction`` against the tray, filled to ``fill`` of
its height (the liquid's free surface at ``fill * height`` above the cup's bottom, the cup's
wall and bottom taken as thin). ``x, y`` is where it stands in the tray frame (x along the
handles). The spill model (``integration/spill.py``) reads ``radius``, ``height`` and
``fill``; the physics reads ``mass``, ``friction`` and the geometry.

A cup must stand inside the tray's walls (:data:`TRAY_INTERIOR`, from the URDFs) and clear of
the other cups; ``fill`` is at most 1 (a full cup). Either mistake is a one-line error naming
the field.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field

from waiter_cli.config.base import Strict

# The tray's free floor inside its walls, in the tray frame: (half length x, half width y,
# floor height z) -- tray1.urdf and tray2.urdf: plate 0.36 x 0.25 x 0.01, walls 0.01 thick at
# x = +-0.175 and y = +-0.12 (inner faces at 0.17 and 0.115).
TRAY_INTERIOR: dict[str, tuple[float, float, float]] = {
    "tray1": (0.17, 0.115, 0.01),
    "tray2": (0.17, 0.115, 0.01),
}


class Cup(Strict):
    """One cup or glass on the tray (see the module docstring)."""

    kind: Literal["cup", "glass"] = "cup"
    x: float = Field(0.0, description="position on the tray, tray frame (m; x along the handles)")
    y: float = Field(0.0, description="position on the tray, tray frame (m)")
    radius: float = Field(0.04, gt=0.01, le=0.1, description="outer radius (m)")
    height: float = Field(0.09, gt=0.02, le=0.25, description="height of the rim above the cup's bottom (m)")
    mass: float = Field(0.3, gt=0, le=2.0, description="kg, with its liquid")
    friction: float = Field(0.6, gt=0, le=2.0, description="Coulomb friction against the tray")
    fill: float = Field(0.8, ge=0, le=1.0, description="liquid height / cup height (1: full to the rim)")

    @property
    def fill_height(self) -> float:
        return self.fill * self.height


def check_load(load: list[Cup], tray_model: str) -> None:
    """Raise ValueError naming the item's field when a cup does not fit on the tray."""
    if not load:
        return
    hx, hy, _ = TRAY_INTERIOR.get(tray_model, TRAY_INTERIOR["tray1"])
    for i, c in enumerate(load):
        if abs(c.x) + c.radius > hx + 1e-9:
            raise ValueError(f"load.{i}.x: the cup ({c.radius:.3f} m radius at x {c.x:.3f}) does not fit on "
                             f"{tray_model} (free floor |x| <= {hx:.3f} m)")
        if abs(c.y) + c.radius > hy + 1e-9:
            raise ValueError(f"load.{i}.y: the cup ({c.radius:.3f} m radius at y {c.y:.3f}) does not fit on "
                             f"{tray_model} (free floor |y| <= {hy:.3f} m)")
        for j, d in enumerate(load[:i]):
            if math.hypot(c.x - d.x, c.y - d.y) < c.radius + d.radius:
                raise ValueError(f"load.{i}: the cup overlaps load.{j} on the tray")
