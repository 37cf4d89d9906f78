"""Find and resolve campaign, scenario and world files into validated models."""

from __future__ import annotations

import copy
import functools
import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from waiter_cli.config.campaign import Campaign
from waiter_cli.config.loader import deep_merge, format_validation_error, read_yaml, validate
from waiter_cli.config.scenario import Scenario
from waiter_cli.config.world import World
from waiter_cli.errors import UserError
from waiter_cli.paths import data_dirs, robot_models_dir


def find_file(ref: str, folder: str, what: str, relative_to: Path | None = None) -> Path:
    """A path as given, or NAME / NAME.yaml looked up in ``folder`` (cwd first, then the repo)."""
    cand = Path(ref)
    tries = [cand]
    if relative_to is not None and not cand.is_absolute():
        tries.append(relative_to / cand)
    for t in tries:
        if t.is_file():
            return t
    if len(cand.parts) == 1:
        stem = cand.stem if cand.suffix in (".yaml", ".yml") else ref
        for d in data_dirs(folder):
            for name in (f"{stem}.yaml", f"{stem}.yml"):
                if (d / name).is_file():
                    return d / name
    known = ", ".join(available(folder)) or "none"
    raise UserError(f"{ref}: no such {what} (a path, or a name in {folder}/: {known})")


def available(folder: str) -> list[str]:
    names: set[str] = set()
    for d in data_dirs(folder):
        names.update(p.stem for p in d.glob("*.yaml"))
    return sorted(names)


def tray_catalogue() -> dict[str, dict]:
    """robot_models/trays.yaml (parsed once per process; callers get their own copy)."""
    return copy.deepcopy(_tray_catalogue())


@functools.cache
def _tray_catalogue() -> dict[str, dict]:
    path = robot_models_dir() / "trays.yaml"
    if not path.exists():
        return {}
    return yaml.safe_load(path.read_text()) or {}


ROBOTS = ("phoebe",)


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


def load_scenario(ref: str | dict, origin: Path) -> tuple[Scenario, World]:
    data, path = _scenario_data(ref, origin)
    if isinstance(ref, dict) and "name" not in data:
        data["name"] = "inline"
    if not isinstance(ref, dict):
        _, lines = read_yaml(path)
    else:
        lines = None
    scenario = validate(Scenario, data, path, lines)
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
            raise UserError(f"{path}: tray.table: world {world.name!r} has no object {scenario.tray.table!r}") from None
    return scenario, world


@dataclass
class Resolved:
    """Everything a trial needs, validated; picklable so workers receive it whole."""

    source: Path
    campaign: Campaign
    scenario: Scenario
    world: World
    params: BaseModel
    scenarios: dict[str, tuple[Scenario, World]] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        from waiter_cli import __version__

        d = {
            "waiter_version": __version__,
            "campaign": self.campaign.model_dump(mode="json"),
            "params": self.params.model_dump(mode="json"),
            "scenario": self.scenario.model_dump(mode="json"),
            "world": self.world.model_dump(mode="json"),
        }
        if self.scenarios:
            d["scenarios"] = {k: {"scenario": s.model_dump(mode="json"), "world": w.model_dump(mode="json")}
                              for k, (s, w) in sorted(self.scenarios.items())}
        return d

    def scenario_for(self, ref: str | dict) -> tuple[Scenario, World]:
        """A scenario the kind asked for at load time (see load_campaign's ``load``)."""
        try:
            return self.scenarios[scenario_key(ref)]
        except KeyError:
            raise KeyError(f"scenario {ref!r} was not resolved when the campaign was loaded") from None


    def fingerprint(self) -> str:
        """Hash of what decides the trials' rows (trials count and timeout excluded)."""
        d = self.as_dict()
        d.pop("waiter_version")
        for key in ("trials", "trial_timeout_s", "keep_artifacts", "description"):
            d["campaign"].pop(key, None)
        blob = json.dumps(d, sort_keys=True).encode()
        return hashlib.sha256(blob).hexdigest()[:16]


def scenario_key(ref: str | dict) -> str:
    return ref if isinstance(ref, str) else json.dumps(ref, sort_keys=True)


def load_campaign(ref: str, *, trials: int | None = None, seed: int | None = None,
                  profile: str | None = None) -> Resolved:
    from waiter_cli.campaigns.registry import get_kind, kind_names

    path = find_file(ref, "campaigns", "campaign")
    data, lines = read_yaml(path)
    campaign = validate(Campaign, data, path, lines)
    updates = {k: v for k, v in (("trials", trials), ("seed", seed), ("profile", profile)) if v is not None}
    if "trials" in updates and updates["trials"] < 1:
        raise UserError(f"--trials: expected an integer >= 1, got {trials}")
    if "seed" in updates and updates["seed"] < 0:
        raise UserError(f"--seed: expected an integer >= 0, got {seed}")
    campaign = campaign.model_copy(update=updates)
    if campaign.kind not in kind_names():
        line = lines.get(("kind",))
        raise UserError(f"{path}:{line}: kind: unknown campaign kind {campaign.kind!r} "
                        f"(known: {', '.join(kind_names())})")
    kind = get_kind(campaign.kind)
    prof = campaign.profile or kind.default_profile
    if prof not in kind.profiles:
        where = "--profile" if profile else f"{path}:{lines.get(('profile',), '')}: profile"
        raise UserError(f"{where}: unknown profile {prof!r} for kind {campaign.kind} "
                        f"(known: {', '.join(kind.profiles)})")
    update = {"profile": prof}
    if profile is not None and profile != (data.get("profile") or kind.default_profile):
        update["name"] = f"{campaign.name}-{profile}"  # its own results folder
    campaign = campaign.model_copy(update=update)
    scenario, world = load_scenario(campaign.scenario, path)
    loaded: dict[str, tuple[Scenario, World]] = {}

    def load(ref: str | dict) -> tuple[Scenario, World]:
        """Scenarios a kind needs besides the main one (e.g. one per configuration); resolved
        relative to the campaign file, recorded in Resolved.scenarios and the fingerprint."""
        key = scenario_key(ref)
        if key not in loaded:
            loaded[key] = load_scenario(ref, path)
        return loaded[key]

    try:
        params = kind.make_params(prof, campaign.params, scenario, load)
    except ValidationError as exc:
        raise UserError(format_validation_error(exc, path, lines, ("params",))) from None
    except ValueError as exc:
        raise UserError(f"{path}: params: {exc}") from None
    return Resolved(path, campaign, scenario, world, params, loaded)


def validate_any(path: Path) -> str:
    """Validate a campaign, scenario or world file (told apart by their keys); returns which."""
    data, _ = read_yaml(Path(path))
    if "kind" in data:
        load_campaign(str(path))
        return "campaign"
    if "image" in data and "resolution" in data:  # a ROS map_server map (from waiter map)
        from waiter_cli.navigation.mapio import load_map

        try:
            load_map(Path(path))
        except (OSError, ValueError, KeyError) as exc:
            raise UserError(f"{path}: not a readable map_server map: {exc}") from None
        return "map"
    if "interior" in data or "table_types" in data or "objects" in data:
        load_world(str(path))
        return "world"
    load_scenario(str(path), Path(path))
    return "scenario"
