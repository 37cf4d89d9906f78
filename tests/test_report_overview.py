"""The report a researcher reads: the overview against the thesis (intervals, verdicts, thesis
order, profile columns), the self-contained HTML, provenance.json, and terminal tables that
stay readable at 80 columns. Results folders are synthetic rows written by the real write_outputs."""

from __future__ import annotations

import re

import numpy as np
import pytest
import yaml
from rich.console import Console

from waiter_cli.report.folders import find_campaigns
from waiter_cli.report.markdown import write_report
from waiter_cli.report.overview import THESIS_TABLES, overview
from waiter_cli.report.render import to_terminal
from waiter_cli.report.stats import bootstrap_mean, fisher_verdict, mean_text, rate_text, welch_verdict, wilson
from waiter_cli.report.table import Table
from waiter_cli.runner.outputs import write_outputs
from waiter_cli.runner.provenance import FIELDS, PACKAGES

LONG_REASON = "left handle error 31.2 mm > 12.5 mm; right handle error 40.0 mm > 12.5 mm (outermost point)"


def _perception_row(trial: int, err: float | None) -> dict:
    ok = err is not None
    row = {"trial": trial, "seed": 2026, "status": "pass" if ok else "fail", "failure_stage": "" if ok else "perception",
           "failure_reason": "" if ok else LONG_REASON, "wall_s": 1.5}
    for side in ("left", "right"):
        for a in "xyz":
            row[f"{side}_actual_{a}"] = 0.5645
            row[f"{side}_computed_{a}"] = 0.5645 + (err or 0) / 1000 if ok else float("nan")
        for a in ("x", "y", "z", "3d"):
            row[f"{side}_err_{a}_mm"] = err if ok else float("nan")
    return row


def _nav_row(trial: int) -> dict:
    return {"trial": trial, "seed": 7, "status": "pass", "failure_stage": "", "failure_reason": "", "wall_s": 2.0,
            "goal_x": 2.0, "goal_y": 5.25, "goal_theta": 1.5708, "achieved_x": 2.001, "achieved_y": 5.251,
            "achieved_theta": 1.57, "pos_error_mm": 1.4 + 0.1 * trial, "yaw_error_rad": 0.001, "nav_time_s": 20.0,
            "path_length_m": 6.0, "collisions": 0, "reached": True, "drive_wall_s": 5.0, "max_speed": 1.8}


def _folder(root, name: str, kind: str, profile: str, rows: list[dict], world: bool = False):
    d = root / name
    d.mkdir(parents=True)
    resolved = {"campaign": {"name": name, "kind": kind, "profile": profile, "seed": rows[0]["seed"] if rows else 1},
                "scenario": {"name": "cafe"}, "params": {"map": "no-such-map"}, "waiter_version": "0.1.0"}
    if world:
        resolved["world"] = {"name": "cafe"}
    (d / "campaign.yaml").write_text(yaml.safe_dump(resolved))  # as the driver's prepare() does
    write_outputs(d, resolved, rows, len(rows))
    return d


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    root = tmp_path_factory.mktemp("results")
    _folder(root, "perception", "perception", "default", [_perception_row(0, 0.5), _perception_row(1, 0.7)])
    _folder(root, "perception-thesis", "perception", "thesis", [_perception_row(0, None), _perception_row(1, 25.0)])
    _folder(root, "navigation-fast", "navigation", "fast", [_nav_row(i) for i in range(3)], world=True)
    _folder(root, "st", "selftest", "default", [{"trial": 0, "seed": 3, "status": "pass", "failure_stage": "",
                                                  "failure_reason": "", "wall_s": 0.1, "draw_a": 0.2}])
    write_report(root)
    return root


def test_wilson_interval():
    assert tuple(round(x, 3) for x in wilson(14, 20)) == (0.481, 0.855)
    assert rate_text(14, 20) == "14/20 = 70 % [48, 85]"


