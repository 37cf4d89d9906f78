"""The CLI's other commands on real (small) runs: list, run trial, report, show."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from waiter_cli.cli import app

CAMPAIGN = """\
name: st
kind: selftest
scenario: {world: cafe, tray: null}
trials: 3
seed: 3
"""


def invoke(*args):
    return CliRunner().invoke(app, list(args))


def test_list_names_the_shipped_things():
    res = invoke("list")
    assert res.exit_code == 0
    for name in ("perception", "cafe", "tray1", "tray2", "phoebe", "selftest"):
        assert name in res.output


def test_run_trial_reproduces_the_campaign_row(tmp_path, write_yaml):
    f = write_yaml("c.yaml", CAMPAIGN)
    assert invoke("run", "campaign", str(f), "--out", str(tmp_path)).exit_code == 0
    import csv

    rows = list(csv.DictReader(open(tmp_path / "st" / "trials.csv")))
    res = invoke("run", "trial", str(f), "--trial", "2")
    assert res.exit_code == 0, res.output
    row = json.loads(res.output)
    assert row["trial"] == 2
    assert repr(row["draw_a"]) == rows[2]["draw_a"]
    assert row["status"] == rows[2]["status"]


def test_report_collects_campaigns(tmp_path, write_yaml):
    f = write_yaml("c.yaml", CAMPAIGN)
    assert invoke("run", "campaign", str(f), "--out", str(tmp_path / "res")).exit_code == 0
    res = invoke("report", str(tmp_path / "res"))
    assert res.exit_code == 0, res.output
    text = (tmp_path / "res" / "report.md").read_text()
    assert "## st" in text and "| trials | pass | fail | error |" in text
    page = (tmp_path / "res" / "report.html").read_text()
    assert "<h2>st</h2>" in page and '<th style="text-align:right">trials</th>' in page
    tex = (tmp_path / "res" / "st" / "table.tex").read_text()  # written with table.md by the run
    assert r"\begin{tabular}{rrrr}" in tex and r"\textbf{trials} & \textbf{pass}" in tex


def test_report_on_empty_folder_is_a_user_error(tmp_path):
    res = invoke("report", str(tmp_path))
    assert res.exit_code == 2 and "no campaign results" in res.output


def test_show_writes_a_picture(tmp_path):
    out = tmp_path / "scene.png"
    res = invoke("show", "cafe", "--out", str(out))
    assert res.exit_code == 0, res.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 50_000


def test_show_unknown_scenario(tmp_path):
    res = invoke("show", "atlantis", "--out", str(tmp_path / "x.png"))
    assert res.exit_code == 2 and "atlantis" in res.output


def test_show_writes_into_results_by_default(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = invoke("show", "cafe")
    assert res.exit_code == 0, res.output
    assert res.output == "wrote results/show/cafe.png\n"
    assert (tmp_path / "results/show/cafe.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]  # no scene.png beside it


def test_show_out_inside_a_file_is_a_user_error(tmp_path):
    (tmp_path / "f").write_text("x")
    res = invoke("show", "cafe", "--out", str(tmp_path / "f" / "x.png"))
    assert res.exit_code == 2 and "is a folder or inside a file" in res.output
