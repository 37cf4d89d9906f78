"""Perception under the Xtion model: frame fusion, the rectangle axis, turned trays (issue 11 item 7)."""

from __future__ import annotations

import numpy as np
import pytest

from waiter_cli.campaigns.loading import load_campaign
from waiter_cli.perception.fusion import fuse_depth
from waiter_cli.perception.stages import principal_axis, rectangle_axis
from waiter_cli.runner.worker import quiet_fds, run_one


def test_fuse_depth_is_the_median_of_the_frames_with_a_depth():
    nan = np.nan
    a = np.array([[1.0, nan, nan, 2.0, 5.0]])
    b = np.array([[2.0, 3.0, nan, nan, 1.0]])
    c = np.array([[9.0, 4.0, nan, nan, 3.0]])
    np.testing.assert_array_equal(fuse_depth([a, b, c]), [[2.0, 3.5, nan, 2.0, 3.0]])
    np.testing.assert_array_equal(fuse_depth([a, b, c], min_valid=2), [[2.0, 3.5, nan, nan, 3.0]])
    d = np.array([[0.0, 1.0, nan, 7.0, 2.0]])
    np.testing.assert_array_equal(fuse_depth([a, b, c, d]), [[1.5, 3.0, nan, 4.5, 2.5]])  # sorted path
    np.testing.assert_array_equal(fuse_depth([a]), a)


def test_rectangle_axis_ignores_uneven_sampling():
    """A 0.36 x 0.25 outline turned 14 deg, its near half sampled 20x more densely and one
    corner missing (what a camera sees of a tray): the principal axis is pulled off, the
    minimum-area rectangle is not."""
    rng = np.random.default_rng(0)
    u = rng.uniform(-0.18, 0.18, 40000)
    v = rng.uniform(-0.125, 0.125, 40000)
    keep = (v < 0) | (rng.random(40000) < 0.05)
    keep &= ~((u > 0.12) & (v > 0.08))
    u, v = u[keep], v[keep]
    yaw = np.radians(14.0)
    pts = np.stack([np.cos(yaw) * u - np.sin(yaw) * v, np.sin(yaw) * u + np.cos(yaw) * v, np.zeros_like(u)], axis=1)
    truth = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    err = lambda ax: np.degrees(np.arccos(min(1.0, abs(float(ax @ truth)))))  # noqa: E731
    _, rect = rectangle_axis(pts, np.array([0.0, 0.0, 1.0]))
    _, pca = principal_axis(pts, np.array([0.0, 0.0, 1.0]))
    assert err(rect) < 0.5
    assert err(pca) > 2 * err(rect)


TURNED_TRAY2 = """\
name: turned
kind: perception
scenario:
  extends: cafe
  tray: {model: tray2, jitter: {xy: 0.03, yaw_deg: 15.0}}
trials: 6
seed: 7100
profile: ideal
params: {}
"""


@pytest.mark.parametrize("trial", [2, 5])  # tray2 turned -4.9 and +6.5 deg
def test_tray2_turned_a_few_degrees_keeps_its_bridge_fit(tmp_path, trial):
    """Issue 11 item 7: on these two placements the principal axis put both bridge handles
    16-34 mm off in x (measured before the rectangle axis); now within a few mm."""
    f = tmp_path / "t.yaml"
    f.write_text(TURNED_TRAY2)
    with quiet_fds():
        row, _ = run_one(load_campaign(str(f)), trial)
    assert row["status"] == "pass", row
    for side in ("left", "right"):
        assert abs(row[f"{side}_err_x_mm"]) < 8.0 and row[f"{side}_err_3d_mm"] < 8.0, row
    assert row["n_raw"] < 307200  # the Xtion drops shadowed, edge and grazing pixels
