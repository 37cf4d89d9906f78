"""Negative controls for navigation (issue 15): (c) the error is earned from the map: the same
short drive on the shipped map shifted 0.10 m in x ends about 0.10 m off in the world frame,
on the map as made within a few mm; (a) the true pose unreadable while driving gives the
same drive."""

from __future__ import annotations

import csv
import re
from pathlib import Path

import pytest

from helpers import run

DRIVE = """\
name: nav_shift
kind: navigation
scenario: nav_cafe
trials: 1
seed: 11
params:
  goal: {{x: 0.9, y: 2.7, yaw: 1.0}}
  map: {map}
"""


def _shifted_map(folder: Path, dx: float) -> Path:
    src = Path(__file__).resolve().parents[1] / "scenarios" / "maps"
    text = (src / "cafe.yaml").read_text()
    m = re.search(r"origin: \[([-\d.]+), ([-\d.]+), ([-\d.]+)\]", text)
    ox = float(m.group(1)) + dx
    out = folder / "cafe_shifted.yaml"
    out.write_text(text.replace(m.group(0), f"origin: [{ox}, {m.group(2)}, {m.group(3)}]")
                   .replace("image: cafe.pgm", f"image: {src / 'cafe.pgm'}"))
    return out


def _error_mm(tmp_path, name, map_path) -> float:
    f = tmp_path / f"{name}.yaml"
    f.write_text(DRIVE.format(map=map_path))
    res = run(f, "--out", tmp_path / name, "--workers", 1)
    assert res.exit_code in (0, 1), res.output
    row = next(csv.DictReader(open(tmp_path / name / "nav_shift" / "trials.csv")))
    assert row["collisions"] == "0", row
    return float(row["pos_error_mm"])


def test_a_map_shifted_by_10_cm_shifts_the_world_frame_error_by_10_cm(tmp_path):
    made = _error_mm(tmp_path, "made", Path(__file__).resolve().parents[1] / "scenarios" / "maps" / "cafe.yaml")
    shifted = _error_mm(tmp_path, "shifted", _shifted_map(tmp_path, 0.10))
    assert made < 20.0, made
    assert 70.0 < shifted - made < 130.0, (made, shifted)


def test_the_drive_never_reads_the_true_pose(tmp_path, monkeypatch):
    """Negative control (issue 15, a) for navigation: while the navigator drives, every
    ground-truth pose accessor raises (the sensors are still rendered from the simulator's
    state, as a real LiDAR and camera see the real world), except the scoring recorder, which
    here records NaN: the drive ends exactly where it ends unblinded."""
    import inspect

    from waiter_cli.navigation.navigator import Navigator
    from waiter_cli.sim.robot import Phoebe
    from waiter_cli.sim.world import SimWorld

    shipped = Path(__file__).resolve().parents[1] / "scenarios" / "maps" / "cafe.yaml"
    f = tmp_path / "drive.yaml"
    f.write_text(DRIVE.format(map=shipped))
    from waiter_cli.campaigns.loading import load_campaign
    from waiter_cli.runner.worker import quiet_fds, run_one

    with quiet_fds():
        seen, _ = run_one(load_campaign(str(f)), 0)
    blind = {"on": False, "reads": 0}
    truth = [(SimWorld, n) for n in ("body_pose", "base_matrix", "tray_pose", "handle_points_world",
                                     "grasp_points_world", "handles_in_base", "grasps_in_base")]
    truth += [(Phoebe, n) for n in ("base_pose", "link_pose_in_base")]
    for cls, name in truth:
        def guard(*a, _orig=getattr(cls, name), _name=name, **k):
            if blind["on"] and inspect.stack()[1].function != "_record_truth":
                blind["reads"] += 1
                raise AssertionError(f"{_name} read while driving")
            return _orig(*a, **k)

        monkeypatch.setattr(cls, name, guard)
    go_to = Navigator.go_to

    def go_blind(self, goal):
        blind["on"] = True
        try:
            with pytest.raises(AssertionError, match="base_pose read while driving"):  # the guard is armed
                self.sim.robot.base_pose()
            blind["reads"] -= 1
            return go_to(self, goal)
        finally:
            blind["on"] = False

    def record_nan(self, period):
        self.truth.append((float("nan"),) * 3)

    monkeypatch.setattr(Navigator, "go_to", go_blind)
    monkeypatch.setattr(Navigator, "_record_truth", record_nan)
    with quiet_fds():
        row, _ = run_one(load_campaign(str(f)), 0)
    assert blind["reads"] == 0
    assert row["status"] == "pass" == seen["status"], row
    for k in ("achieved_x", "achieved_y", "achieved_theta", "pos_error_mm", "collisions"):
        assert row[k] == seen[k], k
