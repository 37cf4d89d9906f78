"""``waiter run suite``: campaigns run into one root, judged, reported; the worst exit code;
bad suite files are exit 2 with file:line and nothing run; the shipped suites load."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import xmlschema
from typer.testing import CliRunner

from waiter_cli.cli import app
from waiter_cli.runner.suite import load_suite

CAMPAIGN = """\
name: {name}
kind: selftest
scenario: {{world: cafe, tray: null}}
trials: 3
seed: 5
params: {params}
"""

SUITE = """\
name: tiny
campaigns:
  - a.yaml
  - campaign: b.yaml
    trials: 4
    expect: ["pass_rate >= 0.99"]
"""


@pytest.fixture
def suite_dir(tmp_path):
    d = tmp_path / "suites"
    d.mkdir()
    (d / "a.yaml").write_text(CAMPAIGN.format(name="a", params="{fail_above: 1.0}"))
    (d / "b.yaml").write_text(CAMPAIGN.format(name="b", params="{fail_above: 0.0}") + "expect: [pass_rate >= 0]\n")
    (d / "tiny.yaml").write_text(SUITE)
    return d


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def test_a_suite_of_two_campaigns(tmp_path, suite_dir):
    out = tmp_path / "res"
    res = invoke("run", "suite", suite_dir / "tiny.yaml", "--out", out, "--workers", "1", "--junit", out / "j.xml")
    assert res.exit_code == 1, res.output  # b: all fail, and the suite expects pass_rate >= 0.99
    assert "exit 1: the worst of the suite's campaigns (b 1)" in res.stderr
    doc = json.loads((out / "suite.json").read_text())
    assert doc["suite"] == "tiny" and doc["exit_code"] == 1
    assert [(c["campaign"], c["trials"], c["pass"], c["exit_code"]) for c in doc["campaigns"]] == \
        [("a", 3, 3, 0), ("b", 4, 0, 1)]
    # the suite's expect: replaces the campaign file's (pass_rate >= 0 is gone)
    assert [e["expect"] for e in doc["campaigns"][1]["expectations"]] == ["pass_rate >= 0.99"]
    assert json.loads((out / "b" / "summary.json").read_text())["expectations"][0]["met"] is False
    assert (out / "report.md").exists() and "report: " in res.stdout
    for line in ("a  3 pass, 0 fail, 0 error of 3; no expectations", "b  0 pass, 4 fail, 0 error of 4"):
        assert line in res.stdout
    assert "NOT MET pass_rate >= 0.99" in res.stdout
    xmlschema.XMLSchema(str(Path(__file__).parent / "data" / "junit.xsd")).validate(str(out / "j.xml"))
    suites = ET.parse(out / "j.xml").getroot().findall("testsuite")
    assert [(s.get("name"), s.get("tests"), s.get("failures")) for s in suites] == [("a", "3", "0"), ("b", "5", "5")]
    # --trials overrides every campaign; resumes what is there
    res = invoke("run", "suite", suite_dir / "tiny.yaml", "--out", out, "--workers", "1", "--trials", "2")
    assert res.exit_code == 1 and "expectations 0/1 met" in res.stdout
    assert [c["trials"] for c in json.loads((out / "suite.json").read_text())["campaigns"]] == [2, 2]


def test_suite_exit_code_is_the_worst_campaign(tmp_path, suite_dir):
    (suite_dir / "e.yaml").write_text(CAMPAIGN.format(name="e", params="{fail_above: 1.0, raise_on: [0]}"))
    (suite_dir / "s.yaml").write_text("name: s\ncampaigns: [a.yaml, e.yaml]\n")
    res = invoke("run", "suite", suite_dir / "s.yaml", "--out", tmp_path / "r", "--workers", "1")
    assert res.exit_code == 3, res.output
    (suite_dir / "s.yaml").write_text("name: s\ncampaigns: [e.yaml, b.yaml, a.yaml]\n")
    (suite_dir / "b.yaml").write_text(CAMPAIGN.format(name="b", params="{fail_above: 0.0}") + "expect: [pass_rate > 0]\n")
    res = invoke("run", "suite", suite_dir / "s.yaml", "--out", tmp_path / "r", "--workers", "1")
    assert res.exit_code == 1, res.output  # 1 (b) is worse than 3 (e)


def test_suite_found_by_name_in_the_cwd_suites_folder(tmp_path, suite_dir, monkeypatch):
    monkeypatch.chdir(tmp_path)
    loaded = load_suite("tiny")
    assert loaded.path.resolve() == (suite_dir / "tiny.yaml").resolve()
    assert [(r.campaign.name, r.campaign.trials) for r in loaded.campaigns] == [("a", 3), ("b", 4)]
    res = invoke("list")
    assert "tiny" in next(ln for ln in res.output.splitlines() if ln.startswith("suites:"))


@pytest.mark.parametrize("text, needles", [
    ("name: s\ncampaigns:\n  - a.yaml\n  - campaign: nope.yaml\n", ["s.yaml:4: campaigns[1] (nope.yaml)",
                                                                     "no such campaign"]),
    ("name: s\ncampaigns:\n  - campaign: a.yaml\n    expect: [\"pass_rate >= x\"]\n",
     ["s.yaml:4: campaigns[0].expect[0]: expected a number"]),
    ("name: s\ncampaigns:\n  - campaign: a.yaml\n    trials: 0\n", ["s.yaml:4", "campaigns.0.trials", ">= 1"]),
    ("name: s\ncampaigns:\n  - campaign: a.yaml\n    profile: turbo\n", ["s.yaml:3: campaigns[0] (a.yaml): profile:",
                                                                        "turbo"]),
    ("name: s\ncampaigns:\n  - campaign: a.yaml\n    colour: red\n", ["s.yaml:4", "colour", "unknown key"]),
    ("name: s\ncampaigns: [a.yaml, a.yaml]\n", ["campaigns[1]", "'a' is already campaigns[0]"]),
    ("name: s\ncampaigns: []\n", ["s.yaml:2", "campaigns"]),
    ("campaigns: [a.yaml]\n", ["name", "missing"]),
])
def test_bad_suite_is_exit_2_and_runs_nothing(tmp_path, suite_dir, text, needles):
    (suite_dir / "s.yaml").write_text(text)
    res = invoke("run", "suite", suite_dir / "s.yaml", "--out", tmp_path / "r")
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), res.output
    for n in needles:
        assert n in lines[0], (n, lines[0])
    assert not (tmp_path / "r").exists()


def test_unknown_suite_name_lists_the_shipped_ones(tmp_path):
    res = invoke("run", "suite", "no_such_suite", "--out", tmp_path / "r")
    assert res.exit_code == 2 and "no such suite" in res.output and "smoke" in res.output


@pytest.mark.parametrize("name", ["thesis", "thesis-profiles", "smoke"])
def test_shipped_suites_load(name):
    loaded = load_suite(name)
    kinds = [r.campaign.kind for r in loaded.campaigns]
    thesis = ["perception", "perception", "manipulation", "navigation", "navigation_scenarios"]
    assert kinds == thesis + (["integration"] if name != "smoke" else [])
    assert all(r.campaign.expect for r in loaded.campaigns)
    if name == "thesis-profiles":
        assert [r.campaign.profile for r in loaded.campaigns] == ["thesis", "thesis", "thesis", "fast", "fast", "thesis"]
    if name == "smoke":
        assert loaded.total_trials <= 40


def test_validate_checks_suite_files(tmp_path, suite_dir):
    from waiter_cli.paths import REPO_ROOT

    shipped = sorted(str(p) for p in (REPO_ROOT / "suites").glob("*.yaml"))
    res = invoke("validate", *shipped)
    assert res.exit_code == 0 and res.output.count(" campaigns)") == len(shipped) == 3, res.output
    (suite_dir / "s.yaml").write_text("name: s\ncampaigns:\n  - campaign: a.yaml\n    expect: [pass_rate >= x]\n")
    res = invoke("validate", suite_dir / "s.yaml")
    assert res.exit_code == 2 and "s.yaml:4: campaigns[0].expect[0]: expected a number" in res.output


def test_a_campaign_that_cannot_run_is_exit_2_and_the_others_still_run(tmp_path, suite_dir):
    out = tmp_path / "res"
    assert invoke("run", "suite", suite_dir / "tiny.yaml", "--out", out, "--workers", "1").exit_code == 1
    a = suite_dir / "a.yaml"
    a.write_text(a.read_text().replace("seed: 5", "seed: 6"))  # out/a/ now holds another version of a
    res = invoke("run", "suite", suite_dir / "tiny.yaml", "--out", out, "--workers", "1", "--trials", "5",
                 "--junit", out / "j.xml")
    assert res.exit_code == 2, res.output
    assert "could not run" in res.stdout and "--fresh" in res.stdout
    doc = json.loads((out / "suite.json").read_text())
    assert [c["exit_code"] for c in doc["campaigns"]] == [2, 1] and doc["campaigns"][1]["fail"] == 5
    a_suite, b_suite = ET.parse(out / "j.xml").getroot().findall("testsuite")
    assert a_suite.find("testcase/error").get("type") == "bad input" and b_suite.get("tests") == "6"
