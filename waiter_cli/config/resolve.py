"""Find scenario and world files by name and resolve them (``extends`` chains) into validated models.

Loading a whole campaign needs the campaign kinds: see :mod:`waiter_cli.campaigns.loading`.
"""

from __future__ import annotations

from pathlib import Path

from waiter_cli.config.loader import deep_merge, read_yaml, validate
from waiter_cli.config.scenario import Scenario
from waiter_cli.config.trays import tray_catalogue
from waiter_cli.config.world import World
from waiter_cli.errors import UserError
from waiter_cli.paths import data_dirs, is_file


def shown(ref: str) -> str:
    """``ref`` for a one-line message: as written, or quoted when it holds a newline etc."""
    return ref if ref.isprintable() else repr(ref)


def find_file(ref: str, folder: str, what: str, relative_to: Path | None = None) -> Path:
    """A path as given, or NAME / NAME.yaml looked up in ``folder`` (cwd first, then the repo)."""
    cand = Path(ref)
    tries = [cand]
    if relative_to is not None and not cand.is_absolute():
        tries.append(relative_to / cand)
    for t in tries:
        if is_file(t):
            return t
    if len(cand.parts) == 1:
        stem = cand.stem if cand.suffix in (".yaml", ".yml") else ref
        for d in data_dirs(folder):
            for name in (f"{stem}.yaml", f"{stem}.yml"):
                if is_file(d / name):
                    return d / name
    known = ", ".join(available(folder)) or "none"
    raise UserError(f"{shown(ref)}: no such {what} (a path, or a name in {folder}/: {known})")


def available(folder: str) -> list[str]:
    names: set[str] = set()
    for d in data_dirs(folder):
        names.update(p.stem for p in d.glob("*.yaml"))
    return sorted(names)


ROBOTS = ("phoebe", "phoebe_thesis")  # phoebe_thesis: the thesis's literal left chain (kinematics/thesis_robot.py)


def load_world(ref: str, relative_to: Path | None = None) -> World:
    path = find_file(ref, "scenarios/worlds", "world", relative_to)
    data, lines = read_yaml(path)
    return validate(World, data, path, lines)


def _scenario_data(ref: str | dict, origin: Path, seen: tuple = ()) -> tuple[dict, Path]:
    """Scenario mapping with its ``extends`` chain merged (base first)."""
    if isinstance(ref, dict):
        data, path, lines = dict(ref), origin, None
    else:
        path = find_file(ref, "scenarios", "scenario", origin.parent)
        if path.resolve() in seen:
            raise UserError(f"{path}: extends: circular reference")
        data, lines = read_yaml(path)
        seen = seen + (path.resolve(),)
    base = data.get("extends")
    if base is not None:
        if not isinstance(base, str):
            raise UserError(f"{path}: extends: expected a scenario name or path")
        base_data, _ = _scenario_data(base, path, seen)
        base_data.pop("name", None)
        base_data.pop("description", None)
        data = deep_merge(base_data, data)
    return data, path


def load_scenario(ref: str | dict, origin: Path, lines: dict | None = None) -> tuple[Scenario, World]:
    """``lines``: for an inline mapping, the line numbers of the campaign file ``origin``
    (the mapping at ``scenario``), so its mistakes name the line as ``scenario.<field>``."""
    data, path = _scenario_data(ref, origin)
    if isinstance(ref, dict) and "name" not in data:
        data["name"] = "inline"
    prefix: tuple = ()
    if not isinstance(ref, dict):
        _, lines = read_yaml(path)
    elif lines is not None:
        prefix = ("scenario",)
    scenario = validate(Scenario, data, path, lines, prefix)
    if scenario.robot.model not in ROBOTS:
        raise UserError(f"{path}: robot.model: unknown robot {scenario.robot.model!r} (known: {', '.join(ROBOTS)})")
    world = load_world(scenario.world, path.parent)
    if scenario.tray is not None:
        trays = tray_catalogue()
        if scenario.tray.model not in trays:
            raise UserError(f"{path}: tray.model: unknown tray {scenario.tray.model!r} "
                            f"(known: {', '.join(sorted(trays)) or 'none'})")
        try:
            world.object(scenario.tray.table)
        except KeyError:
            key = (*prefix, "tray", "table")
            line = f":{lines[key]}" if lines and key in lines else ""
            raise UserError(f"{path}{line}: {'.'.join(key)}: world {world.name!r} has no object "
                            f"{scenario.tray.table!r} (its tables: {', '.join(world.tables()) or 'none'})") from None
    for name, height in scenario.table_heights.items():
        try:
            world = world.with_surface_height(name, height)
        except (KeyError, ValueError) as exc:
            what = f"world {world.name!r} has no table {name!r} (its tables: {', '.join(world.tables())})" \
                if isinstance(exc, KeyError) else str(exc)
            raise UserError(f"{path}: table_heights.{name}: {what}") from None
    if scenario.tray is not None:
        if scenario.tray.table_height is not None:
            try:
                world = world.with_surface_height(scenario.tray.table, scenario.tray.table_height)
            except ValueError as exc:
                raise UserError(f"{path}: tray.table_height: {exc}") from None
    return scenario, world


