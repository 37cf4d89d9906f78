"""The thesis's pick-and-place method (issue 23, ``method: thesis``): MoveIt's random-seeded
IK goal sampler, KDL-like Cartesian lines without a jump check, and one real trial of the
``manipulation_thesis`` campaign running the sequence step by step."""

from __future__ import annotations

import numpy as np

from waiter_cli.campaigns.loading import load_campaign
from waiter_cli.manipulation import kinematics as K
from waiter_cli.manipulation.params import ManipulationParams, profile_dict
from waiter_cli.manipulation.thesis_ik import cartesian_kdl, euler_sxyz, sample_goal
from waiter_cli.runner.worker import quiet_fds, run_one


def _pregrasp(tp) -> np.ndarray:
    return K.pose(euler_sxyz(*tp.grasp_euler), np.asarray(tp.pregrasp_point, float))


def test_goal_sampler_is_random_per_seed_and_rejects_invalid_solutions():
    tp = ManipulationParams.model_validate(profile_dict("thesis")).thesis
    arm, T = K.arm_model("right"), _pregrasp(tp)
    qs = [sample_goal(arm, T, np.random.default_rng(s), lambda q: True, tp.ik_attempts) for s in range(1, 7)]
    assert all(g.ok for g in qs)
    for g in qs:  # each reaches the fixed pre-grasp
        pe, re = K.pose_error(arm.fk(g.q), T)
        assert pe < 1e-3 and re < 1e-2
    spread = max(np.abs(a.q - b.q).max() for a in qs for b in qs)
    assert spread > 0.15  # a random configuration per seed (the arm's self-motion and its branches)
    again = sample_goal(arm, T, np.random.default_rng(1), lambda q: True, tp.ik_attempts)
    assert np.allclose(again.q, qs[0].q)  # the trial's seed decides it
    none = sample_goal(arm, T, np.random.default_rng(1), lambda q: False, 5)  # every solution "in collision"
    assert not none.ok and none.rejected >= 1


def test_cartesian_line_has_no_jump_check_and_reports_its_fraction():
    tp = ManipulationParams.model_validate(profile_dict("thesis")).thesis
    arm = K.arm_model("right")
    g = sample_goal(arm, _pregrasp(tp), np.random.default_rng(4), lambda q: True)
    cr, jump = cartesian_kdl(arm, g.q, (0.05, 0.0, 0.0), 0.01, np.random.default_rng(0))
    assert cr.fraction == 1.0 and len(cr.path) == 6
    assert np.linalg.norm(arm.fk(cr.path[-1])[:3, 3] - arm.fk(g.q)[:3, 3] - [0.05, 0, 0]) < 1e-3
    far, _ = cartesian_kdl(arm, g.q, (0.6, 0.0, 0.0), 0.01, np.random.default_rng(0), attempts=2)
    assert not far.ok and 0.0 < far.fraction < 1.0  # stops where no seed solves, the part before kept


def test_a_thesis_trial_runs_the_thesis_sequence(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text("""\
name: tm
kind: manipulation
scenario: cafe_thesis_gazebo
trials: 1
seed: 2026
profile: thesis
params:
  configurations:
    - {name: Tray1, trials: 1, scenario: cafe_thesis_gazebo}
""")
    with quiet_fds():
        row, arts = run_one(load_campaign(str(f)), 0)
    stages = [str(s) for s in arts["stage"]]
    assert stages[0] == "home" and "pregrasp" in stages and "approach" in stages  # home pose first
    assert row["ik_tries"] >= 1 and row["pregrasp_q"]
    assert row["octomap_cells_max"] > 0  # the planning scene held the camera's octomap (sim/octomap.py)
    assert 0.0 <= row["cart_fraction_approach_r"] <= 1.0
    assert row["approach_depth_r_mm"] in (52.5,) or 50.5 <= row["approach_depth_r_mm"] <= 53.5
    if row["status"] == "pass":
        assert row["failure_kind"] == ""
    else:
        assert row["failure_kind"] in ("handle_collision", "cartesian_path", "unequal_arms", "place_collision",
                                       "approach_planning", "place_failed", "tray_dropped", "other")
        if float(row["approach_max_force_n"]) > 1.0 and row["failure_stage"] in ("handle_collision", "grasp"):
            assert row["failure_kind"] == "handle_collision"
