"""Table 9's thesis figures and failure kinds come from ``thesis/table9_integration.csv`` (one row
per failure kind, as Tables 6-8's CSVs), in the overview and in the integration report, beside
waiter's failure reasons; Table 6's thesis pass rates come from its CSV likewise. The CSVs are
read here with the csv module, independently of waiter's reader."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
import yaml

import waiter_cli.thesis
from waiter_cli.report.folders import find_campaigns
from waiter_cli.report.markdown import write_report
from waiter_cli.report.overview import overview
from waiter_cli.report.stats import rate_text
from waiter_cli.runner.outputs import write_outputs

THESIS_DIR = Path(waiter_cli.thesis.__file__).parent
REASON = "pick: left arm approach plan failed (3 attempts)"


def _csv(name: str) -> list[dict]:
    with open(THESIS_DIR / f"{name}.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def _row(trial: int, conf: str, ok: bool) -> dict:
    return {"trial": trial, "seed": 2026, "status": "pass" if ok else "fail", "failure_stage": "" if ok else "PickTray",
            "failure_reason": "" if ok else REASON, "wall_s": 1.0, "configuration": conf}


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    root = tmp_path_factory.mktemp("results")
    d = root / "integration"
    d.mkdir()
    resolved = {"campaign": {"name": "integration", "kind": "integration", "profile": "default", "seed": 2026,
                             "trials": 4},
                "params": {"configurations": [{"name": "thesis start", "scenario": "integration", "trials": 2},
                                              {"name": "from the cafe", "scenario": "integration_cafe", "trials": 2}]},
                "scenario": {"name": "integration"}, "waiter_version": "0.1.0"}
    (d / "campaign.yaml").write_text(yaml.safe_dump(resolved, sort_keys=False))
    write_outputs(d, resolved, [_row(0, "thesis start", True), _row(1, "thesis start", False),
                                _row(2, "from the cafe", True), _row(3, "from the cafe", True)], 4)
    write_report(root)
    return root


def test_the_thesis_csv_is_one_row_per_failure_kind_and_adds_up():
    rows = _csv("table9_integration")
    assert len({r["configuration"] for r in rows}) == 1 and len(rows) >= 2
    assert sum(int(r["failure_count"]) for r in rows) == int(rows[0]["fail"])
    assert int(rows[0]["pass"]) + int(rows[0]["fail"]) == int(rows[0]["tests"])


def test_the_integration_report_shows_the_csv_beside_waiters_failures(results):
    rows = _csv("table9_integration")
    conf, tests, npass, nfail = rows[0]["configuration"], int(rows[0]["tests"]), int(rows[0]["pass"]), \
        int(rows[0]["fail"])
    blocks = json.loads((results / "integration" / "tables.json").read_text())["blocks"]
    t9 = next(b for b in blocks if b.get("type") == "table" and b["caption"].startswith("Table 9"))
    body = t9["rows"]
    thesis = [r for r in body if r[0] == "thesis"]
    assert thesis[0][:5] == ["thesis", tests, npass, nfail, rate_text(npass, tests)]
    assert any(f'thesis: its one configuration, "{conf}" ({tests} trials' in n for n in t9["notes"])
    kinds = [(r[6], r[7]) for r in body[body.index(thesis[0]):]]
    assert kinds == [(r["failure_stage_reason"], int(r["failure_count"])) for r in rows]  # every kind, CSV order
    ours = {r[0]: r for r in body if str(r[0]).startswith("waiter: ")}
    assert ours["waiter: thesis start"][1:6] == [2, 1, 1, rate_text(1, 2), rate_text(npass, tests)]
    assert ours["waiter: thesis start"][6].startswith("PickTray: pick: left arm approach plan failed")
    assert ours["waiter: from the cafe"][4] == rate_text(2, 2)
    section = (results / "report.md").read_text().split("# Table 9: integration")[1]
    assert all(r["failure_stage_reason"] in section for r in rows)


def test_the_overview_reads_table9_and_its_failure_kinds_from_the_csv(results):
    rows = _csv("table9_integration")
    tests, npass = int(rows[0]["tests"]), int(rows[0]["pass"])
    t = overview(find_campaigns(results))
    by = {r[1]: r for r in t.rows}
    assert by["pass, all configurations"][2] == rate_text(npass, tests)
    assert by["pass, all configurations"][3] == "3/4 = 75 % [30, 95]"  # complete: no partial label
    assert by["pass, thesis start"][2] == by["pass, from the cafe"][2] == rate_text(npass, tests)
    assert by["pass, from the cafe"][3].startswith("2/2 = 100 %")
    note = next(n for n in t.notes if n.startswith("Table 9: the thesis's"))
    assert note.startswith(f"Table 9: the thesis's {rows[0]['fail']} failures of {tests}: ")
    assert all(f"{r['failure_count']}x {r['failure_stage_reason']}" in note for r in rows)


def test_table6_thesis_rates_come_from_its_csv():
    from waiter_cli.campaigns.manipulation.report import table6

    thesis = {r["configuration"]: (int(r["pass"]), int(r["tests"])) for r in _csv("table6_manipulation")}
    rows = [{"trial": i, "status": "pass", "configuration": conf} for i, conf in enumerate(thesis)]
    t = table6(rows, {})
    assert {r[0]: r[5] for r in t.rows if r[0]} == {c: rate_text(*kn) for c, kn in thesis.items()}


def test_table8_csv_reasons_are_read_whole():
    from waiter_cli.thesis import configurations

    confs = configurations("table8_navigation_scenarios")
    assert list(confs) == [r["configuration"] for r in _csv("table8_navigation_scenarios")]
    assert all(None not in r for r in _csv("table8_navigation_scenarios"))  # no field split at a comma
    assert confs["goal too close to the wall"]["failures"] == [
        (5, "inflation layer around the walls stopped the robot before the goal (the required, safe behaviour)")]