def test_no_trials_gives_no_interval_and_no_crash():
    assert wilson(0, 0) is None and bootstrap_mean([]) is None
    assert rate_text(0, 0) == "—" and mean_text([float("nan")]) == "—"
    v = fisher_verdict(0, 0, 14, 20)
    assert v.word is None and v.text() == "—"
    assert welch_verdict([], [1.0, 2.0]).text() == "—"


def test_fisher_and_welch_verdicts_on_clear_cases():
    assert fisher_verdict(30, 30, 10, 30).word == "better"
    assert fisher_verdict(5, 30, 28, 30).word == "worse"
    assert fisher_verdict(24, 30, 24, 30).word == "no difference"
    assert fisher_verdict(30, 30, 10, 30).text() == "**better**\u00a0(p\u00a0<\u00a00.001)"  # kept on one line
    assert fisher_verdict(24, 30, 24, 30).text() == "no\u00a0difference\u00a0(p\u00a0=\u00a01)"
    thesis = [18.0, 20.0, 22.0, 19.0, 21.0]
    assert welch_verdict([1.0, 1.2, 0.9, 1.1], thesis).word == "better"  # errors: lower is better
    assert welch_verdict([40.0, 42.0, 41.0], thesis).word == "worse"
    assert welch_verdict([19.0, 21.0, 20.5, 18.5], thesis).word == "no difference"


def test_bootstrap_interval_is_seeded_and_holds_the_mean():
    a = np.random.default_rng(1).normal(10, 2, 20)
    lo, hi = bootstrap_mean(a)
    assert lo < a.mean() < hi and (lo, hi) == bootstrap_mean(a) and hi - lo < 4


def test_overview_lists_the_thesis_tables_in_order_with_the_profile_columns(results):
    t = overview(find_campaigns(results))
    assert t.columns[2:] == ["thesis", "waiter, default profile", "vs thesis", "waiter, thesis profile", "vs thesis"]
    labels = [re.sub(r"\]\(.*", "", r[0]).lstrip("[") for r in t.rows if r[0]]
    assert labels == [s.label for s in THESIS_TABLES] == [
        "Table 5: perception", "Table 6: manipulation", "Table 7: navigation repeatability",
        "Table 8: navigation scenarios", "Table 9: integration"]
    rows = {(r[1]): r for r in t.rows}
    found = rows["both handles found"]
    assert found[2] == "10/10 = 100 % [72, 100]"
    assert found[3].startswith("2/2 = 100 %") and found[5].startswith("1/2 = 50 %")  # default | thesis profile
    left = rows["left handle 3D error (mm)"]
    assert re.fullmatch(r"0\.6 ± 0\.1 \[0\.5, 0\.7\]", left[3]) and left[4].startswith("**better**")  # vs the thesis's 18.3 mm
    assert left[5].startswith("25.0 [25.0, 25.0], n=1") and left[6] == "—"  # one value: no test
    pos = rows["position error (mm)"]  # navigation ran only under `fast`, the thesis's profile
    assert rows["pass (goal reached)"][3] == "not run" and pos[5].startswith("1.5 ± 0.1 [") and "better" in pos[6]
    assert rows["pass, Tray1"][2] == "24/30 = 80 % [63, 90]" and rows["pass, all trays"][3] == "not run"
    assert rows["goal too close to the wall"][2].startswith("5/5")  # the thesis's required refusal
    integration = [r for r in t.rows if r[0].startswith("[Table 9")][0]
    assert integration[2] == "14/20 = 70 % [48, 85]" and integration[3] == integration[5] == "not run"
    assert any("Welch" in n for n in t.notes) and any("Fisher" in n for n in t.notes)


