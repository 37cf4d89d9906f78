"""Expectations: the grammar (good and bad lines), the summary numbers they read (std, p95,
groups), --expect, and the navigation configurations' expect: -> outcome: rename."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from waiter_cli.cli import app
from waiter_cli.config.campaign import parse_expectation
from waiter_cli.runner.expectations import judge
from waiter_cli.runner.outputs import summarise

CAMPAIGN = """\
name: st
kind: selftest
scenario: {world: cafe, tray: null}
trials: 6
seed: 7
params: {fail_above: 0.7}
"""


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.mark.parametrize("text, parsed", [
    ("pass_rate >= 0.95", (None, None, "pass_rate", None, ">=", 0.95)),
    ("left_err_3d_mm.mean <= 5", (None, None, "left_err_3d_mm", "mean", "<=", 5.0)),
    ("left_err_3d_mm <= 5", (None, None, "left_err_3d_mm", "mean", "<=", 5.0)),  # mean by default
    ("wall_s.p95<2.5", (None, None, "wall_s", "p95", "<", 2.5)),
    ("draw_b.std > -1e-3", (None, None, "draw_b", "std", ">", -0.001)),
    ("max_tilt_deg.max == 0", (None, None, "max_tilt_deg", "max", "==", 0.0)),
    ("x.median >= 1", (None, None, "x", "median", ">=", 1.0)),
    ("x.min > 1", (None, None, "x", "min", ">", 1.0)),
    ("configuration == 'Tray2': pass_rate >= 0.9", ("configuration", "Tray2", "pass_rate", None, ">=", 0.9)),
    ('configuration == "goal too close to the wall": pos_error_mm.max < 50',
     ("configuration", "goal too close to the wall", "pos_error_mm", "max", "<", 50.0)),
])
def test_good_expectations_parse(text, parsed):
    e = parse_expectation(text)
    assert (e.column, e.value, e.metric, e.stat, e.op, e.threshold) == parsed


BAD = [
    ("pass_rate => 0.9", "expected an operator < <= > >= =="),
    ("pass_rate = 0.9", "expected an operator"),
    ("pass_rate != 0.9", "expected an operator"),
    ("pass_rate >= high", "expected a number after '>='"),
    ("pass_rate >=", "expected a number"),
    ("pass_rate >= nan", "expected a number"),
    ("pass_rate.mean >= 0.9", "expected pass_rate without a statistic"),
    ("err.avg < 3", "expected a statistic mean median min max p95 std"),
    ("configuration == Tray2: pass_rate >= 0.9", "before the colon"),
    ("the robot works", "expected [<column> == '<value>': ]<metric>[.<stat>] <op> <number>"),
    ("0.9 <= pass_rate", "expected [<column>"),
]


@pytest.mark.parametrize("text, needle", BAD)
def test_bad_expectations_in_the_file_are_exit_2_with_file_and_line(tmp_path, write_yaml, text, needle):
    f = write_yaml("c.yaml", CAMPAIGN + f'expect:\n  - pass_rate >= 0\n  - "{text}"\n')
    res = invoke("run", "campaign", f, "--out", tmp_path / "out")
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in res.output
    assert f"{f}:9: expect[1]: " in lines[0] and needle in lines[0], lines[0]
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("tail, needle", [
    ("expect: {pass_rate: 1}\n", "c.yaml:7: expect: expected a list of expectations"),
    ("expect:\n  - 0.5\n", "c.yaml:8: expect[0]: expected an expectation string"),
])
def test_expect_must_be_a_list_of_strings(tmp_path, write_yaml, tail, needle):
    res = invoke("run", "campaign", write_yaml("c.yaml", CAMPAIGN + tail), "--out", tmp_path / "out")
    assert res.exit_code == 2 and needle in res.output, res.output


def test_bad_expect_option_is_exit_2(tmp_path, write_yaml):
    f = write_yaml("c.yaml", CAMPAIGN)
    res = invoke("run", "campaign", f, "--out", tmp_path / "out", "--expect", "pass_rate >> 1")
    assert res.exit_code == 2 and "error: --expect 'pass_rate >> 1': expected an operator" in res.output
    assert not (tmp_path / "out").exists()


def test_file_and_command_line_expectations_are_judged_and_recorded(tmp_path, write_yaml):
    # an unquoted group line reaches YAML as a one-key mapping: read as the line it was
    f = write_yaml("c.yaml", CAMPAIGN + "expect:\n  - pass_rate >= 0.5\n  - status == 'pass': draw_a.max <= 0.7\n")
    out = tmp_path / "out"
    res = invoke("run", "campaign", f, "--out", out, "--expect", "draw_a.p95 < 0.5", "--expect", "nope.max < 1")
    assert res.exit_code == 1, res.output
    summary = json.loads((out / "st" / "summary.json").read_text())
    got = {e["expect"]: e for e in summary["expectations"]}
    assert list(got) == ["pass_rate >= 0.5", "status == 'pass': draw_a.max <= 0.7", "draw_a.p95 < 0.5",
                         "nope.max < 1"]
    assert got["pass_rate >= 0.5"]["met"] and got["pass_rate >= 0.5"]["measured"] == summary["pass_rate"]
    assert got["status == 'pass': draw_a.max <= 0.7"]["met"]
    assert not got["draw_a.p95 < 0.5"]["met"] and got["draw_a.p95 < 0.5"]["measured"] == \
        summary["metrics"]["draw_a"]["p95"]
    assert not got["nope.max < 1"]["met"] and got["nope.max < 1"]["measured"] is None
    assert "no trial has a number in column 'nope'" in got["nope.max < 1"]["note"]
    assert summary["exit_code"] == 1
    text = res.stdout
    assert "expectations: 2 of 4 met" in text
    line = next(ln for ln in text.splitlines() if "draw_a.p95 < 0.5" in ln)
    assert "✗" in line and "NOT MET" in line and f"measured {summary['metrics']['draw_a']['p95']:.4g}" in line
    assert "✓" in next(ln for ln in text.splitlines() if "pass_rate >= 0.5" in ln)
    assert text.index("expectations:") > text.index("pass,")  # after the table and its count line
    # expectations are not part of the fingerprint: changing them resumes, re-judged
    res = invoke("run", "campaign", f, "--out", out, "--expect", "draw_a.p95 < 1")
    assert res.exit_code == 0, res.output
    assert "6 resumed" in res.stdout
    assert json.loads((out / "st" / "summary.json").read_text())["exit_code"] == 0


ROWS = [{"trial": i, "seed": 1, "status": s, "failure_stage": "" if s == "pass" else "grip",
         "failure_reason": "" if s == "pass" else f"slipped {i}", "wall_s": 1.0 + i, "configuration": c,
         "err_mm": e, "flag": True}
        for i, (s, c, e) in enumerate([("pass", "Tray1", 1.0), ("pass", "Tray1", 2.0), ("fail", "Tray1", 4.0),
                                       ("pass", "Tray2", 3.0), ("fail", "Tray2", float("nan")),
                                       ("fail", "Tray2", 9.0)])]


def test_summary_has_std_p95_and_groups():
    s = summarise(ROWS, 6, {})
    errs = [1.0, 2.0, 4.0, 3.0, 9.0]
    m = s["metrics"]["err_mm"]
    assert m["n"] == 5 and m["mean"] == pytest.approx(np.mean(errs))
    assert m["std"] == pytest.approx(np.std(errs, ddof=1)) and m["p95"] == pytest.approx(np.percentile(errs, 95))
    assert "flag" not in s["metrics"]  # booleans are not numbers here
    g = s["groups"]
    assert set(g) == {"status", "failure_stage", "configuration"}  # text columns; *reason excluded
    t2 = g["configuration"]["Tray2"]
    assert (t2["finished"], t2["pass"], t2["fail"], t2["pass_rate"]) == (3, 1, 2, pytest.approx(1 / 3))
    assert t2["metrics"]["err_mm"]["max"] == 9.0 and t2["metrics"]["err_mm"]["n"] == 2
    assert g["configuration"]["Tray1"]["metrics"]["err_mm"]["std"] == pytest.approx(np.std([1, 2, 4], ddof=1))


@pytest.mark.parametrize("text, met, measured, note", [
    ("configuration == 'Tray1': pass_rate >= 0.6", True, 2 / 3, "2/3 trials with configuration == 'Tray1'"),
    ("configuration == 'Tray2': pass_rate >= 0.6", False, 1 / 3, "1/3 trials"),
    ("configuration == 'Tray2': err_mm.max <= 9", True, 9.0, "n=2 with configuration == 'Tray2'"),
    ("status == 'pass': err_mm.max < 3.5", True, 3.0, "n=3"),
    ("configuration == 'Tray3': pass_rate >= 0", False, None, "no trial has configuration == 'Tray3' "
                                                               "(values: 'Tray1', 'Tray2')"),
    ("colour == 'red': pass_rate >= 0", False, None, "no text column 'colour' to group by"),
    ("failure_reason == 'slipped 2': pass_rate >= 0", False, None, "no text column 'failure_reason'"),
    ("err_mm.std < 10", True, float(np.std([1, 2, 4, 3, 9], ddof=1)), "n=5"),
    ("pass_rate == 0.5", True, 0.5, "3/6 trials passed"),
])
def test_group_and_metric_expectations_are_judged_on_the_summary(text, met, measured, note):
    (check,) = judge([parse_expectation(text)], summarise(ROWS, 6, {}))
    assert check.met is met
    assert check.measured == (pytest.approx(measured) if measured is not None else None)
    assert note in check.note, check.note


def test_std_of_one_value_is_unmet_with_a_reason():
    (check,) = judge([parse_expectation("err_mm.std < 1")], summarise(ROWS[:1], 1, {}))
    assert not check.met and "needs at least two values" in check.note


TABLE8 = """\
name: nav_conf
kind: navigation_scenarios
scenario: nav_cafe
trials: 2
params:
  runs_per_configuration: 1
  configurations:
    - {{name: wall, scenario: nav_near_wall, goal: {{x: -3.38, y: -2.15, yaw: -1.5708}}, {key}}}
"""


def test_old_expect_spelling_of_a_nav_configuration_still_reads_with_a_warning(write_yaml, capsys):
    from waiter_cli.campaigns.loading import load_campaign

    new = load_campaign(str(write_yaml("new.yaml", TABLE8.format(key="outcome: refuse"))))
    assert capsys.readouterr().err == ""
    old = load_campaign(str(write_yaml("old.yaml", TABLE8.format(key="expect: refuse"))))
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "deprecated" in err[0] and "outcome: refuse" in err[0]
    assert old.params.configurations[0].outcome == new.params.configurations[0].outcome == "refuse"
    assert old.params.model_dump() == new.params.model_dump()  # the same parameters


def test_nav_configuration_with_both_spellings_is_bad_input(tmp_path, write_yaml):
    f = write_yaml("both.yaml", TABLE8.format(key="outcome: refuse, expect: refuse"))
    res = invoke("validate", f)
    assert res.exit_code == 2 and "give outcome: only" in res.output, res.output
