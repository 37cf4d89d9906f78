"""The perception campaign end to end: rendered cloud -> pipeline -> scored Table 5 rows."""

from __future__ import annotations

import csv
import json

import pytest
import yaml
from typer.testing import CliRunner

from waiter_cli.cli import app
from waiter_cli.campaigns.loading import load_campaign
from waiter_cli.paths import REPO_ROOT
from waiter_cli.runner.worker import quiet_fds, run_one

SMALL_CAMERA = "sensors: {camera: {width: 320, height: 240}}"


def campaign_text(scenario_extra: str = "", trials: int = 2, params: str = "{}", profile: str = "default"):
    return f"""\
name: pc
kind: perception
scenario:
  extends: cafe
  {SMALL_CAMERA}
{scenario_extra}
trials: {trials}
seed: 5
profile: {profile}
params: {params}
"""


def one_row(path, trial=0):
    with quiet_fds():
        row, _ = run_one(load_campaign(str(path)), trial)
    return row


def test_campaign_writes_table5_rows_and_plots(tmp_path, write_yaml):
    # the perfect robot (``ideal``): the pipeline's own accuracy; calibration errors add 5-15 mm (docs/fidelity.md)
    f = write_yaml("pc.yaml", campaign_text(trials=2, profile="ideal"))
    res = CliRunner().invoke(app, ["run", "campaign", str(f), "--out", str(tmp_path / "out"), "--workers", "2"])
    assert res.exit_code == 0, res.output
    d = tmp_path / "out" / "pc"
    rows = list(csv.DictReader(open(d / "trials.csv")))
    thesis_cols = open(REPO_ROOT / "waiter_cli/thesis/table5_perception.csv").readline().strip().split(",")[1:]
    assert set(thesis_cols) <= set(rows[0])
    for r in rows:
        assert r["status"] == "pass", r
        for side in ("left", "right"):
            assert float(r[f"{side}_err_3d_mm"]) <= 5.0
        assert int(r["n_left"]) > 10 and int(r["n_right"]) > 10
    assert (d / "plots" / "variation.png").stat().st_size > 10_000
    assert (d / "plots" / "segmented_cloud.png").stat().st_size > 10_000
    table = (d / "table.md").read_text()
    assert "left_actual_x" in table and "thesis mean" in table
    summary = json.loads((d / "summary.json").read_text())
    assert summary["pass"] == 2 and summary["kind"]["left_err_3d_mm"]["found"] == 2


def test_same_seed_identical_rows(tmp_path, write_yaml):
    f = write_yaml("pc.yaml", campaign_text(trials=1))
    a, b = one_row(f), one_row(f)
    strip = lambda r: {k: v for k, v in r.items() if not k.endswith("_s")}  # noqa: E731
    assert strip(a) == strip(b)
    f2 = write_yaml("pc2.yaml", campaign_text(trials=1).replace("seed: 5", "seed: 6"))
    assert strip(one_row(f2))["left_computed_z"] != strip(a)["left_computed_z"]


def test_pipeline_follows_the_tray_not_ground_truth(tmp_path, write_yaml):
    """Move the tray and raise its table: the computed handles move with the real ones."""
    world = yaml.safe_load(open(REPO_ROOT / "scenarios/worlds/cafe.yaml"))
    world["table_types"]["small"]["height"] = 0.687
    wpath = write_yaml("cafe_high.yaml", yaml.safe_dump(world))
    base = one_row(write_yaml("a.yaml", campaign_text(trials=1, profile="ideal")))  # the perfect robot
    extra = f"  world: {wpath}\n  tray: {{pose: {{x: 2.03, y: 5.93, yaw: 0.09}}}}"
    moved = one_row(write_yaml("b.yaml", campaign_text(extra, trials=1, profile="ideal")))
    assert moved["status"] == "pass", moved
    for side in ("left", "right"):
        assert moved[f"{side}_actual_z"] - base[f"{side}_actual_z"] == pytest.approx(0.05, abs=0.002)
        shift = abs(moved[f"{side}_actual_y"] - base[f"{side}_actual_y"]) + abs(
            moved[f"{side}_actual_x"] - base[f"{side}_actual_x"])
        assert shift > 0.02
        assert moved[f"{side}_err_3d_mm"] <= 5.0


@pytest.mark.parametrize("extra", [
    "  tray: null",
    "  tray: {table: cafe_table_1, pose: {x: 2.4, y: -1.6}}",  # far away, out of the camera's crop
])
def test_no_tray_in_view_is_a_fail_row(tmp_path, write_yaml, extra):
    row = one_row(write_yaml("pc.yaml", campaign_text(extra, trials=1)))
    assert row["status"] == "fail"
    assert row["failure_stage"] == "perception"
    assert row["failure_reason"] == "no tray cluster"


@pytest.mark.parametrize("params, needle", [
    ("{pipeline: {voxel: {leaf: -0.01}}}", "leaf"),
    ("{pipeline: {crop: {x: [1.0, 0.5]}}}", "crop box is empty"),
    ("{pipeline: {cluster: {tolerance: 0}}}", "params.pipeline.cluster.tolerance"),
    ("{tolerance_m: -1}", "params.tolerance_m"),
])
def test_invalid_pipeline_parameters_are_rejected(tmp_path, write_yaml, params, needle):
    f = write_yaml("pc.yaml", campaign_text(params=params))
    res = CliRunner().invoke(app, ["validate", str(f)])
    assert res.exit_code == 2
    assert needle in res.output and "pc.yaml" in res.output
    assert len(res.output.strip().splitlines()) == 1


def test_thesis_profile_uses_outermost_rule(tmp_path, write_yaml):
    f = write_yaml("pc.yaml", campaign_text(trials=1, profile="thesis"))
    row = one_row(f)
    assert row["n_voxel"] < row["n_raw"]  # down-sampled before the crop (PCL order)
    # the outermost point sits on the handle's end lip: |y| is the largest of all tray points
    assert abs(row["left_computed_y"] - row["left_actual_y"]) < 0.006
    assert row["left_err_3d_mm"] > 1.0
