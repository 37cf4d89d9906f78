"""Every registered kind's tables() and terminal_table() give a document that renders in all
four formats and survives tables.json, for a passed and a failed trial (and no trials)."""

from __future__ import annotations

import json

import pytest
from rich.console import Console

from waiter_cli.campaigns.registry import get_kind, kind_names
from waiter_cli.report.render import to_html, to_latex, to_markdown, to_terminal
from waiter_cli.report.table import TYPES, Table, from_dict, to_dict

NAN = float("nan")
REASON = "handles not found (3 points_x & 5% < 1 | 2)"


def _handles(ok: bool) -> dict:
    out = {}
    for side in ("left", "right"):
        for a in "xyz":
            out[f"{side}_actual_{a}"] = 0.5645
            out[f"{side}_computed_{a}"] = 0.5671 if ok else NAN
        for a in ("x", "y", "z", "3d"):
            out[f"{side}_err_{a}_mm"] = 2.6 if ok else NAN
    return out


def _drive(ok: bool) -> dict:
    return {"goal_x": 2.0, "goal_y": 5.25, "goal_theta": 1.5708, "achieved_x": 1.985,
            "achieved_y": 5.215 if ok else None, "achieved_theta": 1.562, "pos_error_mm": 38.1 if ok else NAN,
            "yaw_error_rad": 0.0088, "loc_error_mm": 12.0, "nav_time_s": 21.5, "path_length_m": 6.02,
            "collisions": 0 if ok else 1, "reached": ok, "drive_wall_s": 9.3, "max_speed": 0.35}


EXTRA = {  # the columns each kind's report reads, besides the base columns
    "perception": _handles,
    "manipulation": lambda ok: {"configuration": "Tray1" if ok else "Tray2", "max_tilt_deg": 1.2 if ok else 0.0,
                                "lift_height_m": 0.05 if ok else NAN, "plan_s": 0.31, "plan_length_rad": 2.4},
    "navigation": _drive,
    "navigation_scenarios": lambda ok: {**_drive(ok), "configuration": "goal too close to the wall",
                                        "expected_outcome": "refuse", "outcome": "refused" if ok else "collision",
                                        "refusal_reason": "goal in the inflated zone" if ok else ""},
}


def synthetic_rows(kind: str) -> list[dict]:
    rows = []
    for trial, ok in ((0, True), (1, False)):
        row = {"trial": trial, "seed": 5, "status": "pass" if ok else "fail",
               "failure_stage": "" if ok else "perception", "failure_reason": "" if ok else REASON,
               "wall_s": 3.5 + trial}
        rows.append({**row, **EXTRA.get(kind, lambda ok: {})(ok)})
    return rows


def resolved(kind: str, profile: str) -> dict:
    return {"campaign": {"name": "demo", "kind": kind, "profile": profile, "seed": 5},
            "params": {}, "world": {"name": "cafe"}, "scenario": {"name": "cafe"}}


def _check(doc) -> str:
    assert isinstance(doc, list) and doc, doc
    assert all(isinstance(b, tuple(TYPES.values())) for b in doc), doc
    assert any(isinstance(b, Table) for b in doc)
    md = to_markdown(doc)
    to_latex(doc)
    to_html(doc, "t")
    console = Console(width=120, record=True, color_system=None)
    for r in to_terminal(doc):
        console.print(r)
    assert console.export_text().strip()
    back = from_dict(json.loads(json.dumps(to_dict(doc), allow_nan=False)))
    assert to_markdown(back) == md
    return md


def test_every_kind_is_covered():
    assert set(EXTRA) <= set(kind_names())


@pytest.mark.parametrize("name", kind_names())
@pytest.mark.parametrize("profile", ["thesis", "default"])
def test_tables_render_in_every_format(name, profile):
    kind = get_kind(name)
    rows = synthetic_rows(name)
    md = _check(kind.tables(rows, resolved(name, profile)))
    assert name not in EXTRA or "handles not found" in md  # the failed trial's reason is in the full document
    _check(kind.terminal_table(rows, resolved(name, profile)))
    _check(kind.tables([], resolved(name, profile)))


def test_terminal_tables_are_the_documented_views():
    res = resolved("navigation_scenarios", "fast")
    [conf] = get_kind("navigation_scenarios").terminal_table(synthetic_rows("navigation_scenarios"), res)
    assert conf.columns[0] == "configuration" and conf.rows[0][:3] == ["goal too close to the wall", 2, 0]
    assert conf.notes and conf.notes[0].startswith("'as expected'")
    full = get_kind("navigation").tables(synthetic_rows("navigation"), res)
    term = get_kind("navigation").terminal_table(synthetic_rows("navigation"), res)
    summary = [b for b in full if type(b).__name__ == "Paragraph" and b.text.startswith("Reached")]
    assert summary and summary[0] in term and len(term[0].columns) < len(full[0].columns)


def test_the_navigation_plots_survive_a_campaign_whose_every_trial_is_an_error(tmp_path):
    from waiter_cli.campaigns.navigation.report import nav_plots

    rows = [{"trial": i, "seed": 1, "status": "error", "failure_stage": "exception", "failure_reason": "boom",
             "wall_s": 0.1} for i in range(2)]
    resolved = {"campaign": {"name": "n", "kind": "navigation", "profile": "safe"}, "params": {"map": ""},
                "world": {"name": "cafe"}}
    written = nav_plots(rows, tmp_path, resolved, tmp_path / "artifacts", scatter=True)
    assert [p.name for p in written] == ["paths.png"]  # the map is drawn; no poses to scatter
