"""The world file: floor, walls and furniture as primitive shapes (no meshes needed).

A world is YAML in ``scenarios/worlds/NAME.yaml``. Objects are boxes, cylinders or
tables; a table is a top (box or round) on a column with a foot, described once in
``table_types`` and placed as often as needed. Surfaces named here (``table: tray_table`` in a scenario)
are where scenarios put trays.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from waiter_cli.config.base import Strict

Vec3 = tuple[float, float, float]
RGBA = tuple[float, float, float, float]


class Place(Strict):
    x: float
    y: float
    z: float = 0.0
    yaw: float = 0.0


class Box(Strict):
    name: str
    shape: Literal["box"]
    size: tuple[float, float, float] = Field(description="full extents x, y, z in metres")
    pose: Place
    color: RGBA = (0.6, 0.6, 0.6, 1.0)

    @model_validator(mode="after")
    def _positive(self):
        if min(self.size) <= 0:
            raise ValueError("size: every extent must be > 0")
        return self


class Cylinder(Strict):
    name: str
    shape: Literal["cylinder"]
    radius: float = Field(gt=0)
    height: float = Field(gt=0)
    pose: Place
    color: RGBA = (0.6, 0.6, 0.6, 1.0)


class TableType(Strict):
    top: Literal["box", "round"] = "box"
    top_size: tuple[float, float] = Field(description="x, y extents of the top (diameter twice for round)")
    top_thickness: float = Field(0.04, gt=0)
    height: float = Field(gt=0, description="height of the table surface above the floor")
    column: tuple[float, float] = (0.042, 0.042)
    foot: tuple[float, float, float] = (0.56, 0.56, 0.03)
    color: RGBA = (0.55, 0.35, 0.2, 1.0)

    @model_validator(mode="after")
    def _sizes(self):
        if min(self.top_size) <= 0 or min(self.column) <= 0 or min(self.foot) <= 0:
            raise ValueError("table sizes must be > 0")
        if self.height <= self.top_thickness + self.foot[2]:
            raise ValueError("height must exceed the top thickness plus the foot height")
        return self


class Table(Strict):
    name: str
    shape: Literal["table"]
    type: str
    pose: Place


WorldObject = Box | Cylinder | Table


class Walls(Strict):
    thickness: float = Field(0.1, gt=0)
    height: float = Field(1.2, gt=0)
    color: RGBA = (0.85, 0.85, 0.8, 1.0)


class Bounds(Strict):
    x: tuple[float, float]
    y: tuple[float, float]

    @model_validator(mode="after")
    def _ordered(self):
        if self.x[0] >= self.x[1] or self.y[0] >= self.y[1]:
            raise ValueError("bounds: expected [min, max] with min < max")
        return self


class World(Strict):
    name: str
    description: str = ""
    interior: Bounds = Field(description="the free interior; walls are built around it")
    walls: Walls | None = Walls()
    table_types: dict[str, TableType] = {}
    objects: list[WorldObject] = Field(default_factory=list)

    @model_validator(mode="after")
    def _refs(self):
        names = set()
        for obj in self.objects:
            if obj.name in names:
                raise ValueError(f"objects: duplicate name {obj.name!r}")
            names.add(obj.name)
            if isinstance(obj, Table) and obj.type not in self.table_types:
                known = ", ".join(sorted(self.table_types)) or "none defined"
                raise ValueError(f"objects: table {obj.name!r} has unknown type {obj.type!r} (known: {known})")
        return self

    def object(self, name: str) -> WorldObject:
        for obj in self.objects:
            if obj.name == name:
                return obj
        raise KeyError(name)

    def tables(self) -> list[str]:
        """The names of the world's tables (``shape: table``), in file order."""
        return [o.name for o in self.objects if isinstance(o, Table)]

    def with_surface_height(self, name: str, height: float) -> "World":
        """A copy of this world in which table ``name`` has its surface at ``height`` (its own
        table type ``<type>@<height>``; other tables of the type keep theirs). Boxes and
        cylinders cannot be changed so."""
        obj = self.object(name)
        if not isinstance(obj, Table):
            raise ValueError(f"{name!r} is not a table: only a table's height can be changed")
        tt = self.table_types[obj.type].model_copy(update={"height": height - obj.pose.z})
        TableType.model_validate(tt.model_dump())  # the top and the foot must still fit
        key = f"{obj.type}@{height:.3f}"
        objects = [o.model_copy(update={"type": key}) if o.name == name else o for o in self.objects]
        return self.model_copy(update={"table_types": {**self.table_types, key: tt}, "objects": objects})

    def surface_height(self, name: str) -> float:
        """Height of the top surface of a table or box (where a tray is put)."""
        obj = self.object(name)
        if isinstance(obj, Table):
            return obj.pose.z + self.table_types[obj.type].height
        if isinstance(obj, Box):
            return obj.pose.z + obj.size[2] / 2
        return obj.pose.z + obj.height / 2
