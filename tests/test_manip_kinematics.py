"""Pure cores of the manipulation: IK, mirror method, Cartesian paths, time parameterisation."""

from __future__ import annotations

import numpy as np
import pytest

from waiter_cli.kinematics.phoebe import mirror_pose, shared_kinematics
from waiter_cli.manipulation import kinematics as K
from waiter_cli.manipulation.timing import max_rates, parameterise


def test_fk_matches_full_model():
    q = np.array([0.3, -0.5, 0.2, 0.7, 0.1, 0.4, 0.2])
    for side in ("right", "left"):
        assert np.allclose(K.arm_model(side).fk(q), shared_kinematics().arm_fk(side, q), atol=1e-12)


@pytest.mark.parametrize("side", ["right", "left"])
def test_ik_round_trip(side):
    arm = K.arm_model(side)
    rng = np.random.default_rng(1)
    for _ in range(5):
        q = rng.uniform(arm.lower + 0.3, arm.upper - 0.3)
        T = arm.fk(q)
        res = arm.ik(T, None, np.random.default_rng(2), restarts=10)
        assert res.ok, res
        pe, re = K.pose_error(arm.fk(res.q), T)
        assert pe < 1e-3 and re < 1e-2
        assert np.all(res.q >= arm.lower - 1e-9) and np.all(res.q <= arm.upper + 1e-9)


def test_mirror_method_reaches_the_mirrored_pose():
    ar, al = K.arm_model("right"), K.arm_model("left")
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = rng.uniform(ar.lower, ar.upper)
        assert np.allclose(al.fk(K.mirror_joints(q)), mirror_pose(ar.fk(q)), atol=1e-9)
    assert np.allclose(K.mirror_joints(K.mirror_joints(q)), q)


def test_mirror_valid_only_for_an_aligned_tray():
    pr, pl = np.array([0.5, -0.224, 0.692]), np.array([0.5, 0.224, 0.692])
    T_r, T_l = K.dual_grasp_targets(pr, pl, "horizontal", 0.0)
    assert K.mirror_valid(T_r, T_l)[0]
    # the base turned 3 deg against the tray: handles no longer symmetric about y = 0
    R = K.yaw_rot(np.radians(3.0))
    T_r, T_l = K.dual_grasp_targets(R @ pr, R @ pl, "horizontal", np.radians(3.0))
    ok, pe, re = K.mirror_valid(T_r, T_l)
    assert not ok and pe > 0.01


def test_grasp_targets_both_approach_forward():
    T_r, T_l = K.dual_grasp_targets(np.array([0.5, -0.2, 0.7]), np.array([0.5, 0.2, 0.7]), "bridge", 0.0)
    for T in (T_r, T_l):
        assert T[:3, 2] @ np.array([1.0, 0.0, 0.0]) > 0.95
        assert abs(T[:3, 0] @ np.array([0.0, 1.0, 0.0])) > 0.99  # fingers close along y


def test_cartesian_path_is_straight_and_bounded():
    ar = K.arm_model("right")
    T = K.grasp_pose((0.446, -0.224, 0.692), "horizontal")
    res = ar.ik(T, None, np.random.default_rng(0), restarts=20)
    assert res.ok
    cp = K.cartesian_path(ar, res.q, (0.054, 0.0, 0.0), eef_step=0.005, jump_threshold=0.2)
    assert cp.ok and cp.fraction == 1.0
    pts = np.array([ar.fk(q)[:3, 3] for q in cp.path])
    assert np.allclose(pts[:, 1:], pts[0, 1:], atol=1e-3)
    assert abs(pts[-1, 0] - pts[0, 0] - 0.054) < 1e-3
    assert np.max(np.abs(np.diff(cp.path, axis=0))) <= 0.2
    # an impossible line (2 m) stops early with a fraction < 1
    bad = K.cartesian_path(ar, res.q, (2.0, 0.0, 0.0), eef_step=0.02)
    assert not bad.ok and bad.fraction < 1.0


