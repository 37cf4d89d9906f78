"""Loading a campaign file: validate it, resolve its scenarios, build the kind's parameters.

This is the one place that needs both the config models and the registered kinds (so it
lives here, not in ``config/``, which stays a leaf). A sweep's variants (``config/sweep.py``
expands the ``sweep:`` mapping) are built here too, each exactly as a campaign file would be. ``validate_any`` tells campaign,
scenario, world and map files apart for ``waiter validate``.
"""

from __future__ import annotations

import sys
from pathlib import Path

from pydantic import ValidationError

from waiter_cli.campaigns.base import ParamError
from waiter_cli.campaigns.configurations import own_configurations
from waiter_cli.campaigns.registry import get_kind, kind_names
from waiter_cli.config.campaign import Campaign, parse_expectations
from waiter_cli.config.loader import format_validation_error, read_yaml, validate
from waiter_cli.config.resolve import find_file, load_scenario, load_world
from waiter_cli.config.resolved import Resolved, file_digest, scenario_key
from waiter_cli.config.scenario import Scenario
from waiter_cli.config.sweep import (LoadedSweep, Point, SweepSpec, apply_point, coupled_warnings, find_point,
                                    parse_sweep, variant_lines)
from waiter_cli.config.trays import tray_catalogue
from waiter_cli.config.world import World
from waiter_cli.errors import UserError
from waiter_cli.paths import is_file, robot_models_dir


def load_campaign(ref: str, *, trials: int | None = None, seed: int | None = None,
                  profile: str | None = None, expect: list[str] | None = None,
                  variant: str | None = None) -> Resolved:
    """``expect``: expectations added to the file's (e.g. from ``--expect``). A sweep (a file
    with ``sweep:``) needs ``variant``, the name of one of its variants (see :func:`load_sweep`)."""
    path = find_file(ref, "campaigns", "campaign")
    data, lines = read_yaml(path)
    overrides = {"trials": trials, "seed": seed, "profile": profile, "expect": expect}
    if "sweep" in data:
        spec = parse_sweep(data["sweep"], path, lines)
        if variant is None:
            raise UserError(f"{path}: a sweep of {spec.size()} variants: run them all with waiter run campaign, "
                            f"or one with --variant NAME (e.g. {spec.points()[0].name})")
        return _variant(path, data, lines, spec, find_point(spec, variant, path), overrides)
    if variant is not None:
        raise UserError(f"--variant {variant}: {path} is not a sweep (it has no sweep:)")
    return _build(path, data, lines, **overrides)


def load_sweep(ref: str, *, trials: int | None = None, seed: int | None = None, profile: str | None = None,
               expect: list[str] | None = None) -> LoadedSweep | None:
    """Every variant of the sweep in campaign file ``ref``, each validated like a campaign
    (a mistake is one line naming the file and the line of the sweep entry); None when the
    file has no ``sweep:``. ``trials``, ``seed``, ``profile``, ``expect`` apply to every variant."""
    path = find_file(ref, "campaigns", "campaign")
    data, lines = read_yaml(path)
    if "sweep" not in data:
        return None
    spec = parse_sweep(data["sweep"], path, lines)
    overrides = {"trials": trials, "seed": seed, "profile": profile, "expect": expect}
    variants = [_variant(path, data, lines, spec, point, overrides) for point in spec.points()]
    warnings = coupled_warnings(spec, get_kind(variants[0].campaign.kind).coupled, path)
    return LoadedSweep(path, variants[0].variant["sweep"], spec, variants, warnings)


def _variant(path: Path, data: dict, lines: dict, spec: SweepSpec, point: Point, overrides: dict) -> Resolved:
    for opt in ("profile", "seed"):
        if overrides[opt] is not None and opt in point.values:
            raise UserError(f"--{opt}: the sweep in {path} varies {opt}; leave --{opt} out")
    try:
        vdata = apply_point({k: v for k, v in data.items() if k != "sweep"}, spec, point)
    except ValueError as exc:
        raise UserError(f"{path}:{spec.line or ''}: sweep: {exc}") from None
    try:
        resolved = _build(path, vdata, variant_lines(lines, spec, point), **overrides)
    except UserError as exc:  # e.g. a swept scenario name that does not exist: say where it came from
        msg = str(exc)
        if msg.startswith(("--", str(path))):
            raise
        raise UserError(f"{path}:{spec.line or ''}: sweep: variant {point.name}: {msg}") from None
    base = resolved.campaign.name
    resolved.campaign = resolved.campaign.model_copy(update={"name": f"{base}/{point.name}"})
    resolved.variant = {"sweep": base, "variant": point.name, "values": dict(point.values)}
    return resolved


