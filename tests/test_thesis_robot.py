"""The thesis's arm model (issue 23): ``phoebe_thesis.urdf`` (the left arm a literal copy of
the right chain, kinematics/thesis_robot.py) is selectable per scenario or profile, and on it the
thesis's joint mirror rule is off by what thesis_method.md measured on the thesis's own URDF
(left hand 3.5-5.1 mm low, +-2 mm in x, over random IK solutions of the pre-grasp), while on
waiter's reflected arms it is exact."""

from __future__ import annotations

import numpy as np

from waiter_cli.kinematics.phoebe import mirror_pose, mirror_right_to_left, urdf_path, use_model
from waiter_cli.kinematics.thesis_robot import literal_left_urdf_text
from waiter_cli.manipulation import kinematics as K
from waiter_cli.manipulation.thesis_ik import euler_sxyz, sample_goal
from waiter_cli.paths import robot_models_dir


def _mirror_errors_mm(model: str) -> np.ndarray:
    T = K.pose(euler_sxyz(-1.57, 1.57, -1.57), np.array([0.515, -0.2505, 0.713]))
    with use_model(model):
        ar, al = K.arm_model("right"), K.arm_model("left")
        out = []
        for s in range(12):
            g = sample_goal(ar, T, np.random.default_rng(s), lambda q: True)
            out.append(al.fk(mirror_right_to_left(g.q))[:3, 3] - mirror_pose(ar.fk(g.q))[:3, 3])
    return 1000 * np.array(out)


def test_the_shipped_thesis_robot_is_the_generators_output():
    shipped = (robot_models_dir() / "phoebe_thesis.urdf").read_text()
    assert literal_left_urdf_text() in shipped
    with use_model("phoebe_thesis"):
        assert urdf_path().name == "phoebe_thesis.urdf"
    assert urdf_path().name == "phoebe.urdf"  # back to the default outside the block


def test_the_joint_mirror_is_exact_on_waiters_arms_and_off_on_the_thesiss():
    exact = _mirror_errors_mm("phoebe")
    assert np.abs(exact).max() < 0.01
    off = _mirror_errors_mm("phoebe_thesis")
    assert -5.6 < off[:, 2].min() and off[:, 2].max() < -3.0  # low, as thesis_method.md measured
    assert np.abs(off[:, 0]).max() < 2.6 and np.abs(off[:, 0]).max() > 0.5  # +-2 mm in x
