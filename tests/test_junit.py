"""--junit: the JUnit XML validates against the common JUnit.xsd (tests/data/junit.xsd) and
has one testcase per trial and per expectation, with failure and error elements."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import xmlschema
from typer.testing import CliRunner

from waiter_cli.cli import app
from waiter_cli.config.campaign import parse_expectation
from waiter_cli.runner.expectations import judge
from waiter_cli.runner.junit import CampaignReport, write_junit
from waiter_cli.runner.outputs import summarise

SCHEMA = xmlschema.XMLSchema(str(Path(__file__).parent / "data" / "junit.xsd"))

CAMPAIGN = """\
name: st
kind: selftest
scenario: {world: cafe, tray: null}
trials: 8
seed: 7
params: {fail_above: 0.7, raise_on: [2]}
expect:
  - pass_rate >= 0.25
  - pass_rate >= 0.99
"""


def test_junit_of_a_campaign(tmp_path, write_yaml):
    path = tmp_path / "ci" / "junit.xml"
    res = CliRunner().invoke(app, ["run", "campaign", str(write_yaml("c.yaml", CAMPAIGN)), "--out",
                                   str(tmp_path / "out"), "--workers", "2", "--junit", str(path)])
    assert res.exit_code == 1, res.output  # pass_rate >= 0.99 is not met
    SCHEMA.validate(str(path))
    import csv

    rows = list(csv.DictReader(open(tmp_path / "out" / "st" / "trials.csv")))
    (suite,) = ET.parse(path).getroot().findall("testsuite")
    cases = suite.findall("testcase")
    fails = [r for r in rows if r["status"] == "fail"]
    assert len(fails) >= 1
    assert suite.get("name") == "st" and suite.get("tests") == str(8 + 2) == str(len(cases))
    assert suite.get("failures") == str(len(fails) + 1) and suite.get("errors") == "1"
    trials = {c.get("name"): c for c in cases[:8]}
    assert list(trials) == [f"trial_{i:04d}" for i in range(8)]
    for r in rows:
        case = trials[f"trial_{int(r['trial']):04d}"]
        assert case.get("classname") == "st" and float(case.get("time")) == pytest.approx(float(r["wall_s"]), abs=1e-3)
        if r["status"] == "pass":
            assert list(case) == []
        else:
            (el,) = list(case)
            assert el.tag == {"fail": "failure", "error": "error"}[r["status"]]
            assert el.get("type") == r["failure_stage"] and el.get("message") == r["failure_reason"] == el.text
    err = trials["trial_0002"].find("error")
    assert "raised on purpose" in err.get("message")
    exp = {c.get("name"): c for c in cases[8:]}
    assert set(exp) == {"expect: pass_rate >= 0.25", "expect: pass_rate >= 0.99"}
    assert exp["expect: pass_rate >= 0.25"].find("failure") is None
    f = exp["expect: pass_rate >= 0.99"].find("failure")
    assert f.get("type") == "expectation" and "trials passed" in f.get("message")


ROWS = [{"trial": i, "seed": 1, "status": s, "failure_stage": st, "failure_reason": why, "wall_s": w,
         "configuration": c}
        for i, (s, st, why, w, c) in enumerate([
            ("pass", "", "", 2.5, "Tray1"),
            ("fail", "pick", "handle <left> & \"right\" missed\x07", 3.25, "Tray2"),
            ("error", "worker", "timed out after 900 s", float("nan"), "Tray2")])]


def test_configuration_is_the_classname_and_odd_text_stays_valid(tmp_path):
    checks = judge([parse_expectation("configuration == 'Tray2': pass_rate >= 0.5")], summarise(ROWS, 3, {}))
    path = write_junit(tmp_path / "j.xml", [CampaignReport("manip", ROWS, checks, {"kind": "manipulation"}),
                                            CampaignReport("other", [], [], problem="results of another version")])
    SCHEMA.validate(str(path))
    a, b = ET.parse(path).getroot().findall("testsuite")
    assert (a.get("id"), b.get("id")) == ("0", "1")
    assert [c.get("classname") for c in a.findall("testcase")] == ["Tray1", "Tray2", "Tray2", "manip.expect"]
    assert a.find("testcase[2]/failure").get("message") == "handle <left> & \"right\" missed"  # control char gone
    assert a.find("testcase[3]").get("time") == "0.000"  # NaN wall time
    assert (a.get("tests"), a.get("failures"), a.get("errors"), a.get("time")) == ("4", "2", "1", "5.750")
    assert b.find("testcase/error").get("type") == "bad input" and b.get("errors") == "1"


def test_the_schema_is_strict_enough_to_catch_a_broken_report(tmp_path):
    path = write_junit(tmp_path / "j.xml", [CampaignReport("st", ROWS[:1])])
    SCHEMA.validate(str(path))
    root = ET.parse(path).getroot()
    del root.find("testsuite/testcase").attrib["time"]
    broken = tmp_path / "broken.xml"
    ET.ElementTree(root).write(broken)
    with pytest.raises(xmlschema.XMLSchemaValidationError):
        SCHEMA.validate(str(broken))
