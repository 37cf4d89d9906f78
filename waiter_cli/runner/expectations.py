"""Judging a campaign's ``expect:`` lines on its summary.json, and the exit code of a run.

An expectation (parsed when the campaign loads, :mod:`waiter_cli.config.campaign`) reads one
number from summary.json: ``pass_rate``, or ``metrics[<metric>][<stat>]``; with a
``column == 'value':`` prefix, the same from ``groups[column][value]``. A number that is not
there (no trial has that column, no trial has that value, ``std`` of one value) cannot meet
anything: the expectation is unmet and its line says why. The kinds do not declare their
columns up front, so a misspelt metric is only known after the run; it is an unmet
expectation (exit 1), not bad input.

Exit codes (one campaign): 0 every trial finished (pass or fail) and every expectation is
met; 1 at least one expectation is unmet; 3 no expectation is unmet but at least one trial
ended in ``error`` (a crash, a timeout, a lost worker: the numbers are incomplete); 2 bad
input (nothing ran); 128 + signal when interrupted. A suite exits with the worst of its
campaigns in the order 0 < 3 < 1 < 2.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from waiter_cli.config.campaign import Expectation

OK, UNMET, BAD_INPUT, ERRORS = 0, 1, 2, 3
SEVERITY = {OK: 0, ERRORS: 1, UNMET: 2, BAD_INPUT: 3}  # anything else (an interrupt) is worse still


@dataclass
class Check:
    """An expectation judged: met or not, the number measured (None if there was none), and
    a short note (what the number is made of, or why there is no number)."""

    expectation: Expectation
    met: bool
    measured: float | None
    note: str

    def as_dict(self) -> dict:
        return {"expect": self.expectation.text, "met": self.met, "measured": self.measured, "note": self.note}


def _names(keys, limit: int = 12) -> str:
    keys = sorted(keys)
    more = f", ... ({len(keys) - limit} more)" if len(keys) > limit else ""
    return ", ".join(keys[:limit]) + more if keys else "none"


def measure(exp: Expectation, summary: dict) -> tuple[float | None, str]:
    """The number ``exp`` is about, from summary.json, with a note; (None, why) if absent."""
    scope, where = summary, ""
    if exp.column is not None:
        groups = summary.get("groups") or {}
        if exp.column not in groups:
            return None, f"no text column {exp.column!r} to group by (grouped: {_names(groups)})"
        values = groups[exp.column]
        if exp.value not in values:
            return None, f"no trial has {exp.column} == {exp.value!r} (values: {_names(repr(v) for v in values)})"
        scope, where = values[exp.value], f" with {exp.column} == {exp.value!r}"
    if exp.metric == "pass_rate":
        if not scope.get("finished"):
            return None, f"no finished trials{where}"
        return scope["pass_rate"], f"{scope['pass']}/{scope['finished']} trials{where} passed"
    metrics = scope.get("metrics") or {}
    if exp.metric not in metrics:
        return None, f"no trial{where} has a number in column {exp.metric!r} (numeric columns: {_names(metrics)})"
    st = metrics[exp.metric]
    value = st.get(exp.stat)
    if value is None:
        return None, f"{exp.stat} of {exp.metric} needs at least two values{where}, got {st.get('n', 0)}"
    return float(value), f"n={st['n']}{where}"


def judge(expectations: list[Expectation], summary: dict) -> list[Check]:
    checks = []
    for exp in expectations:
        value, note = measure(exp, summary)
        checks.append(Check(exp, value is not None and exp.holds(value), value, note))
    return checks


def exit_code(summary: dict, checks: list[Check]) -> int:
    """1 if an expectation is unmet, else 3 if a trial ended in error, else 0."""
    if any(not c.met for c in checks):
        return UNMET
    if summary.get("error", 0):
        return ERRORS
    return OK


def worst(codes: list[int]) -> int:
    return max(codes, key=lambda c: SEVERITY.get(c, 10 + c), default=OK)


def record(out_dir: Path, summary: dict, checks: list[Check], code: int) -> dict:
    """Add the checks and the exit code to ``summary`` and rewrite ``out_dir/summary.json``."""
    summary["expectations"] = [c.as_dict() for c in checks]
    summary["exit_code"] = code
    (Path(out_dir) / "summary.json").write_text(json.dumps(summary, indent=2, default=str) + "\n")
    return summary


def number(x: float | None) -> str:
    if x is None:
        return "-"
    return f"{x:.4g}" if abs(x) < 1e6 else f"{x:.6g}"


def lines(checks: list[Check], mark=("✓", "✗")) -> list[str]:
    """Readable lines, one per expectation: mark, the expectation, the measured value, the note."""
    if not checks:
        return []
    width = max(len(c.expectation.text) for c in checks)
    out = [f"expectations: {sum(c.met for c in checks)} of {len(checks)} met"]
    for c in checks:
        got = f"measured {number(c.measured)} ({c.note})" if c.measured is not None else c.note
        out.append(f"  {mark[0] if c.met else mark[1]} {'met' if c.met else 'NOT MET':7s} "
                   f"{c.expectation.text:{width}s}  {got}")
    return out


def explain(code: int, summary: dict) -> str:
    """One line saying why a campaign gets this exit code."""
    if code == UNMET:
        unmet = [e for e in summary.get("expectations", []) if not e["met"]]
        return f"exit 1: {len(unmet)} expectation(s) not met: " + "; ".join(e["expect"] for e in unmet)
    if code == ERRORS:
        return f"exit 3: {summary.get('error', 0)} trial(s) ended in error (a crash or a timeout, not a fail)"
    return "exit 0"
