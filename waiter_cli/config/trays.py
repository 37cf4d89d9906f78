"""The typed tray catalogue: ``robot_models/trays.yaml``, one :class:`TrayModel` per tray.

A new tray is its URDF beside the catalogue plus one entry here (no Python unless it has a
new handle style). Points are in the tray frame: origin at the centre of the bottom face of
the base plate, x along the long axis (handles at +x and -x), z up. See the comments in
``trays.yaml`` for what each point means.
"""

from __future__ import annotations

import functools
from typing import Literal

from pydantic import Field

from waiter_cli.config.base import Strict
from waiter_cli.config.loader import read_yaml, validate
from waiter_cli.errors import UserError
from waiter_cli.paths import robot_models_dir

Vec3 = tuple[float, float, float]
HandleStyle = Literal["tab", "bridge"]


class EndPoints(Strict):
    """One point per tray end."""

    plus_x: Vec3
    minus_x: Vec3

    def items(self) -> tuple[tuple[str, Vec3], ...]:
        return (("plus_x", self.plus_x), ("minus_x", self.minus_x))


class TrayModel(Strict):
    name: str
    urdf: str = Field(description="file name relative to robot_models/")
    mass: float = Field(gt=0, description="kg")
    handle_style: HandleStyle = Field(description="tab: flat tab with an end lip; bridge: bar raised on two posts")
    handle_width: float = Field(gt=0, description="the handle dimension the fingers close on (m)")
    handle_size: Vec3 = Field(description="full box size of the grasped part (m)")
    handles: EndPoints = Field(description="outermost point of each handle (what perception targets)")
    grasp: EndPoints = Field(description="where the centre between the closed fingers should be")
    grasp_slide: float = Field(0.0, ge=0, description=(
        "how far the centre between the fingers may move from `grasp` along the tray's long axis, either way, "
        "with both fingers still on the free part of the handle (m; 0: the handle allows no slide)"))

    @property
    def urdf_path(self):
        return robot_models_dir() / self.urdf


def catalogue_path():
    return robot_models_dir() / "trays.yaml"


@functools.cache
def tray_catalogue() -> dict[str, TrayModel]:
    """Every tray of the catalogue, validated (parsed once per process; models are immutable by use)."""
    path = catalogue_path()
    if not path.exists():
        return {}
    data, lines = read_yaml(path)
    out = {}
    for name, entry in data.items():
        if not isinstance(entry, dict):
            raise UserError(f"{path}:{lines.get((name,), '')}: {name}: expected a mapping of tray fields")
        out[name] = validate(TrayModel, {"name": name, **entry}, path, lines, (name,))
    return out
