"""The campaign file: which kind of test, on which scenario, how many trials, which seed,
and what its results must meet (``expect:``)."""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from pydantic import Field, field_validator

from waiter_cli.config.base import Strict
from waiter_cli.errors import UserError

STATS = ("mean", "median", "min", "max", "p95", "std")
OPS = ("<", "<=", ">", ">=", "==")
GRAMMAR = "[<column> == '<value>': ]<metric>[.<stat>] <op> <number>"
_IDENT = r"[A-Za-z_][A-Za-z0-9_]*"
_GROUP = re.compile(rf"^\s*(?P<col>{_IDENT})\s*==\s*(?:'(?P<v1>[^']*)'|\"(?P<v2>[^\"]*)\")\s*:(?P<rest>.*)$")
_CHECK = re.compile(rf"^\s*(?P<metric>{_IDENT})(?:\.(?P<stat>\S*?))?\s*(?P<op>[<>=!]+)\s*(?P<num>.*?)\s*$")


@dataclass(frozen=True)
class Expectation:
    """One ``expect:`` line, parsed: ``[column == 'value': ]metric[.stat] op threshold``."""

    text: str
    metric: str
    stat: str | None
    op: str
    threshold: float
    column: str | None = None
    value: str | None = None

    @property
    def target(self) -> str:
        """``pass_rate`` or ``metric.stat`` (the stat spelled out)."""
        return self.metric if self.metric == "pass_rate" else f"{self.metric}.{self.stat}"

    def holds(self, measured: float) -> bool:
        t = self.threshold
        if self.op == "==":
            return math.isclose(measured, t, rel_tol=1e-9, abs_tol=1e-12)
        return {"<": measured < t, "<=": measured <= t, ">": measured > t, ">=": measured >= t}[self.op]


def parse_expectation(text: str) -> Expectation:
    """Parse one expectation; a ValueError says what was expected."""
    text = " ".join(str(text).split())
    column = value = None
    rest = text
    m = _GROUP.match(text)
    if m:
        column, value, rest = m["col"], m["v1"] if m["v1"] is not None else m["v2"], m["rest"]
    elif ":" in text:
        raise ValueError(f"expected \"<column> == '<value>':\" before the colon (value in quotes), got {text!r}")
    c = _CHECK.match(rest)
    if not c:
        raise ValueError(f"expected {GRAMMAR}, got {text!r}")
    metric, stat, op, num = c["metric"], c["stat"], c["op"], c["num"]
    if op not in OPS:
        raise ValueError(f"expected an operator {' '.join(OPS)}, got {op!r} in {text!r}")
    if metric == "pass_rate":
        if stat is not None:
            raise ValueError(f"expected pass_rate without a statistic, got 'pass_rate.{stat}'")
    elif stat is None:
        stat = "mean"
    elif stat not in STATS:
        raise ValueError(f"expected a statistic {' '.join(STATS)} after '{metric}.', got {stat!r}")
    try:
        threshold = float(num)
    except ValueError:
        threshold = math.nan
    if not num or not math.isfinite(threshold):
        raise ValueError(f"expected a number after {op!r}, got {num!r}")
    return Expectation(text, metric, stat, op, threshold, column, value)


def parse_expectations(items: Any, where: Callable[[int | None], str]) -> list[Expectation]:
    """Parse an ``expect`` list (a single string is a list of one). ``where(i)`` names the
    place of item ``i`` (None: the list) for the one-line UserError, e.g. ``c.yaml:7: expect[1]``.
    An item written without quotes, ``- configuration == 'Tray2': pass_rate >= 0.9``, reaches
    us as a one-key mapping and is read as the line it was."""
    if items is None:
        return []
    if isinstance(items, (str, Expectation)):
        items = [items]
    if not isinstance(items, list):
        raise UserError(f"{where(None)}: expected a list of expectations like \"pass_rate >= 0.95\", "
                        f"got {type(items).__name__}")
    out = []
    for i, item in enumerate(items):
        if isinstance(item, Expectation):
            out.append(item)
            continue
        if isinstance(item, dict) and len(item) == 1:
            (k, v), = item.items()
            if isinstance(k, str) and isinstance(v, (str, int, float)) and not isinstance(v, bool):
                item = f"{k}: {v}"
        if not isinstance(item, str):
            raise UserError(f"{where(i)}: expected an expectation string ({GRAMMAR}), got {item!r}")
        try:
            out.append(parse_expectation(item))
        except ValueError as exc:
            raise UserError(f"{where(i)}: {exc}") from None
    return out

# the trial count of a campaign's own single configuration (campaigns/configurations.py: a
# campaign that lists none, on a scenario other than its kind's default): more than any campaign
# runs, so the index within it is the trial number (--trials or the file's trials leave it alone)
EVERY_TRIAL = 1_000_000


class Campaign(Strict):
    name: str = Field(pattern=r"^[A-Za-z0-9_.-]+$", description="also the results folder name")
    kind: str
    description: str = ""
    scenario: str | dict[str, Any] = Field(
        "cafe", description="a scenario name from scenarios/, a path, or an inline scenario mapping")
    trials: int = Field(ge=1)
    seed: int = Field(0, ge=0)
    profile: str | None = Field(None, description="the kind's named parameter set, e.g. thesis or default")
    params: dict[str, Any] = Field(default_factory=dict, description="kind-specific parameters")
    trial_timeout_s: float = Field(900.0, gt=0)
    keep_artifacts: int = Field(3, ge=0, description="trials (from 0) whose clouds/paths are kept for plots")
    # judged on summary.json after the run; never changes a row, so kept out of campaign.yaml
    # and the fingerprint (editing an expectation does not refuse a resume)
    expect: list[Expectation] = Field(default_factory=list, exclude=True,
                                      description=f"expectations on the results: {GRAMMAR}")

    @field_validator("expect", mode="before")
    @classmethod
    def _parse(cls, v):
        try:
            return parse_expectations(v, lambda i: "expect" if i is None else f"expect[{i}]")
        except UserError as exc:
            raise ValueError(str(exc)) from None
