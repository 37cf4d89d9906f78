"""Exit codes of ``waiter run campaign``: 0 finished and every expectation met, 1 an
expectation not met, 2 bad input, 3 a trial ended in error with no expectation unmet; an
``Interrupted`` run exits 128 + signal with its message (the guarded wrapper)."""

from __future__ import annotations

import json

import pytest
import typer
from typer.testing import CliRunner

from waiter_cli.cli import app, guarded
from waiter_cli.errors import Interrupted
from waiter_cli.runner.expectations import worst

CAMPAIGN = """\
name: st
kind: selftest
scenario: {{world: cafe, tray: null}}
trials: 4
seed: 7
params: {params}
"""


def run(write_yaml, tmp_path, params: str, *expect: str):
    f = write_yaml("c.yaml", CAMPAIGN.format(params=params))
    args = ["run", "campaign", str(f), "--out", str(tmp_path / "out"), "--workers", "1"]
    for e in expect:
        args += ["--expect", e]
    res = CliRunner().invoke(app, args)
    summary_file = tmp_path / "out" / "st" / "summary.json"
    return res, json.loads(summary_file.read_text()) if summary_file.exists() else None


@pytest.mark.parametrize("params, expect, code", [
    ("{fail_above: 1.0}", [], 0),                                   # all pass
    ("{fail_above: 0.0}", [], 0),                                   # all fail: still finished, nothing expected
    ("{fail_above: 1.0}", ["pass_rate == 1", "draw_a.max <= 1"], 0),
    ("{fail_above: 0.0}", ["pass_rate >= 0.5"], 1),
    ("{fail_above: 1.0}", ["pass_rate == 1", "draw_a.max < 0"], 1),  # one of two unmet
    ("{fail_above: 1.0, raise_on: [1]}", [], 3),                    # an error, no expectation
    ("{fail_above: 1.0, raise_on: [1]}", ["pass_rate >= 0.7"], 3),  # an error, every expectation met
    ("{fail_above: 1.0, raise_on: [1]}", ["pass_rate == 1"], 1),    # an error and an unmet expectation: 1
])
def test_exit_code_of_a_finished_campaign(write_yaml, tmp_path, params, expect, code):
    res, summary = run(write_yaml, tmp_path, params, *expect)
    assert res.exit_code == code, res.output
    assert summary["exit_code"] == code
    if code == 1:
        assert "exit 1: " in res.stderr and "not met" in res.stderr
    if code == 3:
        assert summary["error"] == 1 and "exit 3: 1 trial(s) ended in error" in res.stderr
    if code == 0:
        assert res.stderr.count("exit") == 0


def test_exit_2_on_bad_input_runs_nothing(write_yaml, tmp_path):
    res, summary = run(write_yaml, tmp_path, "{fail_above: 1.0}", "pass_rate.mean >= 1")
    assert res.exit_code == 2 and summary is None and not (tmp_path / "out").exists()
    res, _ = run(write_yaml, tmp_path, "{fail_above: two}")
    assert res.exit_code == 2 and "params.fail_above" in res.output


def test_worst_code_orders_0_3_1_2_then_interrupts():
    assert worst([]) == 0
    assert worst([0, 3, 0]) == 3
    assert worst([3, 1, 0]) == 1
    assert worst([1, 2, 3]) == 2
    assert worst([2, 130]) == 130


@pytest.mark.parametrize("signum", [2, 15])
def test_guarded_turns_interrupted_into_its_message_and_exit_code(signum):
    demo = typer.Typer()

    @demo.command()
    @guarded
    def go():
        raise Interrupted(signum, 3, 10)

    res = CliRunner().invoke(demo, [])
    assert res.exit_code == 128 + signum
    assert res.stderr.strip() == "interrupted: 3 of 10 trials saved; run the same command to resume"
    assert "Traceback" not in res.output
