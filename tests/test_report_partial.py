"""A partial run (fewer trials than its campaign's configurations hold, e.g. ``--trials 4``) is
labelled "partial (k of n trials)" in the overview and in its section, and is compared only with
the thesis's configurations it ran (Tables 6, 8, 9). Folders are written by the real write_outputs
from synthetic rows, with campaign.yaml as the driver writes it."""

from __future__ import annotations

import pytest
import yaml

from waiter_cli.report.folders import find_campaigns
from waiter_cli.report.markdown import write_report
from waiter_cli.report.overview import overview
from waiter_cli.runner.outputs import write_outputs


def _row(trial: int, conf: str, ok: bool, **extra) -> dict:
    return {"trial": trial, "seed": 2026, "status": "pass" if ok else "fail", "failure_stage": "" if ok else "pick",
            "failure_reason": "" if ok else "collision with a handle", "wall_s": 1.0, "configuration": conf, **extra}


def _manip(trial: int, conf: str, ok: bool = True) -> dict:
    return _row(trial, conf, ok, max_tilt_deg=1.0, lift_height_m=0.05, plan_s=0.3, plan_length_rad=2.0)


def _folder(root, name: str, kind: str, profile: str, confs: list[tuple[str, int]], rows: list[dict]):
    d = root / name
    d.mkdir(parents=True)
    resolved = {"campaign": {"name": name, "kind": kind, "profile": profile, "seed": 2026, "trials": len(rows)},
                "params": {"configurations": [{"name": n, "scenario": "cafe", "trials": k} for n, k in confs]},
                "scenario": {"name": "cafe"}, "waiter_version": "0.1.0"}
    (d / "campaign.yaml").write_text(yaml.safe_dump(resolved, sort_keys=False))
    write_outputs(d, resolved, rows, len(rows))


TRAYS = [("Tray1", 30), ("Tray2", 30)]
T8 = [("goal between the tables", 5), ("goal too close to the wall", 5), ("path too close to the table edge", 5),
      ("obstacle added in the path", 5)]


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    root = tmp_path_factory.mktemp("results")
    # `waiter run campaign manipulation --trials 4`: Tray1's first four trials only
    _folder(root, "manipulation", "manipulation", "default", TRAYS, [_manip(i, "Tray1") for i in range(4)])
    # the thesis profile ran a small campaign in full: both trays
    _folder(root, "manipulation-thesis", "manipulation", "thesis", [("Tray1", 2), ("Tray2", 2)],
            [_manip(0, "Tray1"), _manip(1, "Tray1", False), _manip(2, "Tray2"), _manip(3, "Tray2")])
    _folder(root, "navigation_scenarios", "navigation_scenarios", "safe", T8,
            [_row(i, "goal between the tables", True, outcome="reached") for i in range(3)])
    _folder(root, "integration", "integration", "default", [("thesis start", 20), ("from the cafe", 20)],
            [_row(i, "thesis start", i != 1) for i in range(3)])
    write_report(root)
    return root


def _rows(results) -> dict[str, list]:
    return {r[1]: r for r in overview(find_campaigns(results)).rows}


def test_a_partial_run_is_compared_with_the_configurations_it_ran(results):
    rows = _rows(results)
    assert "pass, all trays" in rows  # the thesis profile's campaign ran both trays ...
    only = rows["pass, Tray1 only (the configurations run; thesis: the same configurations)"]
    assert only[2] == "24/30 = 80 % [63, 90]"  # ... the default one Tray1 only: against Tray1's 24/30, not 41/60
    assert only[3] == "4/4 = 100 % [51, 100]; partial (4 of 60 trials)" and only[4]
    assert only[5] == only[6] == ""  # the thesis profile's run is not this combination
    every = rows["pass, all trays"]
    assert every[2] == "41/60 = 68 % [56, 79]" and every[3] == every[4] == ""
    assert every[5] == "3/4 = 75 % [30, 95]"  # complete: no partial label
    assert rows["pass, Tray2"][3] == "not run" and rows["pass, Tray2"][5] == "2/2 = 100 % [34, 100]"
    assert rows["pass, Tray1"][3] == "4/4 = 100 % [51, 100]"


