"""The map a navigation trial drives on: the campaign's, the shipped one made by
``waiter map WORLD``, or (if there is none) one built once per process by the mapper."""

from __future__ import annotations

import functools
from pathlib import Path


@functools.lru_cache(maxsize=4)
def _mapped(world_name: str):
    from waiter_cli.config.resolve import load_world
    from waiter_cli.navigation.mapping import build_map

    return build_map(load_world(world_name)).grid


def load_nav_map(ref: str, world):
    """The map for navigating ``world``: ``ref`` (a map YAML path), else
    ``scenarios/maps/WORLD.yaml`` (cwd first, then the repository), else built once per
    process by the mapper (as ``waiter map WORLD`` would)."""
    from waiter_cli.navigation.mapio import load_map
    from waiter_cli.paths import data_dirs

    if ref:
        return load_map(Path(ref))
    for d in data_dirs("scenarios/maps"):
        if (d / f"{world.name}.yaml").is_file():
            return load_map(d / f"{world.name}.yaml")
    return _mapped(world.name)


def map_files(ref: str, world) -> dict[str, Path]:
    """The files ``load_nav_map`` reads (map YAML and its image), for the fingerprint."""
    from waiter_cli.navigation.mapio import map_image_path
    from waiter_cli.paths import data_dirs

    path = Path(ref) if ref else None
    if path is None:
        for d in data_dirs("scenarios/maps"):
            if (d / f"{world.name}.yaml").is_file():
                path = d / f"{world.name}.yaml"
                break
    if path is None or not path.is_file():
        return {}
    return {f"map/{path.name}": path, f"map/{map_image_path(path).name}": map_image_path(path)}
