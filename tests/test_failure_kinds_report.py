"""The reports show the thesis's failure kinds beside waiter's (issue 23 items 2-3): the Table 6
section's kinds table per configuration and the overview's method-against-simulator paragraph with
each column's kinds. Results folders are rows written by the real write_outputs."""

from __future__ import annotations

import yaml

from waiter_cli.campaigns.failure_kinds import KINDS, kinds_table
from waiter_cli.report.folders import find_campaigns
from waiter_cli.report.overview import overview
from waiter_cli.runner.outputs import write_outputs
from waiter_cli.thesis import configurations


def _row(trial: int, conf: str, kind: str) -> dict:
    return {"trial": trial, "seed": 2026, "status": "fail" if kind else "pass", "configuration": conf,
            "failure_stage": kind and "handle_collision", "failure_reason": kind and "hit", "wall_s": 1.0,
            "failure_kind": kind, "max_tilt_deg": 0.5, "lift_height_m": 0.075, "plan_s": 0.1, "plan_length_rad": 1.0}


def _folder(root, name, profile, rows):
    d = root / name
    d.mkdir(parents=True)
    resolved = {"campaign": {"name": name, "kind": "manipulation", "profile": profile, "seed": 2026},
                "scenario": {"name": "cafe_thesis"}, "params": {}, "waiter_version": "0.1.0"}
    (d / "campaign.yaml").write_text(yaml.safe_dump(resolved))
    write_outputs(d, resolved, rows, len(rows))


def test_kinds_table_puts_the_thesiss_kinds_beside_waiters():
    rows = [_row(0, "Tray1", "handle_collision"), _row(1, "Tray1", "handle_collision"), _row(2, "Tray1", ""),
            _row(3, "Tray2", "other")]
    t = kinds_table(rows, configurations("table6_manipulation"))
    assert t.rows[0][:4] == ["Tray1", "handle_collision", 3, 2]  # the thesis's 3, waiter's 2
    assert ["", "cartesian_path", 1, 0] in t.rows and ["", "other", 0, 1] in t.rows
    assert all(r[1] in KINDS for r in t.rows) and ["Tray2", "handle_collision", 9, 0] in t.rows


def test_overview_says_what_moves_the_count_with_each_columns_kinds(tmp_path):
    _folder(tmp_path, "manipulation", "default", [_row(i, "Tray1", "") for i in range(3)])
    _folder(tmp_path, "manipulation-thesis", "thesis", [_row(0, "Tray1", "handle_collision"),
                                                         _row(1, "Tray1", "cartesian_path"), _row(2, "Tray1", "")])
    notes = overview(find_campaigns(tmp_path)).notes
    para = [n for n in notes if n.startswith("Method against simulator")]
    assert para and "simulator" in para[0] and "method changes" in para[0]
    t6 = [n for n in notes if n.startswith("Table 6 failure kinds")][0]
    assert "thesis: handle_collision 12" in t6  # Tray1 3 + Tray2 9
    assert "`default`: none" in t6 and "`thesis`: handle_collision 1, cartesian_path 1" in t6
