"""Negative controls: a good number has to be earned by the pipeline, not read from the simulator.

(a) the tray's and the robot's true poses are unreadable while perception runs -> a
    perception trial still completes, passes and is scored (ground truth is read after);
(b) finger friction 0 -> the friction grasp cannot hold the tray: it is dropped (or slips
    at the grasp or lift);
(d) the handles perceived 2 cm off -> the pick fails by contact (handle collision / grasp).
Each runs one small trial through the public campaign API (load_campaign + run_one).
(c), the shifted map, belongs to the navigation tests.
"""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from waiter_cli.campaigns.loading import load_campaign
from waiter_cli.runner.worker import quiet_fds, run_one
from waiter_cli.sim.robot import Phoebe
from waiter_cli.sim.world import SimWorld

SMALL = "sensors: {camera: {width: 320, height: 240}}"
# where the default profile's alignment puts the robot for tray1 (0.50 m): one trial, no long drive
STANCE = "robot: {start: {x: 2.0, y: 5.45, yaw: 1.5707963}, start_jitter: {xy: 0.0, yaw_deg: 0.0}}"
GROUND_TRUTH = [(SimWorld, n) for n in ("body_pose", "base_matrix", "tray_pose", "handle_points_world",
                                        "grasp_points_world", "handles_in_base", "grasps_in_base")]
GROUND_TRUTH += [(Phoebe, n) for n in ("base_pose", "link_pose_in_base")]


class GroundTruthRead(AssertionError):
    pass


def _row(tmp_path, text: str) -> tuple[dict, dict]:
    f = tmp_path / "c.yaml"
    f.write_text(text)
    with quiet_fds():
        return run_one(load_campaign(str(f)), 0)


def _manipulation(tray_jitter: str = "{xy: 0.0, yaw_deg: 0.0}") -> str:
    return f"""\
name: nc
kind: manipulation
scenario: cafe_manipulation
trials: 1
seed: 7
params:
  configurations:
    - name: Tray1
      trials: 1
      scenario: {{extends: cafe_manipulation, {SMALL}, {STANCE}, tray: {{jitter: {tray_jitter}}}}}
"""


def test_a_perception_never_reads_the_true_poses(tmp_path, monkeypatch):
    import waiter_cli.perception.skill as skill

    blocked = {"on": False, "reads": []}
    for cls, name in GROUND_TRUTH:
        original = getattr(cls, name)

        def guard(*a, _orig=original, _name=name, **k):
            if blocked["on"]:
                blocked["reads"].append(_name)
                raise GroundTruthRead(f"{_name} read during perception")
            return _orig(*a, **k)

        monkeypatch.setattr(cls, name, guard)
    look = skill.look_and_locate

    def look_blind(ctx, sim, *a, **k):
        blocked["on"] = True
        try:
            out = look(ctx, sim, *a, **k)
            with pytest.raises(GroundTruthRead):  # the guard is armed
                sim.tray_pose()
            blocked["reads"].remove("tray_pose")
            return out
        finally:
            blocked["on"] = False

    monkeypatch.setattr(skill, "look_and_locate", look_blind)
    row, _ = _row(tmp_path, f"""\
name: nc
kind: perception
scenario: {{extends: cafe, {SMALL}, tray: {{jitter: {{xy: 0.02, yaw_deg: 4.0}}}}}}
trials: 1
seed: 3
profile: ideal
""")  # the perfect robot, so the handle error below is the pipeline's (calibration errors add 5-15 mm)
    assert blocked["reads"] == []
    assert row["status"] == "pass", row
    assert np.isfinite(row["left_actual_x"]) and row["left_err_3d_mm"] < 5.0  # scored after perception


def _frictionless_fingers(monkeypatch):
    """Every finger link of the robot gets lateral friction 0 once the world is built."""
    import waiter_cli.sim.world as world_mod

    build = world_mod.build_world

    def build_slippery(*a, **k):
        sim = build(*a, **k)
        robot = sim.robot
        for name, idx in robot.links.items():
            if "finger" in name:
                p.changeDynamics(robot.body, idx, lateralFriction=0.0, spinningFriction=0.0,
                                 physicsClientId=sim.client)
        return sim

    monkeypatch.setattr(world_mod, "build_world", build_slippery)


def test_b_zero_finger_friction_drops_the_tray(tmp_path, monkeypatch):
    _frictionless_fingers(monkeypatch)
    row, _ = _row(tmp_path, _manipulation())
    assert row["status"] == "fail", row
    assert row["failure_stage"] in ("dropped", "lift", "grasp", "unequal_arms"), (row["failure_stage"],
                                                                                 row["failure_reason"])
    # the kind from what was observed: a tray that rose less than the lift is dropped (issue 23)
    assert row["failure_kind"] == {"dropped": "tray_dropped", "unequal_arms": "unequal_arms"}.get(
        row["failure_stage"], row["failure_kind"]), row


def test_d_handles_perceived_2cm_off_fail_by_contact(tmp_path, monkeypatch):
    import waiter_cli.perception.skill as skill

    perceive = skill.perceive

    def perceive_off(*a, **k):
        sensed = perceive(*a, **k)
        est = getattr(sensed, "estimate", None)
        if est is not None and est.found:
            est.left = est.left + np.array([0.02, 0.0, 0.0])
            est.right = est.right + np.array([0.02, 0.0, 0.0])
        return sensed

    monkeypatch.setattr(skill, "perceive", perceive_off)
    row, _ = _row(tmp_path, _manipulation())
    assert row["status"] == "fail", row
    assert row["failure_stage"] in ("handle_collision", "grasp"), (row["failure_stage"], row["failure_reason"])
    # the kind from the contact force measured during the approach (issue 23)
    assert row["failure_kind"] == "handle_collision" or float(row["approach_max_force_n"]) <= 1.0, row
