"""Calibration errors (issue 26): drawn per trial from their own stream, applied to the true
robot while the software keeps the URDF, chosen by the profile; the pre-grasp look measures
the gripper's offset in the cloud as the truth has it."""

from __future__ import annotations

import contextlib
import math
from pathlib import Path

import numpy as np
import pytest

from helpers import cli
from waiter_cli.config.errors import ErrorBudget
from waiter_cli.config.resolve import load_scenario
from waiter_cli.sim import calibration as C
from waiter_cli.sim.client import open_client
from waiter_cli.sim.world import build_world

HERE = Path(__file__).parent


def _load(ref):
    return load_scenario(ref, HERE / "x")


@contextlib.contextmanager
def _errored(ref):
    """Scenario ``ref`` built with the realistic errors of draw 3 and the head tilted to the tray."""
    scen, world = _load(ref)
    with open_client() as client:
        sim = build_world(client, scen, world, np.random.default_rng(0))
        C.apply(sim, C.draw(ErrorBudget(), np.random.default_rng(3)))
        sim.robot.set_ptu(0.0, -0.7)
        yield sim


def test_a_source_alone_keeps_its_values_and_zeroes_the_others():
    full = C.draw(ErrorBudget(), np.random.default_rng(5))
    alone = C.draw(ErrorBudget(only="ptu", scale=2.0), np.random.default_rng(5))
    assert np.allclose(alone.ptu_offset, 2 * full.ptu_offset) and alone.ptu_backlash == 2 * full.ptu_backlash
    assert not alone.cam_rpy.any() and not alone.arm_offset["left"].any() and alone.track == 0.0
    assert C.draw(ErrorBudget(scale=0), np.random.default_rng(5)).columns() == \
        {k: 0.0 for k in full.columns()}


def test_the_true_robot_differs_and_its_sensors_read_the_nominal():
    scen, world = _load("cafe_manipulation")
    with open_client() as client:
        sim = build_world(client, scen, world, np.random.default_rng(0))
        T_cam0 = sim.camera_pose()
        cal = C.apply(sim, C.draw(ErrorBudget(scale=3.0), np.random.default_rng(1)))
        sim.robot.set_ptu(0.1, -0.7)
        q = np.array([0.1, 0.2, -0.1, -0.6, 0.1, 0.3, 0.0])
        sim.robot.set_arm_positions("right", q, reset=True)
        sim.step_seconds(0.8)
        from waiter_cli.sim.robot import PTU_JOINTS
        true_pan = sim.robot._positions(PTU_JOINTS)[0]
        assert abs(sim.robot.ptu_angles()[0] - 0.1) < 2e-3                  # the encoder reads the command
        assert abs(true_pan - 0.1 - cal.ptu_offset[0] + cal.ptu_backlash / 2) < 2e-3  # the joint is off
        assert np.allclose(sim.robot.arm_positions("right"), q, atol=3e-3)
        l, r = cal.wheel_encoder(1.0, 1.0)
        assert math.isclose((l + r) / 2, (1 / (1 + cal.wheel_radius[0]) + 1 / (1 + cal.wheel_radius[1])) / 2)
        T_link = sim.robot.link_pose("xtion_optical_frame")
        assert not np.allclose(sim.camera_pose(), T_link) and np.allclose(sim.camera_pose(), cal.camera_true(T_link))
        assert not np.allclose(T_cam0[:3, 3], 0)
        assert set(cal.columns()) >= {"err_cam_pitch_deg", "err_tilt_deg", "err_left_j7_deg", "err_track_pct",
                                      "err_lidar_yaw_deg", "err_right_finger_mm"}


def test_profiles_choose_the_errors_and_the_look():
    from waiter_cli.campaigns.registry import get_kind

    kind = get_kind("manipulation")
    assert "ideal" in kind.profiles
    load = _load
    for profile, errors, servo in (("default", True, True), ("ideal", False, False), ("thesis", False, False)):
        p = kind.make_params(profile, {}, None, load)
        assert (p.errors, p.servo.enabled) == (errors, servo), profile
    assert get_kind("navigation").make_params("ideal", {}).errors is False
    assert get_kind("perception").make_params("default", {}, load("cafe_thesis")[0]).errors is True