def test_report_sections_follow_the_thesis_tables(results):
    text = (results / "report.md").read_text()
    heads = [line for line in text.splitlines() if line.startswith("# ")]
    assert heads == ["# waiter report", "# Table 5: perception", "# Table 6: manipulation",
                     "# Table 7: navigation repeatability", "# Table 8: navigation scenarios",
                     "# Table 9: integration", "# Other campaigns"]
    t5 = text.split("# Table 5: perception")[1].split("# Table 6")[0]
    assert t5.index("## perception\n") < t5.index("## perception-thesis\n")
    assert "[perception/trials.csv](perception/trials.csv)" in t5
    assert "Not run: no campaign of kind `integration`" in text
    assert "## st\n" in text.split("# Other campaigns")[1]
    assert "![variation](perception/plots/variation.png)" in text


def test_html_folds_the_trials_and_embeds_the_images(results):
    page = (results / "report.html").read_text()
    assert "<details><summary>Handle positions in base_footprint (m), as in the thesis&#x27;s Table 5 (2 rows)" \
           "</summary><div class=\"wide\"><table>" in page
    assert "<details><summary>Provenance (" in page
    imgs = re.findall(r'<img src="([^"]*)"', page)
    assert imgs and all(s.startswith("data:image/png;base64,iVBOR") for s in imgs)
    assert '<h1 id="table-5-perception">' in page and 'href="#table-5-perception"' in page


def test_provenance_json_has_the_fields(results):
    import json

    p = json.loads((results / "navigation-fast" / "provenance.json").read_text())
    assert set(FIELDS) <= set(p)
    assert set(p["packages"]) == {name for name, _ in PACKAGES} and p["packages"]["numpy"] == np.__version__
    assert p["git_commit"] is None or re.fullmatch(r"[0-9a-f]{40}", p["git_commit"])
    assert p["wall_s_trials"] == 6.0 and p["trials"] == 3 and p["seed"] == 7 and p["trial_seeds"] == [7]
    assert 0 <= p["elapsed_s"] < 600 and p["cpu_count"] >= 1 and p["python"].split()[-1].count(".") == 2
    md = (results / "report.md").read_text().split("## navigation-fast")[1]
    assert "| numpy | " + np.__version__ + " |" in md and "6.0 s summed over 3 trials" in md


def _console80(blocks) -> list[str]:
    console = Console(width=80, record=True, color_system=None)
    for r in to_terminal(blocks):
        console.print(r)
    return console.export_text().splitlines()


def test_terminal_tables_fit_80_columns_with_long_reasons_as_notes():
    from waiter_cli.campaigns.registry import get_kind

    reason = "hit table_3 (tray_table) at 1.62 m/s while passing the table edge on the way"
    rows = [{**_nav_row(i), "configuration": "path too close to the table edge", "expect": "reach",
             "outcome": "collision" if i else "reached", "status": "fail" if i else "pass",
             "failure_stage": "collision" if i else "", "failure_reason": reason if i else ""} for i in range(3)]
    res = {"campaign": {"name": "n", "kind": "navigation_scenarios", "profile": "fast", "seed": 7}}
    [table8] = get_kind("navigation_scenarios").terminal_table(rows, res)
    lines = _console80([table8])
    assert max(len(line) for line in lines) <= 80
    text = "\n".join(lines)
    first_note = next(i for i, line in enumerate(lines) if line.startswith("[1] "))
    assert any(re.search(r" \[1\]\s*$", line) for line in lines[:first_note])  # the cell shows the reference ...
    note = " ".join(" ".join(lines[first_note:]).split())
    assert note.startswith(f"[1] 2x collision: {reason}")  # ... and the note below the table holds the reason
    assert "path too close to" in text and "configuration" in text and "collisions" in text  # no header cut
    assert len(lines) < 25, text  # no cell wrapped into a dozen lines
    short = Table(["trial", "reason"], [[0, "short reason"], [1, LONG_REASON], [2, LONG_REASON]], notes=["own note"])
    lines = _console80([short])
    assert sum(line.startswith("[1] ") for line in lines) == 1 and "[2]" not in "\n".join(lines)
    assert any("short reason" in line for line in lines) and lines[-1] == "own note"
