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


MAX_BYTES = 1 << 20  # a config file is a few kB; anything over 1 MiB is refused unread
MAX_NODES = 10_000  # nodes of the tree with every alias expanded (the "billion laughs")
MAX_DEPTH = 100  # nesting levels (deeper input would exhaust the recursion of the composer)


class _Refused(Exception):
    pass


class _BoundedLoader(yaml.SafeLoader):
    """SafeLoader that refuses, while composing, nesting deeper than MAX_DEPTH and more than
    MAX_NODES nodes (so a large flat file stops early, too)."""

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0
        self._nodes = 0

    def compose_node(self, parent, index):
        self._depth += 1
        self._nodes += 1
        try:
            if self._depth > MAX_DEPTH:
                raise _Refused(f"YAML nested deeper than {MAX_DEPTH} levels: refused")
            if self._nodes > MAX_NODES:
                raise _Refused(f"YAML has more than {MAX_NODES} nodes: refused")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    return []


def _check_expansion(root: yaml.Node) -> None:
    """Refuse a node graph whose alias-expanded tree has more than MAX_NODES nodes, or
    that refers to itself (an infinite tree). Each node is sized once (iteratively), so
    this takes the time of the graph, not of the tree."""
    size: dict[int, int] = {}
    open_: set[int] = set()
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, children_done = stack.pop()
        key = id(node)
        if children_done:
            open_.discard(key)
            size[key] = 1 + sum(size[id(c)] for c in _children(node))
            if size[key] > MAX_NODES:
                break
            continue
        if key in size:
            continue
        if key in open_:  # an alias inside its own anchor
            size[id(root)] = MAX_NODES + 1
            break
        open_.add(key)
        stack.append((node, True))
        stack.extend((c, False) for c in _children(node) if id(c) not in size)
    if max(size.values(), default=0) > MAX_NODES:
        raise _Refused(f"YAML expands to more than {MAX_NODES} nodes (aliases): refused")


def _node_lines(root: yaml.Node) -> Lines:
    """Field path -> line, for the tree as written (aliased nodes are not walked again)."""
    out: Lines = {}
    seen: set[int] = set()
    stack: list[tuple[yaml.Node, tuple]] = [(root, ())]
    while stack:
        node, path = stack.pop()
        out.setdefault(path, node.start_mark.line + 1)
        if id(node) in seen:
            continue
        seen.add(id(node))
        todo = []
        if isinstance(node, yaml.MappingNode):
            for key, value in node.value:
                if isinstance(key, yaml.ScalarNode):
                    out[path + (key.value,)] = key.start_mark.line + 1  # a field's line is its key's line
                    todo.append((value, path + (key.value,)))
        elif isinstance(node, yaml.SequenceNode):
            todo = [(item, path + (i,)) for i, item in enumerate(node.value)]
        stack.extend(reversed(todo))  # in document order: an anchor is walked where it is written
    return out


def read_yaml(path: Path) -> tuple[dict, Lines]:
    """Read a YAML mapping; returns the data and a map from field path to line number.

    Hostile input ends as a one-line UserError: a file over MAX_BYTES, nesting deeper than
    MAX_DEPTH, aliases expanding past MAX_NODES nodes, bytes that are not UTF-8, and
    values the YAML constructors cannot build (``!!int abc``, a bad ``!!timestamp``)."""
    path = Path(path)
    if not path.exists():
        raise UserError(f"{path}: file not found")
    if path.is_dir():
        raise UserError(f"{path}: is a folder, expected a YAML file")
    try:
        size = path.stat().st_size
        if size > MAX_BYTES:
            raise UserError(f"{path}: file of {size} bytes is over the {MAX_BYTES >> 20} MiB limit")
        raw = path.read_bytes()[:MAX_BYTES + 1]
    except OSError as exc:
        raise UserError(f"{path}: cannot read: {exc.strerror or exc}") from None
    if len(raw) > MAX_BYTES:  # grew since stat
        raise UserError(f"{path}: file of more than {MAX_BYTES} bytes is over the {MAX_BYTES >> 20} MiB limit")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise UserError(f"{path}: not UTF-8 text (byte {exc.start}): expected a YAML file") from None
    loader = None
    try:
        loader = _BoundedLoader(text)  # its reader already refuses control characters
        node = loader.get_single_node()
        if node is not None:
            _check_expansion(node)
        data = loader.construct_document(node) if node is not None else None
    except _Refused as exc:
        raise UserError(f"{path}: {exc}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f":{mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise UserError(f"{path}{where}: YAML syntax error: {problem}") from None
    except (ValueError, TypeError, AttributeError, OverflowError) as exc:  # a constructor on a bad tagged value
        what = (str(exc).splitlines() or [type(exc).__name__])[0]
        raise UserError(f"{path}: YAML value cannot be read: {what}") from None
    finally:
        if loader is not None:
            loader.dispose()
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise UserError(f"{path}: expected a mapping of keys at the top level, got {type(data).__name__}")
    return data, (_node_lines(node) if node is not None else {})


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
    field = ".".join(str(x) if str(x).isprintable() else repr(x) for x in loc) or "(top level)"
    line = None
    if lines:
        probe = loc
        while probe and probe not in lines:
            probe = probe[:-1]
        line = lines.get(probe)
    where = f"{path}:{line}" if line else f"{path}"
    more = len(exc.errors()) - 1
    tail = f" (and {more} more error{'s' if more > 1 else ''})" if more > 0 else ""
    return " ".join(f"{where}: {field}: {_expected(err)}{tail}".splitlines())  # one line, always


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
