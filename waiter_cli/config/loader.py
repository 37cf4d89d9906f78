"""YAML loading that remembers line numbers, and pydantic errors as one clear line.

Every message names the file, the field path and what was expected, e.g.
``campaigns/p.yaml:4: trials: expected an integer >= 1, got 0``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from waiter_cli.errors import UserError

Lines = dict[tuple, int]


def _node_lines(node: yaml.Node, path: tuple, out: Lines) -> None:
    out[path] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        for key, value in node.value:
            k = key.value
            _node_lines(value, path + (k,), out)
            out[path + (k,)] = key.start_mark.line + 1  # a field's line is its key's line
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _node_lines(item, path + (i,), out)


def read_yaml(path: Path) -> tuple[dict, Lines]:
    """Read a YAML mapping; returns the data and a map from field path to line number."""
    path = Path(path)
    if not path.exists():
        raise UserError(f"{path}: file not found")
    if path.is_dir():
        raise UserError(f"{path}: is a folder, expected a YAML file")
    text = path.read_text(encoding="utf-8")
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f":{mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise UserError(f"{path}{where}: YAML syntax error: {problem}") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise UserError(f"{path}: expected a mapping of keys at the top level, got {type(data).__name__}")
    lines: Lines = {}
    if node is not None:
        _node_lines(node, (), lines)
    return data, lines


def _expected(err: dict) -> str:
    kind = err["type"]
    ctx = err.get("ctx") or {}
    got = err.get("input")
    if kind == "extra_forbidden":
        return "unknown key"
    if kind == "missing":
        return "required field is missing"
    if kind in ("greater_than_equal", "greater_than", "less_than", "less_than_equal"):
        op = {"greater_than_equal": ">=", "greater_than": ">", "less_than": "<", "less_than_equal": "<="}[kind]
        bound = ctx.get("ge", ctx.get("gt", ctx.get("lt", ctx.get("le"))))
        return f"expected a number {op} {bound}, got {got!r}"
    msg = err["msg"]
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, "):]
    if kind.endswith("_type") or kind.endswith("_parsing") or kind == "literal_error":
        return f"expected {msg.lower().removeprefix('input should be ')}, got {got!r}"
    return msg


def format_validation_error(exc: ValidationError, path: Path | str, lines: Lines | None = None,
                            prefix: tuple = ()) -> str:
    """The first error of a pydantic ValidationError as one line."""
    err = exc.errors()[0]
    loc = prefix + tuple(x for x in err["loc"] if not (isinstance(x, str) and x.startswith("function-")))
    field = ".".join(str(x) for x in loc) or "(top level)"
    line = None
    if lines:
        probe = loc
        while probe and probe not in lines:
            probe = probe[:-1]
        line = lines.get(probe)
    where = f"{path}:{line}" if line else f"{path}"
    more = len(exc.errors()) - 1
    tail = f" (and {more} more error{'s' if more > 1 else ''})" if more > 0 else ""
    return f"{where}: {field}: {_expected(err)}{tail}"


def validate(model: type[BaseModel], data: Any, path: Path | str, lines: Lines | None = None,
             prefix: tuple = ()) -> BaseModel:
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise UserError(format_validation_error(exc, path, lines, prefix)) from None


def deep_merge(base: dict, override: dict) -> dict:
    """Recursively merge ``override`` onto ``base`` (mappings merge, everything else replaces)."""
    out = dict(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = value
    return out