def test_a_bad_error_magnitude_is_one_line(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("name: s\nextends: cafe\nerrors:\n  ptu:\n    offset_deg: -1\n")
    r = cli("validate", f)
    assert r.exit_code == 2 and "errors.ptu.offset_deg" in r.output and len(r.output.strip().splitlines()) == 1


def test_the_pregrasp_look_measures_the_grippers_offset_as_the_truth_has_it():
    """Realistic camera, PTU and arm errors: the gripper registered in the cloud is off its FK by
    the camera-and-arm error the truth gives (~20 mm here) within 4 mm."""
    from waiter_cli.kinematics.phoebe import shared_kinematics
    from waiter_cli.manipulation import kinematics as K
    from waiter_cli.manipulation.servo import ServoParams, measure_offsets

    kin = shared_kinematics()
    with _errored("cafe_manipulation") as sim:
        arm = K.arm_model("right")
        h = sim.grasps_in_base()["right"]
        T = K.grasp_pose(h + np.array([-0.054, 0.0, 0.0]), "horizontal")  # the pre-grasp
        q = arm.ik(T, rng=np.random.default_rng(0)).q
        sim.robot.set_arm_positions("right", q, reset=True)
        sim.robot.open_gripper("right")
        sim.step_seconds(1.0)
        enc = sim.robot.arm_positions("right")
        reg = measure_offsets(sim, ServoParams(), {"right": enc}, {"right": sim.robot.gripper_position("right")},
                              np.random.default_rng(0))["right"]
        # the truth: the true gripper as the nominal camera sees it, against where FK puts it
        B = np.linalg.inv(sim.base_matrix())
        T_true_cam = B @ sim.camera_pose()
        T_nom_cam = kin.camera_pose(*sim.robot.ptu_angles())
        p_true = (B @ sim.robot.link_pose("right_arm_wrist_roll_link"))[:3, 3]
        seen = (T_nom_cam @ np.linalg.inv(T_true_cam) @ np.append(p_true, 1))[:3]
        p_fk = kin.fk("right_arm_wrist_roll_link", kin.arm_joints("right", enc))[:3, 3]
        truth = seen - p_fk
    assert reg.ok and np.linalg.norm(truth) > 0.01
    assert np.linalg.norm(reg.offset - truth) < 0.004, (reg.offset, truth)


def test_an_error_budget_sweep_draws_one_line_per_source(tmp_path):
    """A sweep of whole errors: blocks (robot-free selftest rows) is drawn as the budget figure:
    each source's line starts at the all-off variant, and the sweep's comparison shows it."""
    from helpers import run, selftest_yaml

    sweep = ("sweep:\n  scenario.errors:\n    - {name: none_x0, scale: 0}\n"
             "    - {name: ptu_x1, only: ptu, scale: 1}\n    - {name: ptu_x4, only: ptu, scale: 4}\n"
             "    - {name: wheels_x2, only: wheels, scale: 2}\n")
    f = tmp_path / "budget.yaml"
    f.write_text(selftest_yaml(1, name="budget", extra=sweep))
    out = tmp_path / "res"
    assert run(f, "--out", out, "--workers", "1").exit_code == 0  # its comparison.md is the report's section
    png = out / "budget" / "plots" / "error_budget.png"
    assert png.stat().st_size > 10_000 and "error_budget.png" in (out / "budget" / "comparison.md").read_text()
    from waiter_cli.report.folders import find_campaigns
    from waiter_cli.report.error_budget import budget_axis, points
    from waiter_cli.report.sweeps import find_sweeps

    (sw,), _ = find_sweeps(out, find_campaigns(out))
    lines, _ = points(sw, budget_axis(sw))
    assert {k: [p[0] for p in v] for k, v in lines.items()} == {"ptu": [0.0, 1.0, 4.0], "wheels": [0.0, 2.0]}


def test_the_look_finds_the_gripper_beside_tray2s_bridge_bar_not_on_its_wrist():
    """Tray2's bridge grasp (the wrist pitched down in view above the fingers, the bar between
    them): the gripper-and-wrist model, the tray's points left out, measures the truth within
    4 mm on both arms (2.3 and 1.5 mm off); the gripper alone with the tray's points kept (the first build)
    is 28-38 mm off, pulled up onto the wrist."""
    from waiter_cli.kinematics.phoebe import shared_kinematics
    from waiter_cli.manipulation import grasps as G
    from waiter_cli.manipulation import kinematics as K
    from waiter_cli.manipulation.servo import GRIPPER_LINKS, ServoParams, measure_offsets, off_tray

    kin = shared_kinematics()
    with _errored("cafe_manipulation_tray2") as sim:
        h = sim.handles_in_base()
        tg = G.targets(sim.tray_model, h["right"], h["left"], G.GraspVariant("bridge"))
        for side, T, app in (("right", tg.T_r, tg.approach_r), ("left", tg.T_l, tg.approach_l)):
            q = K.arm_model(side).ik(K.offset_pose(T, -0.054 * app), rng=np.random.default_rng(0))
            assert q.ok, side
            sim.robot.set_arm_positions(side, q.q, reset=True)
            sim.robot.open_gripper(side)
        sim.step_seconds(1.0)
        B = np.linalg.inv(sim.base_matrix())
        seen = kin.camera_pose(*sim.robot.ptu_angles()) @ np.linalg.inv(B @ sim.camera_pose())
        T_tray = seen @ B @ sim.tray_pose()  # the tray where the cloud shows it (what perception gets)
        enc = {s: sim.robot.arm_positions(s) for s in ("right", "left")}
        fingers = {s: sim.robot.gripper_position(s) for s in enc}
        regs = measure_offsets(sim, ServoParams(), enc, fingers, np.random.default_rng(0), T_tray)
        old = measure_offsets(sim, ServoParams(links=GRIPPER_LINKS, tray_clear_m=0.0), enc, fingers,
                              np.random.default_rng(0), T_tray)
        for side in enc:
            link = f"{side}_arm_wrist_roll_link"
            p_seen = (seen @ B @ sim.robot.link_pose(link))[:3, 3]
            truth = p_seen - kin.fk(link, kin.arm_joints(side, enc[side]))[:3, 3]
            assert regs[side].ok and np.linalg.norm(regs[side].offset - truth) < 0.004, (side, regs[side].offset, truth)
            assert np.linalg.norm(old[side].offset - truth) > 0.008, (side, old[side].offset, truth)
        on_bar = (T_tray @ np.array([0.175, 0.0, 0.09, 1.0]))[:3]  # the bar's top face
        assert len(off_tray(np.array([on_bar, on_bar + [0, 0, 0.02]]), str(sim.tray_model.urdf_path), T_tray,
                            0.005)) == 1