def _build(path: Path, data: dict, lines: dict, trials: int | None = None, seed: int | None = None,
           profile: str | None = None, expect: list[str] | None = None) -> Resolved:
    if "expect" in data:  # one line naming file:line: expect[i] (pydantic would say expect.0)
        data = {**data, "expect": parse_expectations(
            data["expect"], lambda i: f"{path}:{lines.get(('expect',) if i is None else ('expect', i), '')}: "
                                      + ("expect" if i is None else f"expect[{i}]"))}
    campaign = validate(Campaign, data, path, lines)
    if expect:
        extra = parse_expectations(list(expect), lambda i: f"--expect {expect[i]!r}" if i is not None else "--expect")
        campaign = campaign.model_copy(update={"expect": [*campaign.expect, *extra]})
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
    scenario, world = load_scenario(campaign.scenario, path, lines)
    loaded: dict[str, tuple[Scenario, World]] = {}

    def load(ref: str | dict) -> tuple[Scenario, World]:
        """Scenarios a kind needs besides the main one (e.g. one per configuration); resolved
        relative to the campaign file, recorded in Resolved.scenarios and the fingerprint."""
        key = scenario_key(ref)
        if key not in loaded:
            loaded[key] = load_scenario(ref, path)
        return loaded[key]

    overrides = campaign.params
    if kind.default_scenario is not None:  # a kind of configurations: the campaign's own, unless it is the default
        ref = campaign.scenario if "scenario" in data else None
        overrides = own_configurations(overrides, ref, scenario.name, _is_scenario(ref, kind.default_scenario, path))
    try:
        params = kind.make_params(prof, overrides, scenario, load)
    except ValidationError as exc:
        raise UserError(format_validation_error(exc, path, lines, ("params",))) from None
    except ParamError as exc:
        probe = exc.loc  # the line of the field, else of the nearest mapping holding it
        while probe and probe not in lines:
            probe = probe[:-1]
        where = f"{path}:{lines[probe]}" if probe in lines else str(path)
        raise UserError(f"{where}: {'.'.join(map(str, exc.loc))}: {exc}") from None
    except ValueError as exc:
        raise UserError(f"{path}: params: {exc}") from None
    resolved = Resolved(path, campaign, scenario, world, params, loaded,
                        file_trials=data.get("trials") if isinstance(data.get("trials"), int) else None)
    try:
        kind_files = kind.input_files(params, resolved)
    except ValueError as exc:
        raise UserError(f"{path}: params: {exc}") from None
    resolved.inputs = input_digests(resolved, kind_files)
    return resolved


def _is_scenario(ref: str | dict | None, name: str, origin: Path) -> bool:
    """Whether the campaign's scenario ``ref`` (None: it names none) is scenario ``name``
    (the same file, however it is spelt)."""
    if ref is None:
        return True
    if isinstance(ref, dict):
        return False
    return find_file(ref, "scenarios", "scenario", origin.parent).resolve() == \
        find_file(name, "scenarios", "scenario", origin.parent).resolve()


def input_digests(resolved: Resolved, kind_files: dict[str, Path]) -> dict[str, str]:
    """Digests of the files a trial reads besides the YAML: the robot model, the URDF of
    every tray used, and what the kind names (e.g. the navigation map and its image)."""
    files = {f"robot_models/{s.robot.model}.urdf": robot_models_dir() / f"{s.robot.model}.urdf"
             for s in resolved.all_scenarios()}
    cat = tray_catalogue()
    for s in resolved.all_scenarios():
        if s.tray is not None:
            files[f"robot_models/{cat[s.tray.model].urdf}"] = cat[s.tray.model].urdf_path
    files.update(kind_files)
    out = {}
    for label, p in files.items():
        out[label] = file_digest(p) if is_file(p) else "missing"
    return out


def validate_any(path: Path) -> str:
    """Validate a campaign, scenario or world file (told apart by their keys); returns which."""
    data, _ = read_yaml(Path(path))
    if "kind" in data:
        if "sweep" in data:
            loaded = load_sweep(str(path))
            for line in loaded.warnings:  # on stderr; the file is valid
                print(line, file=sys.stderr)
            return f"sweep of {len(loaded.variants)} campaign variants"
        load_campaign(str(path))
        return "campaign"
    if "image" in data and "resolution" in data:  # a ROS map_server map (from waiter map)
        from waiter_cli.navigation.mapio import load_map

        try:
            load_map(Path(path))
        except (OSError, ValueError, KeyError, TypeError, IndexError) as exc:  # what its parsers raise
            what = " ".join(str(exc).splitlines()) or type(exc).__name__
            raise UserError(f"{path}: not a readable map_server map: {what}") from None
        return "map"
    if "interior" in data or "table_types" in data or "objects" in data:
        load_world(str(path))
        return "world"
    load_scenario(str(path), Path(path))
    return "scenario"
