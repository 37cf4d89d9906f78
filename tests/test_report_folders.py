"""``waiter report``: the report is built from each folder's tables.json; a folder from an
older waiter (table.md only) is named in the report, not a crash."""

from __future__ import annotations

import json

import yaml

from waiter_cli.report.markdown import write_report
from waiter_cli.report.table import Heading, Table, from_dict
from waiter_cli.runner.outputs import write_tables

SUMMARY = {"trials": 2, "finished": 2, "pass": 1, "fail": 1, "error": 0, "failures": {"draw: too high": 1}}


def _folder(root, name: str, with_json: bool):
    d = root / name
    (d / "plots").mkdir(parents=True)
    resolved = {"campaign": {"name": name, "kind": "selftest", "profile": "default", "seed": 3},
                "scenario": {"name": "cafe"}, "waiter_version": "0.0"}
    (d / "campaign.yaml").write_text(yaml.safe_dump(resolved))
    (d / "summary.json").write_text(json.dumps(SUMMARY))
    (d / "plots" / "draws.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    if with_json:
        write_tables(d, resolved, [Heading("Counts", 2), Table(["trials", "pass"], [[2, 1]], caption="All:")])
    else:
        (d / "table.md").write_text("# old\n\n| trials |\n|---:|\n| 2 |\n")
    return d


def test_tables_json_holds_the_title_and_the_document(tmp_path):
    d = _folder(tmp_path, "new", True)
    doc = from_dict(json.loads((d / "tables.json").read_text()))
    assert doc[0] == Heading("new (selftest, profile default)", 1) and doc[2].rows == [[2, 1]]
    assert (d / "table.md").read_text().startswith("# new (selftest, profile default)\n\n## Counts\n")
    assert r"\begin{tabular}{rr}" in (d / "table.tex").read_text()


def test_report_from_tables_json_and_from_an_old_folder(tmp_path):
    _folder(tmp_path, "new", True)
    _folder(tmp_path, "old", False)
    text = write_report(tmp_path).read_text()
    assert text.startswith("# waiter report\n\n2 campaign folders under ")
    others = text.split("\n# Other campaigns\n")[1]  # selftest is no thesis table
    assert others.startswith("\n## new\n\nkind `selftest`, profile `default`")
    assert "### Counts\n\nAll:\n\n| trials | pass |\n|---:|---:|\n| 2 | 1 |" in text
    assert "# new (selftest" not in text  # the folder's title is the section heading
    assert "**1 pass, 1 fail, 0 error** of 2 finished trials (2 planned)" in text
    assert "Failures:\n\n- draw: too high (1)" in text and "![draws](new/plots/draws.png)" in text
    assert "## old" in text and "[old/table.md](old/table.md)" in text and "| 2 |" not in text.split("## old")[1]
    page = (tmp_path / "report.html").read_text()
    assert "<h3>Counts</h3>" in page and '<a href="old/table.md">old/table.md</a>' in page
    assert '<img src="data:image/png;base64,iVBORw0KGgo=" alt="draws">' in page  # embedded: the page can be mailed
    assert "No `provenance.json` in this folder" in text  # written by hand here, not by write_outputs
