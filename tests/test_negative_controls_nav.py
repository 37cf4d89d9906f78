"""Negative controls for navigation (issue 15): (c) the error is earned from the map: the same
short drive (goal in the map frame) on the shipped map shifted 0.10 m in x, with the map's
registration left as it was, ends about 0.10 m off in the world frame, on the map as made
within 20 mm (its registration error included); (a) the true pose unreadable while driving gives the
same drive."""

from __future__ import annotations

import csv
import math
import re
from pathlib import Path

import numpy as np
import pytest

from helpers import run

DRIVE = """\
name: nav_shift
kind: navigation
scenario: nav_cafe
trials: 1
seed: 11
params:
  goal: {{x: -2.68, y: 1.1, yaw: -0.5708}}
  map: {map}
"""


def _shifted_map(folder: Path, dx: float) -> Path:
    src = Path(__file__).resolve().parents[1] / "scenarios" / "maps"
    text = (src / "cafe.yaml").read_text()
    m = re.search(r"origin: \[([-\d.]+), ([-\d.]+), ([-\d.]+)\]", text)
    ox = float(m.group(1)) + dx
    out = folder / "cafe_shifted.yaml"
    (folder / "cafe_shifted.json").write_text((src / "cafe.json").read_text())  # the registration believed
    np.save(folder / "cafe_shifted.points.npy", np.load(src / "cafe.points.npy") + np.float32([dx, 0.0]))  # all of it
    out.write_text(text.replace(m.group(0), f"origin: [{ox}, {m.group(2)}, {m.group(3)}]")
                   .replace("image: cafe.pgm", f"image: {src / 'cafe.pgm'}"))
    return out


def _drive(tmp_path, name, map_path) -> dict:
    f = tmp_path / f"{name}.yaml"
    f.write_text(DRIVE.format(map=map_path))
    res = run(f, "--out", tmp_path / name, "--workers", 1)
    assert res.exit_code in (0, 1), res.output
    row = next(csv.DictReader(open(tmp_path / name / "nav_shift" / "trials.csv")))
    assert row["collisions"] == "0", row
    return row


def test_a_map_shifted_by_10_cm_shifts_the_world_frame_error_by_10_cm(tmp_path):
    made = _drive(tmp_path, "made", Path(__file__).resolve().parents[1] / "scenarios" / "maps" / "cafe.yaml")
    shifted = _drive(tmp_path, "shifted", _shifted_map(tmp_path, 0.10))
    assert float(made["pos_error_mm"]) < 20.0, made
    # the world-frame error vector moves by the shift (its length need not: the map's own
    # 16 mm error and the shift add as vectors)
    moved = math.hypot(float(shifted["achieved_world_x"]) - float(made["achieved_world_x"]),
                       float(shifted["achieved_world_y"]) - float(made["achieved_world_y"]))
    assert 0.07 < moved < 0.13, (made, shifted)
    assert float(shifted["pos_error_mm"]) > 60.0, shifted
    # the map's registration file is the one believed, so the map part does not see the shift
    assert shifted["map_error_mm"] == made["map_error_mm"]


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
