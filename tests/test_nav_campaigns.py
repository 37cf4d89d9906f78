"""The navigation campaign kinds end to end through the CLI, on short drives in the cafe:
Table 7 and Table 8 columns, the same rows with one or two workers, a refused goal."""

from __future__ import annotations

import csv

from typer.testing import CliRunner

from waiter_cli.cli import app

TABLE7 = """\
name: nav_short
kind: navigation
scenario: nav_cafe
trials: 2
seed: 11
params:
  goal: {x: -2.68, y: 1.1, yaw: -0.5708}
"""

TABLE8 = """\
name: nav_conf
kind: navigation_scenarios
scenario: nav_cafe
trials: 2
seed: 11
params:
  runs_per_configuration: 1
  configurations:
    - {name: goal too close to the wall, scenario: nav_near_wall, goal: {x: -3.38, y: -2.15, yaw: -1.5708}, outcome: refuse}
    - {name: goal between the tables, scenario: nav_cafe, goal: {x: -2.68, y: 1.1, yaw: -0.5708}}
"""


def run(path, out, workers):
    res = CliRunner().invoke(app, ["run", "campaign", str(path), "--out", str(out), "--workers", str(workers)])
    assert res.exit_code == 0, res.output
    return res


def rows(folder):
    return list(csv.DictReader(open(folder / "trials.csv")))


def test_table7_rows_same_with_one_or_two_workers(tmp_path, write_yaml):
    f = write_yaml("nav.yaml", TABLE7)
    run(f, tmp_path / "a", 2)
    run(f, tmp_path / "b", 1)
    a, b = rows(tmp_path / "a" / "nav_short"), rows(tmp_path / "b" / "nav_short")
    thesis = "goal_x goal_y goal_theta achieved_x achieved_y achieved_theta".split()
    assert set(thesis + ["collisions", "pos_error_mm", "yaw_error_rad"]) <= set(a[0])
    strip = lambda r: {k: v for k, v in r.items() if not k.endswith("_s")}  # noqa: E731  (timings differ)
    assert [strip(r) for r in a] == [strip(r) for r in b]
    for r in a:
        assert r["status"] == "pass" and r["collisions"] == "0", r
        assert float(r["pos_error_mm"]) < 20 and float(r["yaw_error_rad"]) < 0.02
    d = tmp_path / "a" / "nav_short"
    assert "Reached 2/2" in (d / "table.md").read_text() and (d / "table.tex").exists()
    assert len(list((d / "plots").glob("*.png"))) >= 2


def test_table8_refused_goal_is_a_pass_with_its_reason(tmp_path, write_yaml):
    f = write_yaml("conf.yaml", TABLE8)
    run(f, tmp_path, 2)
    r = {row["configuration"]: row for row in rows(tmp_path / "nav_conf")}
    wall = r["goal too close to the wall"]
    assert wall["status"] == "pass" and wall["outcome"] == "refused" and wall["expected_outcome"] == "refuse"
    assert "inflated zone" in wall["refusal_reason"] and wall["failure_reason"] == ""
    assert r["goal between the tables"]["status"] == "pass"
    assert "| goal too close to the wall | 1 | 0 | 1 |" in (tmp_path / "nav_conf" / "table.md").read_text()