def test_table8_and_table9_compare_only_the_configurations_run(results):
    rows = _rows(results)
    t8 = rows["as expected, goal between the tables only (the configurations run; thesis: the same configurations)"]
    assert t8[2] == "5/5 = 100 % [57, 100]" and t8[3].startswith("3/3 = 100 %") and "partial (3 of 20 trials)" in t8[3]
    assert "as expected, all" not in rows and rows["goal too close to the wall"][3] == "not run"
    t9 = rows["pass, thesis start only (the configurations run; thesis: the same configurations)"]
    assert t9[2] == "14/20 = 70 % [48, 85]" and t9[3] == "2/3 = 67 % [21, 94]; partial (3 of 40 trials)"
    assert rows["pass, thesis start"][3] == "2/3 = 67 % [21, 94]" and rows["pass, from the cafe"][3] == "not run"


def test_the_partial_label_is_in_the_sections_and_the_compared_note(results):
    t = overview(find_campaigns(results))
    note = next(n for n in t.notes if n.startswith("Compared:"))
    assert "`manipulation` (default, partial (4 of 60 trials))" in note and "`manipulation-thesis` (thesis)," in note
    md = (results / "report.md").read_text()
    section = md.split("## manipulation\n")[1].split("## manipulation-thesis\n")[0]
    assert "**partial (4 of 60 trials)**: the campaign's configurations hold Tray1 30, Tray2 30; ran Tray1" in section
    assert "partial" not in md.split("## manipulation-thesis\n")[1].split("# Table 7")[0]


def test_own_configuration_and_interrupted_runs(tmp_path):
    # a manipulation campaign on its own scenario: one configuration running every trial (not partial),
    # compared with none of the thesis's trays
    _folder(tmp_path, "manipulation", "manipulation", "default", [("cafe_foo", 1_000_000)],
            [_manip(i, "cafe_foo") for i in range(2)])
    # a kind without configurations, interrupted after 2 of its 10 planned trials
    d = tmp_path / "selftest"
    d.mkdir()
    resolved = {"campaign": {"name": "st", "kind": "selftest", "profile": "default", "seed": 1, "trials": 10},
                "params": {}, "scenario": {"name": "cafe"}}
    (d / "campaign.yaml").write_text(yaml.safe_dump(resolved))
    write_outputs(d, resolved, [_row(i, "", True) for i in range(2)], 10)
    found = {c.name: c for c in find_campaigns(tmp_path)}
    assert found["manipulation"].partial is None and found["st"].partial == "partial (2 of 10 trials)"
    rows = _rows(tmp_path)
    mine = rows["pass: ran cafe_foo, none of the thesis's configurations"]
    assert mine[2] == "—" and mine[3] == "2/2 = 100 % [34, 100]" and mine[4] == "—"
    assert "pass, all trays" not in rows and rows["pass, Tray1"][3] == "not run"


def test_fewer_trials_than_the_campaign_file_asks_is_partial_for_a_kind_without_configurations(tmp_path):
    """`waiter run campaign perception --trials 2` (the file asks for 10): campaign.yaml records the
    file's count beside the run's, outside the fingerprint (a resume with --trials 10 is accepted),
    and the report calls the run partial."""
    from waiter_cli.campaigns.loading import load_campaign
    from waiter_cli.report.folders import load_campaign as load_folder

    short, full = load_campaign("perception", trials=2), load_campaign("perception")
    assert short.as_dict()["file_trials"] == full.campaign.trials == 10
    assert "file_trials" not in full.as_dict()
    assert short.fingerprint() == full.fingerprint()
    d = tmp_path / "perception"
    d.mkdir()
    (d / "campaign.yaml").write_text(yaml.safe_dump(short.as_dict(), sort_keys=False))
    rows = [_row(i, "", True, left_err_3d_mm=1.0, right_err_3d_mm=1.0) for i in range(2)]
    write_outputs(d, short.as_dict(), rows, 2)
    assert load_folder(d, tmp_path).partial == "partial (2 of 10 trials)"
