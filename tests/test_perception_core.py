"""Tests of the pure perception core (waiter_cli.perception) on synthetic Xtion clouds."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError

sys.path.insert(0, str(Path(__file__).parent))

from synthetic_tray import TrayGeometry, tray_cloud  # noqa: E402

from waiter_cli.perception.params import (  # noqa: E402
    PROFILES,
    TRAY2_OVERRIDES,
    PerceptionParams,
    perception_params,
)
from waiter_cli.perception.pipeline import (  # noqa: E402
    N_POINT_KEYS,
    STAGES,
    HandleResult,
    average_readings,
    locate_handles,
)
from waiter_cli.perception.stages import canonical_labels, voxel_downsample  # noqa: E402

DEG = np.pi / 180
POSES = [  # (x, y, yaw) of the tray centre in base_footprint
    (0.57, 0.0, 0.0),
    (0.59, 0.02, 4 * DEG),
    (0.55, -0.03, -5 * DEG),
    (0.60, -0.01, 2 * DEG),
    (0.57, 0.03, -3 * DEG),
]


def _run(profile, pts, seed=0, overrides=None) -> HandleResult:
    return locate_handles(pts, perception_params(profile, overrides), np.random.default_rng(seed))


def _errors(res: HandleResult, left, right) -> tuple[float, float]:
    assert res.found, res.reason
    return float(np.linalg.norm(res.left - left)), float(np.linalg.norm(res.right - right))


# --------------------------------------------------------------------------- accuracy


def test_default_profile_accuracy_over_poses():
    errs = []
    for seed, (x, y, yaw) in enumerate(POSES + POSES[1:3]):
        # the floor is cropped away anyway; leaving it out keeps the test fast
        pts, left, right = tray_cloud(x, y, yaw, seed=seed, with_floor=False)
        res = _run("default", pts, seed)
        errs.append(_errors(res, left, right))
        assert res.left[1] > res.right[1]
    e = np.array(errs)
    assert e.mean(axis=0).max() < 0.005, e
    assert e.max() < 0.010, e


def test_thesis_profile_outermost_rule():
    pts, left, right = tray_cloud(0.57, 0.0, 0.0, seed=3)
    res = _run("thesis", pts, 3)
    assert res.found, res.reason
    tray = res.tray_points
    np.testing.assert_array_equal(res.left, tray[np.argmax(tray[:, 1])])
    np.testing.assert_array_equal(res.right, tray[np.argmin(tray[:, 1])])
    assert res.n_points["left"] == res.n_points["right"] == 1
    # near the handles (1 cm voxels; the outermost voxel may sit anywhere on the lip)
    el, er = _errors(res, left, right)
    assert el < 0.04 and er < 0.04
    assert perception_params("thesis").readings.k == 1  # Table 5 scored single readings


def test_handles_follow_tray_and_table():
    base = tray_cloud(0.57, 0.0, 0.0, seed=1, with_floor=False)
    moved = tray_cloud(0.60, 0.0, 0.0, seed=2, with_floor=False)  # 3 cm further
    raised = tray_cloud(0.57, 0.0, 0.0, table_z=0.687, seed=3, with_floor=False)  # table +5 cm
    r0 = _run("default", base[0], 1)
    shifts = {}
    for name, (pts, left, right), seed in (("moved", moved, 2), ("raised", raised, 3)):
        r = _run("default", pts, seed)
        el, er = _errors(r, left, right)
        assert el < 0.005 and er < 0.005
        # the estimate moves with the truth
        np.testing.assert_allclose(r.left - r0.left, left - base[1], atol=0.005)
        np.testing.assert_allclose(r.right - r0.right, right - base[2], atol=0.005)
        shifts[name] = (r.left + r.right - r0.left - r0.right) / 2
    np.testing.assert_allclose(shifts["moved"], [0.03, 0, 0], atol=0.003)
    np.testing.assert_allclose(shifts["raised"], [0, 0, 0.05], atol=0.003)


def test_tray_variants():
    # tray2 (bridge bars): the default refuses it, its overrides locate the bars
    tray2 = TrayGeometry(handle_style="bridge")
    for seed, (x, y, yaw) in enumerate(POSES[1:2]):
        pts, left, right = tray_cloud(x, y, yaw, seed=seed, geometry=tray2, with_floor=False)
        assert _run("default", pts, seed).reason == "handle region too wide"
        el, er = _errors(_run("default", pts, seed, TRAY2_OVERRIDES), left, right)
        assert el < 0.006 and er < 0.006
    # tabs set 2.5 cm below the wall tops: not connected to the walls, attached back
    low = TrayGeometry(tab_top=0.035)
    pts, left, right = tray_cloud(0.58, -0.01, 2 * DEG, seed=9, geometry=low, with_floor=False)
    el, er = _errors(_run("default", pts, 9), left, right)
    assert el < 0.005 and er < 0.005
    assert not _run("default", pts, 9, {"cluster": {"attach_distance": 0}}).found


def test_nan_rows_are_ignored():
    pts, _, _ = tray_cloud(seed=10, with_floor=False)
    holes = np.insert(pts, np.arange(0, len(pts), 7), np.nan, axis=0)
    a, b = _run("default", pts, 10), _run("default", holes, 10)
    assert np.array_equal(a.left, b.left) and np.array_equal(a.right, b.right)
    assert b.n_points["raw"] == len(holes) and b.n_points["voxel"] == a.n_points["voxel"]


def test_result_bookkeeping():
    pts, _, _ = tray_cloud(seed=4)
    res = _run("default", pts, 4)
    assert set(res.n_points) == set(N_POINT_KEYS)
    assert set(res.timings_s) == set(STAGES)
    n = res.n_points
    assert perception_params("default").crop_before_voxel  # default crops first, then down-samples
    assert n["raw"] == len(pts) >= n["crop"] >= n["voxel"] >= n["non_plane"] >= n["tray"] > n["left"] > 0
    assert len(res.tray_points) == n["tray"]
    assert len(res.handle_points["left"]) == n["left"]
    a, b, c, d = res.plane
    assert c > 0.99 and abs(np.hypot(np.hypot(a, b), c) - 1) < 1e-9
    assert all(t >= 0 for t in res.timings_s.values())


# --------------------------------------------------------------------------- failures


@pytest.mark.parametrize("profile", ["default", "thesis"])
def test_no_tray_cluster(profile):
    empty = _run(profile, np.zeros((0, 3)))
    assert not empty.found and empty.reason == "no tray cluster" and empty.left is None
    nan = _run(profile, np.full((50, 3), np.nan))
    assert not nan.found and nan.reason == "no tray cluster"
    pts, _, _ = tray_cloud(seed=5, with_tray=False)
    res = _run(profile, pts, 5)
    assert not res.found and res.reason == "no tray cluster"
    assert res.n_points["raw"] == len(pts) and res.tray_points is None


def test_hidden_handles_are_reported_not_guessed():
    # a cloud cut off beyond the short walls: the handles are missing
    pts, _, _ = tray_cloud(seed=6)
    res = _run("default", pts[np.abs(pts[:, 1]) < 0.185], 6)
    assert not res.found and res.reason in ("no handle points", "handle region too wide")


# --------------------------------------------------------------------------- params


def test_params_validation():
    with pytest.raises(ValidationError):
        perception_params("default", {"voxel": {"leaf": -0.01}})
    with pytest.raises(ValidationError, match="crop box is empty along x"):
        perception_params("default", {"crop": {"x": [1.0, 0.5]}})
    with pytest.raises(ValidationError, match="empty along z"):
        PerceptionParams.model_validate({"crop": {"z": [0.7, 0.7]}})
    with pytest.raises(ValidationError):
        perception_params("default", {"cluster": {"min_size": 100, "max_size": 10}})
    with pytest.raises(ValidationError):
        perception_params("default", {"plane": {"iterations": 0}})
    with pytest.raises(ValidationError):
        perception_params("default", {"readings": {"k": 0}})
    with pytest.raises(ValidationError):
        perception_params("default", {"voxel": {"size": 0.01}})  # extra keys forbidden
    with pytest.raises(ValueError, match="default.*thesis"):
        perception_params("fancy")
    assert perception_params("default", {"voxel": {"leaf": 0}}).voxel.leaf is None
    assert perception_params("default", {"voxel": {"leaf": None}}).voxel.leaf is None


def test_profiles_and_deep_merge():
    assert set(PROFILES) == {"thesis", "default"}
    t = perception_params("thesis")
    assert t.voxel.leaf == 0.01 and t.crop.x == (-1.0, 3.5) and t.crop.z == (0.1, 3.5)
    assert (t.plane.iterations, t.plane.threshold) == (200, 0.02)
    assert (t.cluster.tolerance, t.cluster.min_size, t.cluster.max_size) == (0.025, 200, 50000)
    assert t.cluster.select == "largest" and t.handles.method == "outermost"
    d = perception_params("default", {"plane": {"iterations": 50}})
    ref = perception_params("default")
    assert d.plane.iterations == 50 and d.plane.threshold == ref.plane.threshold
    assert d.crop == ref.crop and PROFILES["default"]["plane"]["iterations"] != 50


# --------------------------------------------------------------------------- determinism

_SCRIPT = """
import sys, numpy as np
sys.path.insert(0, {tests!r})
from synthetic_tray import tray_cloud
from waiter_cli.perception.params import perception_params
from waiter_cli.perception.pipeline import locate_handles
pts, _, _ = tray_cloud(0.59, 0.02, 0.07, seed=11)
for prof in ("default", "thesis"):
    r = locate_handles(pts, perception_params(prof), np.random.default_rng(7))
    print(prof, [repr(float(v)) for v in (*r.left, *r.right, *r.plane)], r.n_points["tray"])
