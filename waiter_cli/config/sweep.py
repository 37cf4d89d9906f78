"""Parameter sweeps: a campaign's ``sweep:`` mapping expanded into variants.

A sweep maps dotted keys into the campaign (``params.planner.name``, ``profile``,
``scenario.sensors.camera.noise.scale``) to lists of values; every point of the Cartesian
product of those lists is a *variant*: the campaign with those values set, validated like a
normal campaign, with its own results folder ``<out>/<name>/<variant>/``. ``zip:`` lists
keys that vary together (lists of the same length, taken element by element, not crossed):
``zip: [a, b]`` is one such group, ``zip: [[a, b], [c, d]]`` two.

Sweepable: ``params`` and any ``params.<key>...`` (into the kind's parameters),
``scenario`` (a name, path or inline mapping) and ``scenario.<key>...`` (set in the scenario:
a named scenario becomes an inline ``{extends: NAME, ...}``), ``profile`` and ``seed``. Not:
``name``, ``kind``, ``trials`` (nor the other fields that do not change what a trial does).

Variant names (the folder): ``short=value`` per key, joined by ``,`` in the order the keys
are written (a zip group at the place of its first key). ``short`` is the key's last dotted
part, or as many trailing parts as make it unique among the sweep's keys (``planner.name``
beside ``nav.name``). Values: numbers as Python writes them shortest (``1.0`` -> ``1``,
``0.35``, ``1e-05``), booleans ``true``/``false``, null ``null``, strings as written, lists of
scalars joined by ``+``, mappings by their ``name`` or else ``h`` + 8 hex digits of their
content; any character outside ``A-Z a-z 0-9 . _ + -`` becomes ``_``. Names longer than
``MAX_NAME`` characters are cut and end in ``~`` + 8 hex digits.

This module is pure (no kinds, no files): ``campaigns.loading`` builds the variants.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from waiter_cli.errors import UserError

Lines = dict[tuple, int]
SWEEPABLE = "params, params.<key>..., scenario, scenario.<key>..., profile, seed"
WITH_SUBKEYS = ("params", "scenario")
WHOLE_ONLY = ("profile", "seed")
NOT_SWEEPABLE = ("name", "kind", "trials", "description", "trial_timeout_s", "keep_artifacts", "expect", "sweep")
MAX_VARIANTS = 1000
MAX_NAME = 120
_UNSAFE = re.compile(r"[^A-Za-z0-9._+-]")


@dataclass(frozen=True)
class Axis:
    """One swept key: its values and where the file wrote them."""

    key: str
    values: list
    line: int | None = None  # the key's line
    value_lines: tuple = ()  # each value's line
    short: str = ""

    @property
    def parts(self) -> tuple[str, ...]:
        return tuple(self.key.split("."))


@dataclass(frozen=True)
class Point:
    """One variant: its folder name and the value of every key (key -> (value, value index))."""

    name: str
    values: dict[str, Any]
    index: dict[str, int] = field(default_factory=dict)


@dataclass
class SweepSpec:
    axes: list[Axis]
    groups: list[list[int]]  # axis indices varying together, in the order the product takes them
    line: int | None = None  # the ``sweep:`` line

    def axis(self, key: str) -> Axis:
        return next(a for a in self.axes if a.key == key)

    def size(self) -> int:
        return math.prod(len(self.axes[g[0]].values) for g in self.groups)

    def points(self) -> list[Point]:
        """Every variant, the first group varying slowest (as itertools.product)."""
        out = []
        for combo in itertools.product(*(range(len(self.axes[g[0]].values)) for g in self.groups)):
            chosen = {}
            for g, j in zip(self.groups, combo):
                for a in g:
                    chosen[a] = j
            values = {self.axes[a].key: self.axes[a].values[chosen[a]] for a in range(len(self.axes))}
            index = {self.axes[a].key: chosen[a] for a in range(len(self.axes))}
            name = ",".join(f"{a.short}={value_text(values[a.key])}" for a in self.axes)
            out.append(Point(shorten(name), values, index))
        return out

    def as_dict(self) -> dict:
        return {"axes": [{"key": a.key, "name": a.short, "values": a.values} for a in self.axes],
                "zip": [[self.axes[a].key for a in g] for g in self.groups if len(g) > 1]}


def value_text(v: Any) -> str:
    """A value as it appears in a variant name (see the module docstring)."""
    if isinstance(v, bool) or v is None:
        text = {True: "true", False: "false", None: "null"}[v]
    elif isinstance(v, int):
        text = str(v)
    elif isinstance(v, float):
        text = repr(v)
        if text.endswith(".0"):
            text = text[:-2]
    elif isinstance(v, str):
        text = v or "empty"
    elif isinstance(v, list) and all(isinstance(x, (str, int, float, bool)) or x is None for x in v):
        text = "+".join(value_text(x) for x in v) or "empty"
    elif isinstance(v, dict) and isinstance(v.get("name"), str) and v["name"]:
        text = v["name"]
    else:
        text = "h" + _digest(v)
    return _UNSAFE.sub("_", text)


def _canonical(v: Any) -> str:
    try:
        return json.dumps(v, sort_keys=True, default=str)
    except (TypeError, ValueError):  # e.g. a mapping with keys of mixed types
        return repr(v)


def _digest(v: Any) -> str:
    return hashlib.sha256(_canonical(v).encode()).hexdigest()[:8]


def shorten(name: str) -> str:
    return name if len(name) <= MAX_NAME else f"{name[:MAX_NAME - 9]}~{_digest(name)}"


def short_names(keys: list[str]) -> dict[str, str]:
    """Each key's shortest unique trailing part(s): ``params.planner.name`` -> ``name``, or
    ``planner.name`` when ``params.nav.name`` is swept too."""
    split = {k: k.split(".") for k in keys}

    def suffix(k: str, n: int) -> str:
        return ".".join(split[k][-n:])

    out = {}
    for k in keys:
        n = 1
        while n < len(split[k]) and any(suffix(o, n) == suffix(k, n) for o in keys if o != k):
            n += 1
        out[k] = suffix(k, n)
    return out


def _check_key(key: Any, where: str) -> str:
    if not isinstance(key, str):
        raise UserError(f"{where}: expected a dotted field name like params.planner.name as a key, got {key!r}")
    parts = key.split(".")
    if any(not p.strip() for p in parts):
        raise UserError(f"{where}: {key!r}: expected a dotted field name like params.planner.name (empty part)")
    root = parts[0]
    if root in NOT_SWEEPABLE:
        what = "cannot be swept" if key == root else f"{root} cannot be swept"
        raise UserError(f"{where}: {key}: {what} (sweepable: {SWEEPABLE})")
    if root in WHOLE_ONLY and len(parts) > 1:
        raise UserError(f"{where}: {key}: {root} has no sub-keys (sweepable: {SWEEPABLE})")
    if root not in WITH_SUBKEYS + WHOLE_ONLY:
        raise UserError(f"{where}: {key}: no campaign field {root!r} (sweepable: {SWEEPABLE})")
    return key


def _zip_groups(raw: Any, keys: list[str], where: str) -> list[list[str]]:
    if not isinstance(raw, list) or not raw:
        raise UserError(f"{where}: expected a list of swept keys that vary together (or a list of such lists), "
                        f"got {raw!r}")
    groups = [raw] if all(isinstance(k, str) for k in raw) else raw
    seen: set[str] = set()
    for g in groups:
        if not isinstance(g, list) or not g or not all(isinstance(k, str) for k in g):
            raise UserError(f"{where}: expected a list of swept keys that vary together (or a list of such lists), "
                            f"got {g!r}")
        for k in g:
            if k not in keys:
                raise UserError(f"{where}: {k} is not a key of this sweep (keys: {', '.join(keys)})")
            if k in seen:
                raise UserError(f"{where}: {k} is listed twice")
            seen.add(k)
    return groups


def parse_sweep(raw: Any, path: Path | str, lines: Lines) -> SweepSpec:
    """The ``sweep:`` mapping of campaign file ``path``, checked; one-line UserError naming the
    file, the line and the problem otherwise."""
    def at(*loc) -> str:
        probe = ("sweep", *loc)
        while probe and probe not in lines:
            probe = probe[:-1]
        return f"{path}:{lines[probe]}" if probe else str(path)

    if not isinstance(raw, dict) or not raw:
        raise UserError(f"{at()}: sweep: expected a mapping of dotted keys to lists of values, e.g. "
                        f"'params.planner.name: [RRTConnect, PRMstar]', got {raw!r}"[:400])
    axes_raw = {k: v for k, v in raw.items() if k != "zip"}
    if not axes_raw:
        raise UserError(f"{at()}: sweep: expected at least one key to sweep besides zip")
    keys = []
    for key, values in axes_raw.items():
        where = f"{at(key)}: sweep"
        _check_key(key, where)
        if not isinstance(values, list):
            raise UserError(f"{where}: {key}: expected a list of values, got {type(values).__name__} {values!r}"[:400])
        if not values:
            raise UserError(f"{where}: {key}: expected a non-empty list of values, got []")
        texts = [_canonical(v) for v in values]
        for i, t in enumerate(texts):
            if t in texts[:i]:
                raise UserError(f"{at(key, i)}: sweep: {key}: value {values[i]!r} is listed twice"[:400])
        keys.append(key)
    groups = _zip_groups(raw["zip"], keys, f"{at('zip')}: sweep: zip") if "zip" in raw else []
    for g in groups:
        sizes = {k: len(axes_raw[k]) for k in g}
        if len(set(sizes.values())) > 1:
            raise UserError(f"{at('zip')}: sweep: zip: keys that vary together need as many values each, got "
                            + ", ".join(f"{k} {n}" for k, n in sizes.items()))
    short = short_names(keys)
    axes = [Axis(k, list(axes_raw[k]), lines.get(("sweep", k)),
                 tuple(lines.get(("sweep", k, i)) for i in range(len(axes_raw[k]))), short[k]) for k in keys]
    group_of = {k: g for g in groups for k in g}
    ordered: list[list[int]] = []
    for i, k in enumerate(keys):
        if k not in group_of:
            ordered.append([i])
        elif group_of[k][0] == k:
            ordered.append([keys.index(o) for o in group_of[k]])
    spec = SweepSpec(axes, ordered, lines.get(("sweep",)))
    if spec.size() > MAX_VARIANTS:
        raise UserError(f"{at()}: sweep: {spec.size()} variants, more than the {MAX_VARIANTS} allowed")
    names: dict[str, Point] = {}
    for p in spec.points():
        if p.name in names:
            raise UserError(f"{at()}: sweep: two variants get the same folder name {p.name!r} (values that differ "
                            f"only in characters outside A-Z a-z 0-9 . _ + -)"[:400])
        names[p.name] = p
    return spec


def _set(data: dict, parts: tuple[str, ...], value: Any, key: str) -> None:
    node = data
    for i, part in enumerate(parts[:-1]):
        nxt = node.get(part)
        if nxt is None:
            nxt = node[part] = {}
        elif not isinstance(nxt, dict):
            raise ValueError(f"{'.'.join(parts[:i + 1])} is {nxt!r}, not a mapping to set {key} in")
        node = nxt
    node[parts[-1]] = copy.deepcopy(value)


def apply_point(data: dict, spec: SweepSpec, point: Point) -> dict:
    """The campaign mapping ``data`` (without ``sweep``) with the point's values set; shorter
    keys first, so ``scenario.<key>`` is set inside a swept ``scenario``. A named scenario
    that gets ``scenario.<key>`` values becomes ``{extends: NAME, name: NAME, ...}``.
    ValueError (naming the key) when a value cannot be set."""
    out = copy.deepcopy(data)
    for axis in sorted(spec.axes, key=lambda a: len(a.parts)):
        parts, value = axis.parts, point.values[axis.key]
        if parts[0] == "scenario" and len(parts) > 1:
            scen = out.get("scenario", "cafe")
            if isinstance(scen, str):
                out["scenario"] = {"extends": scen, "name": Path(scen).stem}
            elif not isinstance(scen, dict):
                raise ValueError(f"scenario is {scen!r}, not a scenario name or mapping to set {axis.key} in")
        if len(parts) == 1:
            out[parts[0]] = copy.deepcopy(value)
        else:
            if out.get(parts[0]) is None:
                out[parts[0]] = {}
            if not isinstance(out[parts[0]], dict):
                raise ValueError(f"{parts[0]} is {out[parts[0]]!r}, not a mapping to set {axis.key} in")
            _set(out[parts[0]], parts[1:], value, axis.key)
    return out


def variant_lines(lines: Lines, spec: SweepSpec, point: Point) -> Lines:
    """Line numbers for validating a variant: a field set by the sweep (and anything inside
    it) is reported at its value's line in ``sweep:``, keys leading to it at the key's line."""
    out = dict(lines)
    for axis in spec.axes:
        parts = axis.parts
        i = point.index[axis.key]
        value_line = axis.value_lines[i] if i < len(axis.value_lines) and axis.value_lines[i] else axis.line
        for k in [k for k in out if k[:len(parts)] == parts]:
            del out[k]
        if value_line:
            out[parts] = value_line
        for n in range(1, len(parts)):
            if parts[:n] not in lines and axis.line:
                out[parts[:n]] = axis.line
    return out


def find_point(spec: SweepSpec, name: str, path: Path | str) -> Point:
    points = spec.points()
    pairs = sorted(name.split(","))  # the same pairs in another order name the same variant
    for p in points:
        if p.name == name or sorted(p.name.split(",")) == pairs:
            return p
    shown = ", ".join(p.name for p in points[:12]) + (f", ... ({len(points) - 12} more)" if len(points) > 12 else "")
    raise UserError(f"--variant {name!r}: no such variant of the sweep in {path} (variants: {shown})")


def coupled_warnings(spec: SweepSpec, coupled: dict[str, tuple[str, ...]], path: Path | str) -> list[str]:
    """One ``warning:`` line per coupled group (a name -> dotted keys under ``params``, see
    ``CampaignKind.coupled``) of which a sweep varies some keys but not all together: the
    swept members of each zip group, and their companions that do not vary with them."""
    out = []
    for label, group in coupled.items():
        keys = [f"params.{k}" for k in group]
        for zipped in spec.groups:
            swept = [spec.axes[a].key for a in zipped]
            members = [k for k in swept if k in keys]
            missing = [k for k in keys if k not in swept]
            if not members or not missing:
                continue
            common = ".".join(_common_prefix([k.split(".") for k in keys])) + "."
            others = ", ".join(k.removeprefix(common) for k in missing)
            line, verb = spec.axis(members[0]).line, "vary" if len(members) > 1 else "varies"
            out.append(f"warning: {path}:{line or ''}: sweep: {', '.join(members)} {verb} without its coupled "
                       f"companions ({label}: {others}); zip them with it, or sweep profile")
    return out


def _common_prefix(parts: list[list[str]]) -> list[str]:
    out = []
    for level in zip(*parts):
        if len(set(level)) != 1:
            break
        out.append(level[0])
    return out


@dataclass
class LoadedSweep:
    """A sweep file with every variant resolved (``campaigns.loading.load_sweep``)."""

    path: Path
    name: str  # the sweep's results folder under --out (the campaign name, -PROFILE with --profile)
    spec: SweepSpec
    variants: list  # of config.resolved.Resolved, in spec.points() order
    warnings: list[str] = field(default_factory=list)  # ``warning:`` lines (e.g. coupled_warnings)

    @property
    def total_trials(self) -> int:
        return sum(r.campaign.trials for r in self.variants)

    @property
    def kind(self) -> str:
        return self.variants[0].campaign.kind
