"""The map a navigation trial drives on: the campaign's, the shipped one made by
``waiter map WORLD``, or (if there is none) one built once per process by the mapper."""

from __future__ import annotations

import functools
import os
import re
from pathlib import Path


@functools.lru_cache(maxsize=4)
def _mapped(world_name: str):
    from waiter_cli.config.resolve import load_world
    from waiter_cli.navigation.mapping import build_map

    return build_map(load_world(world_name)).world_frame_grid()  # the map placed in the world frame


def load_nav_map(ref: str, world):
    """The map for navigating ``world``: ``ref`` (a map YAML path), else
    ``scenarios/maps/WORLD.yaml`` (cwd first, then the shipped one), else built once per
    process by the mapper (as ``waiter map WORLD`` would). On a backend that ships the
    driver's input files (dask: workers may be on other machines, in other folders), the
    map the driver found and fingerprinted (``map_files``), never a lookup on the worker."""
    from waiter_cli.navigation.mapio import load_map
    from waiter_cli.paths import data_dirs, shipped_inputs

    shipped = shipped_inputs()
    if shipped is not None:
        path = shipped.get(f"map/{Path(ref).name if ref else world.name + '.yaml'}")
        return _load_shipped(path, shipped) if path is not None else _mapped(world.name)
    if ref:
        return load_map(Path(ref))
    for d in data_dirs("scenarios/maps"):
        if (d / f"{world.name}.yaml").is_file():
            return load_map(d / f"{world.name}.yaml")
    return _mapped(world.name)


def _load_shipped(yaml_path: Path, shipped: dict[str, Path]):
    """Load a shipped map YAML whose image was shipped beside it under ``map/NAME``."""
    from waiter_cli.navigation.mapio import load_map, map_image_path

    image = shipped.get(f"map/{map_image_path(yaml_path).name}")
    if image is not None and map_image_path(yaml_path) != image:  # the YAML names it by another path
        text = re.sub(r"(?m)^image:.*$", f"image: {image.name}", yaml_path.read_text())
        yaml_path, tmp = image.parent / f"_{yaml_path.name}", image.parent / f"_{yaml_path.name}.{os.getpid()}"
        tmp.write_text(text)
        os.replace(tmp, yaml_path)
    return load_map(yaml_path)


def map_files(ref: str, world) -> dict[str, Path]:
    """The files ``load_nav_map`` reads (map YAML and its image), for the fingerprint; {} when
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
    return {f"map/{path.name}": path, f"map/{image.name}": image}