def test_time_parameterisation_respects_limits():
    q = np.array([[0.0, 0.0], [1.0, 0.5], [1.2, 2.0]])
    tr = parameterise(q, qd_max=1.0)
    assert max_rates(tr) <= 1.0 + 1e-6
    assert np.allclose(tr.sample(0.0), q[0]) and np.allclose(tr.sample(tr.duration), q[-1])
    ee = [np.array([[0, 0, 0], [0.1, 0, 0], [0.2, 0, 0]], float)]
    slow = parameterise(q * 0.01, ee, v_lin=0.05)
    assert slow.duration >= 0.2 / 0.05


def test_ik_solutions_are_distinct_branches_widest_margin_first():
    """Several branches of the arm's redundancy, each on the pose, sorted by joint-limit
    margin; centring along the self-motion never loses the pose or margin."""
    arm = K.arm_model("right")
    T = K.pose(K.GRASP_ROT["horizontal"], [0.40, -0.224, 0.66])
    sols = arm.ik_solutions(T, np.random.default_rng(0), seeds=24)
    assert len(sols) >= 3
    margins = [arm.margin(q) for q in sols]
    assert margins == sorted(margins, reverse=True)
    for i, q in enumerate(sols):
        pe, re = K.pose_error(arm.fk(q), T)
        assert pe < 1e-3 and re < 1e-2
        assert all(np.max(np.abs(q - o)) > 0.05 for o in sols[:i])
    # centring a solution moves it away from the limits, on the same pose
    plain = arm.ik(T, None, np.random.default_rng(3), restarts=12)
    c = arm.center(plain.q, T)
    assert arm.margin(c) >= arm.margin(plain.q)
    assert K.pose_error(arm.fk(c), T)[0] < 1e-3
    # the widest branch has far more margin than the one nearest the zero seed
    assert arm.margin(c) > arm.margin(plain.q) + 0.05 and margins[0] > arm.margin(plain.q) + 0.2


def test_saturated_cartesian_ik_solves_lines_that_stall_at_a_limit():
    """Lines that start with one joint at its limit: plain clipped DLS stalls on some of
    them; holding the saturated joint and re-solving with the others solves every line the
    plain one solves and more."""
    arm = K.arm_model("right")
    rng = np.random.default_rng(0)
    plain = sat = lost = 0
    for _ in range(60):
        q = rng.uniform(arm.lower, arm.upper)
        j = rng.integers(7)
        q[j] = arm.lower[j] if rng.random() < 0.5 else arm.upper[j]
        d = rng.normal(size=3)
        d = 0.05 * d / np.linalg.norm(d)
        a = K.cartesian_path(arm, q, d, 0.005, 0.2, saturate=False)
        b = K.cartesian_path(arm, q, d, 0.005, 0.2, saturate=True)
        plain, sat, lost = plain + a.ok, sat + b.ok, lost + (a.ok and not b.ok)
        if b.ok:
            assert np.all(b.path >= arm.lower - 1e-9) and np.all(b.path <= arm.upper + 1e-9)
            assert np.allclose(arm.fk(b.path[-1])[:3, 3], arm.fk(q)[:3, 3] + d, atol=1e-3)
    assert lost == 0 and sat >= plain + 3


def test_subdivided_cartesian_steps_pass_fast_joints_and_stay_continuous():
    """A step whose joints jump more than the threshold is retried in sub-steps: lines
    that only had a fast joint (near a singularity or a limit) now pass, still continuous
    (no step above the threshold) and ending on the goal; no line that passed is lost."""
    arm = K.arm_model("right")
    rng = np.random.default_rng(0)
    plain = sub = 0
    for _ in range(200):
        q = rng.uniform(arm.lower, arm.upper)
        d = rng.normal(size=3)
        d = 0.06 * d / np.linalg.norm(d)
        a = K.cartesian_path(arm, q, d, 0.005, 0.2, saturate=True)
        b = K.cartesian_path(arm, q, d, 0.005, 0.2, saturate=True, subdivide=True)
        plain, sub = plain + a.ok, sub + b.ok
        assert b.ok or not a.ok
        if b.ok:
            assert np.max(np.abs(np.diff(b.path, axis=0))) <= 0.2 + 1e-9
            assert np.allclose(arm.fk(b.path[-1])[:3, 3], arm.fk(q)[:3, 3] + d, atol=1e-3)
    assert sub >= plain + 2
