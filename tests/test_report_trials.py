"""One trial numbering everywhere: every per-trial table (table.md, tables.json, the report) labels
a trial by its index in trials.csv (from 0), the number ``waiter run trial FILE --trial N`` takes;
the thesis's own tests keep its 1..10 under a header saying so."""

from __future__ import annotations

import csv
import json

import pytest
import yaml
from test_report_kinds import EXTRA

from waiter_cli.report.markdown import write_report
from waiter_cli.runner.outputs import write_outputs

TRIALS = (3, 7)  # not 0, 1: a table counting from 1 would show 4, 8 (or 1, 2)


def _rows(kind: str) -> list[dict]:
    rows = []
    for trial, ok in zip(TRIALS, (True, False)):
        row = {"trial": trial, "seed": 5, "status": "pass" if ok else "fail",
               "failure_stage": "" if ok else "perception", "failure_reason": "" if ok else "handles not found",
               "wall_s": 1.0}
        rows.append({**row, **EXTRA.get(kind, lambda ok: {})(ok or kind.startswith("navigation"))})  # a pose to plot
    return rows


def _folder(root, kind: str, profile: str):
    d = root / f"{kind}-{profile}"
    d.mkdir(parents=True)
    resolved = {"campaign": {"name": d.name, "kind": kind, "profile": profile, "seed": 5, "trials": 10},
                "params": {"map": "no-such-map"}, "scenario": {"name": "cafe"}, "waiter_version": "0.1.0"}
    if kind.startswith("navigation"):
        resolved["world"] = {"name": "cafe"}  # the navigation plots load the world by name
    (d / "campaign.yaml").write_text(yaml.safe_dump(resolved))
    write_outputs(d, resolved, _rows(kind), 10)
    return d


KINDS = [("perception", "thesis"), ("manipulation", "default"), ("navigation", "safe"),
         ("navigation_scenarios", "safe"), ("integration", "default")]


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    root = tmp_path_factory.mktemp("results")
    for kind, profile in KINDS:
        _folder(root, kind, profile)
    write_report(root)
    return root


def _trial_tables(d) -> list[dict]:
    """The tables of tables.json with a per-trial column ("trial" or "test")."""
    blocks = json.loads((d / "tables.json").read_text())["blocks"]
    return [b for b in blocks if b.get("type") == "table" and b["columns"] and b["columns"][0] in ("trial", "test")]


@pytest.mark.parametrize("kind,profile", KINDS)
def test_per_trial_tables_use_the_trials_csv_index(results, kind, profile):
    d = results / f"{kind}-{profile}"
    with open(d / "trials.csv") as fh:
        in_csv = [int(r["trial"]) for r in csv.DictReader(fh)]
    assert in_csv == list(TRIALS)
    tables = _trial_tables(d)
    assert tables, f"{kind}: no per-trial table"
    for t in tables:
        assert t["columns"][0] == "trial", t["caption"]  # never "test" for waiter's own trials
        assert [int(r[0]) for r in t["rows"]] == in_csv, t["caption"]
    from waiter_cli.campaigns.registry import get_kind

    resolved = yaml.safe_load((d / "campaign.yaml").read_text())
    for b in get_kind(kind).terminal_table(_rows(kind), resolved):  # what `waiter run campaign` prints
        if getattr(b, "columns", None) and b.columns[0] in ("trial", "test"):
            assert b.columns[0] == "trial" and [r[0] for r in b.rows] == in_csv
    md = (d / "table.md").read_text()
    for trial in TRIALS:
        assert f"| {trial} |" in md


def test_the_thesis_tests_keep_their_numbers_under_a_header_that_says_so(results):
    d = results / "perception-thesis"
    blocks = json.loads((d / "tables.json").read_text())["blocks"]
    thesis = next(b for b in blocks if b.get("type") == "table" and b["columns"][0] == "thesis test")
    assert [int(r[0]) for r in thesis["rows"]] == list(range(1, 11))
    ours = next(b for b in blocks if b.get("type") == "table" and b["columns"][0] == "trial")
    assert any("waiter run trial FILE --trial N" in n for n in ours["notes"])
    report = (results / "report.md").read_text()
    assert "| thesis test |" in report and "| trial | left_actual_x |" in report
