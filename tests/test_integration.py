"""The integration kind: a short trial end to end (align, pick, carry, place) whose row is the
same in fresh processes with 1 or 2 workers, and a failure injected in one leaf."""

from __future__ import annotations

import json
import subprocess
import sys

from helpers import rows_without_timing
from waiter_cli.campaigns.base import TrialContext
from waiter_cli.campaigns.loading import load_campaign


def _yaml(tmp_path, name, scenario, trials=1, extra=""):
    f = tmp_path / f"{name}.yaml"
    f.write_text(f"name: {name}\nkind: integration\nscenario: {scenario}\ntrials: {trials}\nseed: 5\n"
                 f"keep_artifacts: {trials}\n"
                 f"params:\n  configurations:\n    - {{name: short, scenario: {scenario}, trials: {trials}}}\n"
                 f"  place: {{table: tray_table}}\n  move_back: {{speed: 0.2, seconds: 1.0}}\n{extra}")
    return f


LOOK_AWAY = "  look: {pan: 0.0, tilt: 0.4}\n"  # the camera above the tray: no handle in view


def test_handles_out_of_view_fail_detecthandles_after_three_tries(tmp_path):
    from waiter_cli.campaigns.integration.report import integration_tables
    from waiter_cli.campaigns.registry import get_kind
    from waiter_cli.report.render import to_html, to_markdown

    r = load_campaign(str(_yaml(tmp_path, "hidden", "integration_short", extra=LOOK_AWAY)))
    out = get_kind("integration").run_trial(TrialContext(0, r.campaign.seed, r))
    assert out.status == "fail"
    assert out.failure_stage == "DetectHandles"
    assert out.failure_reason.startswith("perception: handles not found")
    assert out.metrics["bt_path"] == "LookAtTheTray>DetectHandlesx3!"
    bt = json.loads(bytes(out.artifacts["bt_json"]).decode())
    changes = [(e["path"], e["new"]) for e in bt["events"]]
    assert ("ServeTray/RetryUntilSuccessful/DetectHandles", "FAILURE") in changes
    assert changes[-1] == ("ServeTray", "FAILURE")
    assert "DetectHandles" in bt["tree"]
    # the failure class's final tree: py_trees' HTML tree in the page, its unicode tree in Markdown
    row = {"trial": 0, "status": out.status, "failure_stage": out.failure_stage,
           "failure_reason": out.failure_reason, **out.metrics}
    blocks = integration_tables([row], {"params": r.params.model_dump(mode="json")})
    page, md = to_html(blocks), to_markdown(blocks)
    assert "DetectHandles [<text style=\"color:red;\">" in page
    assert "```\n" in md and "DetectHandles [✕]" in md and "<text" not in md


def test_a_short_carry_end_to_end_same_row_in_fresh_processes_with_one_or_two_workers(tmp_path):
    """Trial 0 of the same campaign run with 1 worker (alone) and with 2 (beside trial 1): align,
    pick, back up, carry to the tray table's stance and place it back, the same row."""
    f = _yaml(tmp_path, "short", "integration_short", trials=2)
    for w, more in ((2, []), (1, ["--trials", "1"])):
        subprocess.run([sys.executable, "-m", "waiter_cli", "run", "campaign", str(f), "--out", str(tmp_path / f"w{w}"),
                        "--workers", str(w), *more], check=False, capture_output=True, timeout=400)
    one, two = ([{k: v for k, v in r.items() if v != ""} for r in rows_without_timing(tmp_path / f"w{w}" / "short"
                                                                                   / "trials.csv")] for w in (1, 2))
    assert len(one) == 1 and len(two) == 2
    assert one[0] == two[0]  # (the CSV of two trials may have more columns, empty in trial 0)
    m = one[0]
    assert m["status"] == "pass", (m["failure_stage"], m["failure_reason"])
    assert m["bt_path"] == "LookAtTheTray>DetectHandles>AlignBase>PickTray>LookUp>MoveBack>GoToTable>PlaceTray"
    assert float(m["carry_max_tilt_deg"]) < 3 and float(m["tray_slip_mm"]) < 15
    assert float(m["place_error_mm"]) < 30 and m["released"] == "1" and m["collisions"] == "0"
    assert m["servo_applied"] == "1" and int(m["servo_right_n"]) >= 40  # the pre-grasp look ran (errors on)
    # the surface seen from the pre-stance, before the held tray is over the top (it hides a small top)
    assert m["surface_seen_from"] == "pre-stance" and int(m["surface_points"]) >= 50, m
    assert abs(float(m["surface_err_mm"])) < 20
    bt = json.loads((tmp_path / "w2" / "short" / "artifacts" / "trial_0001" / "bt.json").read_text())
    assert bt["status"] in ("SUCCESS", "FAILURE") and bt["events"]
