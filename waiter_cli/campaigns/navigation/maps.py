"""The map a navigation trial drives on: the campaign's, the shipped one made by
``waiter map WORLD``, or (if there is none) one built once per process by the mapper; with
its frame (:class:`waiter_cli.navigation.mapframe.MapFrame`, from ``WORLD.json`` beside the
map YAML: the map's registration to the world, for scoring and for placing the world's poses
on the map)."""

from __future__ import annotations

import functools
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class NavMap:
    grid: Any   # OccupancyGrid, map frame
    frame: Any  # MapFrame: where the map frame lies in the world
    surface: Any = None  # (N, 2) the mapper's surface points (map frame) for the fine ICP, or None


def surface_path(yaml_path: Path) -> Path:
    """``WORLD.points.npy`` beside ``WORLD.yaml``: the surface points ``waiter map`` wrote."""
    return Path(yaml_path).with_suffix(".points.npy")


def _surface(path: Path | None):
    import numpy as np

    if path is None or not Path(path).is_file():
        return None
    try:
        pts = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: not a surface point file written by 'waiter map' ({exc})") from None
    if pts.ndim != 2 or pts.shape[1] != 2 or not np.isfinite(pts).all():
        raise ValueError(f"{path}: expected an (N, 2) array of finite map-frame points, got shape {pts.shape}")
    return pts.astype(float)


def registration_path(yaml_path: Path) -> Path:
    """``WORLD.json`` beside ``WORLD.yaml``: the registration ``waiter map`` wrote."""
    return Path(yaml_path).with_suffix(".json")


@functools.lru_cache(maxsize=4)
def _mapped(world_name: str) -> NavMap:
    from waiter_cli.config.resolve import load_world
    from waiter_cli.navigation.mapframe import MapFrame
    from waiter_cli.navigation.mapping import build_map

    res = build_map(load_world(world_name))
    return NavMap(res.grid, MapFrame.from_summary(res.scores), res.explored.points)


def _from_files(yaml_path: Path, json_path: Path | None, points_path: Path | None) -> NavMap:
    from waiter_cli.navigation.mapframe import MapFrame
    from waiter_cli.navigation.mapio import load_map

    return NavMap(load_map(yaml_path), MapFrame.load(json_path), _surface(points_path))


def load_nav_map(ref: str, world) -> NavMap:
    """The map for navigating ``world``: ``ref`` (a map YAML path), else
    ``scenarios/maps/WORLD.yaml`` (cwd first, then the shipped one), else built once per
    process by the mapper (as ``waiter map WORLD`` would). On a backend that ships the
    driver's input files (dask: workers may be on other machines, in other folders), the
    map the driver found and fingerprinted (``map_files``), never a lookup on the worker."""
    from waiter_cli.paths import data_dirs, shipped_inputs

    shipped = shipped_inputs()
    if shipped is not None:
        name = Path(ref).name if ref else world.name + ".yaml"
        path = shipped.get(f"map/{name}")
        if path is None:
            return _mapped(world.name)
        stem = Path(name).stem
        return _load_shipped(path, shipped, shipped.get(f"map/{stem}.json"), shipped.get(f"map/{stem}.points.npy"))
    if ref:
        return _from_files(Path(ref), registration_path(Path(ref)), surface_path(Path(ref)))
    for d in data_dirs("scenarios/maps"):
        y = d / f"{world.name}.yaml"
        if y.is_file():
            return _from_files(y, registration_path(y), surface_path(y))
    return _mapped(world.name)


def _load_shipped(yaml_path: Path, shipped: dict[str, Path], json_path: Path | None,
                  points_path: Path | None) -> NavMap:
    """Load a shipped map YAML whose image was shipped beside it under ``map/NAME``."""
    from waiter_cli.navigation.mapio import map_image_path

    image = shipped.get(f"map/{map_image_path(yaml_path).name}")
    if image is not None and map_image_path(yaml_path) != image:  # the YAML names it by another path
        text = re.sub(r"(?m)^image:.*$", f"image: {image.name}", yaml_path.read_text())
        yaml_path, tmp = image.parent / f"_{yaml_path.name}", image.parent / f"_{yaml_path.name}.{os.getpid()}"
        tmp.write_text(text)
        os.replace(tmp, yaml_path)
    return _from_files(yaml_path, json_path, points_path)


def map_files(ref: str, world) -> dict[str, Path]:
    """The files ``load_nav_map`` reads (map YAML, its image and its registration if there is
    one), for the fingerprint; {} when
    no map file exists (the mapper builds one). A named map that is not there or does not
    name its image raises ValueError (bad input)."""
    from waiter_cli.navigation.mapio import map_image_path
    from waiter_cli.paths import data_dirs, is_file

    path = Path(ref) if ref else None
    if path is None:
        for d in data_dirs("scenarios/maps"):
            if is_file(d / f"{world.name}.yaml"):
                path = d / f"{world.name}.yaml"
                break
        if path is None:
            return {}
    elif not is_file(path):
        raise ValueError(f"map: no such map file {ref!r}")
    try:
        image = map_image_path(path)
    except (OSError, ValueError) as exc:
        raise ValueError(f"map: {exc}") from None
    out = {f"map/{path.name}": path, f"map/{image.name}": image}
    reg = registration_path(path)
    if is_file(reg):
        from waiter_cli.navigation.mapframe import MapFrame

        try:
            MapFrame.load(reg)  # checked here, at load: a broken registration is bad input
        except ValueError as exc:
            raise ValueError(f"map: {exc}") from None
        out[f"map/{reg.name}"] = reg
    pts = surface_path(path)
    if is_file(pts):
        try:
            _surface(pts)
        except ValueError as exc:
            raise ValueError(f"map: {exc}") from None
        out[f"map/{pts.name}"] = pts
    return out