"""


def _signature():
    pts, _, _ = tray_cloud(0.59, 0.02, 0.07, seed=11)
    out = []
    for prof in ("default", "thesis"):
        r = locate_handles(pts, perception_params(prof), np.random.default_rng(7))
        out.append(f"{prof} {[repr(float(v)) for v in (*r.left, *r.right, *r.plane)]} {r.n_points['tray']}")
    return out


def test_same_seed_bit_identical():
    pts, _, _ = tray_cloud(0.59, 0.02, 0.07, seed=11)
    for prof in ("default", "thesis"):
        a = locate_handles(pts, perception_params(prof), np.random.default_rng(7))
        b = locate_handles(pts.copy(), perception_params(prof), np.random.default_rng(7))
        for attr in ("left", "right", "tray_points"):
            assert np.array_equal(getattr(a, attr), getattr(b, attr)), (prof, attr)
        assert a.plane == b.plane and a.n_points == b.n_points
        for k in a.handle_points:
            assert np.array_equal(a.handle_points[k], b.handle_points[k])


def test_bit_identical_in_fresh_process():
    code = _SCRIPT.format(tests=str(Path(__file__).parent))
    # a different thread configuration too: nothing may depend on BLAS/OpenMP threading
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120, env=env
    )
    assert out.stdout.strip().splitlines() == _signature()


# --------------------------------------------------------------------------- helpers


def test_average_readings():
    pts, left, right = tray_cloud(seed=8, with_floor=False)
    rs = [_run("default", tray_cloud(seed=8 + i, with_floor=False)[0], i) for i in range(3)]
    failed = _run("default", np.zeros((0, 3)))
    avg = average_readings(rs + [failed])
    assert avg.found and avg.n_readings == 4
    np.testing.assert_allclose(avg.left, np.mean([r.left for r in rs], axis=0))
    assert np.linalg.norm(avg.left - left) < 0.005
    assert avg.timings_s["plane"] == pytest.approx(sum(r.timings_s["plane"] for r in rs + [failed]))
    none = average_readings([failed, failed])
    assert not none.found and none.reason == "no tray cluster"
    assert not average_readings([]).found


def test_canonical_labels_and_voxel():
    raw = np.array([5, 5, 2, 7, 7, 7, -1, 2, 5])
    # sizes: 5 -> 3 (first 0), 7 -> 3 (first 3), 2 -> 2; noise stays -1
    np.testing.assert_array_equal(canonical_labels(raw), [0, 0, 2, 1, 1, 1, -1, 2, 0])
    pts = np.array([[0.001, 0.001, 0.001], [0.003, 0.001, 0.001], [0.012, 0.0, 0.0], [-0.001, 0.0, 0.0]])
    v = voxel_downsample(pts, 0.01)
    np.testing.assert_allclose(v, [[-0.001, 0, 0], [0.002, 0.001, 0.001], [0.012, 0, 0]])
    assert voxel_downsample(pts, None) is pts
