"""LiDAR and depth camera against boxes at known places (real PyBullet rendering/ray casts)."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from waiter_cli.config.scenario import CameraSetup, DepthNoise, LidarSetup, RangeNoise, Scenario
from waiter_cli.config.world import World
from waiter_cli.sim.camera import DepthCamera, apply_depth_noise, camera_pose_world, look_at, sigma_of_z, to_frame
from waiter_cli.sim.client import open_client
from waiter_cli.sim.lidar import Lidar
from waiter_cli.sim.world import build_world

FACE_X = 2.0  # the box's front face (world x); the robot stands at the origin facing +x


def _world(box_z: float, box_h: float) -> World:
    return World(name="box_room", interior={"x": [-3, 4], "y": [-3, 3]},
                 objects=[{"name": "box", "shape": "box", "size": [1.0, 1.5, box_h],
                           "pose": {"x": FACE_X + 0.5, "y": 0.0, "z": box_z}}])


@pytest.fixture(scope="module")
def room():
    scen = Scenario(name="box_room", tray=None, robot={"start": {"x": 0, "y": 0, "yaw": 0}})
    with open_client() as client:
        yield build_world(client, scen, _world(0.5, 1.0), None)


# ------------------------------------------------------------------- LiDAR
def _box_beams(lidar, sim, T):
    _, body, _ = lidar.cast(T)
    return body == sim.bodies["box"]


def _expected_ranges(lidar, T):
    ang = lidar.angles + math.atan2(T[1, 0], T[0, 0])
    return (FACE_X - T[0, 3]) / np.cos(ang)


def test_lidar_exact_without_noise(room):
    lidar = Lidar(room.client, LidarSetup(noise=RangeNoise(model="none")), room.robot.body)
    T = room.robot.link_pose("hokuyo_link")
    assert T[2, 3] == pytest.approx(0.301, abs=2e-3)
    on_box = _box_beams(lidar, room, T)
    assert on_box.sum() > 150  # the box spans +-0.75 m at 1.9 m: +-21.5 deg of 270 deg, ~172 beams
    r = lidar.scan(T)
    np.testing.assert_allclose(r[on_box], _expected_ranges(lidar, T)[on_box], atol=1e-5)
    assert np.isfinite(r).all() and (r >= 0.05).all() and (r <= 30.0).all()  # walls all round
    pts = lidar.scan_points(r)
    assert pts.shape == (1081, 2)
    centre = np.argmin(np.abs(lidar.angles))
    np.testing.assert_allclose(pts[centre], [FACE_X - T[0, 3], 0.0], atol=1e-5)


def test_lidar_noise_is_gaussian_and_seeded(room):
    setup = LidarSetup(noise=RangeNoise(model="gaussian", sigma=0.01))
    lidar = Lidar(room.client, setup, room.robot.body)
    T = room.robot.link_pose("hokuyo_link")
    on_box = _box_beams(lidar, room, T)
    exp = _expected_ranges(lidar, T)[on_box]
    errs = np.concatenate([lidar.scan(T, np.random.default_rng(s))[on_box] - exp for s in range(20)])
    assert abs(errs.mean()) < 0.002
    assert errs.std() == pytest.approx(0.01, rel=0.1)
    np.testing.assert_array_equal(lidar.scan(T, np.random.default_rng(3)), lidar.scan(T, np.random.default_rng(3)))


def test_lidar_never_sees_the_robot(room):
    lidar = Lidar(room.client, LidarSetup(noise=RangeNoise(model="none")), room.robot.body)
    T = room.robot.link_pose("hokuyo_link")
    dirs = lidar._dirs @ T[:3, :3].T
    # without the filter, many beams would hit Phoebe's own columns and arms
    raw = p.rayTestBatch((T[:3, 3] + 0.05 * dirs).tolist(), (T[:3, 3] + 30 * dirs).tolist(),
                         collisionFilterMask=-1, physicsClientId=room.client)
    assert sum(h[0] == room.robot.body for h in raw) > 50
    poses = [np.zeros(7), np.array([1.5, -1.57, 0, 0, 0, 0, 0]), np.array([0.0, 1.2, 0.0, 1.5, 0.0, 1.0, 0.0])]
    for q in poses:
        for side in ("right", "left"):
            room.robot.set_arm_positions(side, q if side == "right" else q * [-1, 1, -1, 1, -1, 1, -1], reset=True)
        _, body, _ = lidar.cast(room.robot.link_pose("hokuyo_link"))
        assert room.robot.body not in set(body.tolist())
        assert (body >= 0).all()


# ------------------------------------------------------------------ camera
@pytest.fixture(scope="module")
def face_room():
    """A box whose front face (x = 2) fills the middle of the camera's view at tilt 0."""
    scen = Scenario(name="face_room", tray=None, robot={"start": {"x": 0, "y": 0, "yaw": 0}})
    with open_client() as client:
        yield build_world(client, scen, _world(1.2, 1.0), None)


def _face_points(sim, setup, rng=None):
    cam = DepthCamera(sim.client, setup)
    T = camera_pose_world(sim)
    frame = cam.capture(T, rng)
    on_box = frame.segmentation[frame.pixels[:, 0], frame.pixels[:, 1]] == sim.bodies["box"]
    return frame, to_frame(frame.points, T)[on_box], T


def test_camera_pose_looks_forward(face_room):
    T = camera_pose_world(face_room)
    np.testing.assert_allclose(T[:3, 2], [1, 0, 0], atol=1e-3)   # optical z = robot forward
    np.testing.assert_allclose(T[:3, 0], [0, -1, 0], atol=1e-3)  # image x = robot right
    assert T[2, 3] == pytest.approx(1.318 + 0.0012, abs=5e-3)


def test_depth_cloud_of_a_box_face_is_exact_without_noise(face_room):
    setup = CameraSetup(width=320, height=240, noise=DepthNoise(model="none"))
    frame, pts, T = _face_points(face_room, setup)
    assert len(pts) > 10000
    off = pts[:, 0] - FACE_X
    assert abs(off.mean()) < 1e-3 and np.abs(off).max() < 1e-4
    # the face's edges land where they should: y in [-0.75, 0.75], z in [0.7, 1.7] (clipped by the view)
    assert pts[:, 1].min() == pytest.approx(-0.75, abs=0.02) and pts[:, 1].max() == pytest.approx(0.75, abs=0.02)
    assert pts[:, 2].min() == pytest.approx(0.7, abs=0.02)
    np.testing.assert_array_equal(np.isnan(frame.depth).sum() + frame.n_points, 320 * 240)


def test_depth_cloud_tilted_view_is_exact(face_room):
    """Off-axis: pixel-centre conventions matter here (half a pixel is ~1 mm at 2 m)."""
    setup = CameraSetup(width=320, height=240, noise=DepthNoise(model="none"))
    cam = DepthCamera(face_room.client, setup)
    T = look_at([0.3, 0.2, 1.4], [FACE_X, -0.6, 0.9])
    frame = cam.capture(T)
    on_box = frame.segmentation[frame.pixels[:, 0], frame.pixels[:, 1]] == face_room.bodies["box"]
    pts = to_frame(frame.points, T)[on_box]
    assert len(pts) > 5000
    assert np.abs(pts[:, 0] - FACE_X).mean() < 1e-4


def test_depth_noise_matches_the_model(face_room):
    setup = CameraSetup(width=320, height=240, noise=DepthNoise(model="axial_quadratic"))
    _, pts, T = _face_points(face_room, setup, np.random.default_rng(1))
    # the face is almost frontal: the axial (optical z) error is the x error in the world
    z = FACE_X - T[0, 3]
    off = pts[:, 0] - FACE_X
    sigma = float(sigma_of_z(np.array([z]), setup.noise)[0])
    assert abs(off.mean()) < 4 * sigma / math.sqrt(len(off)) + 2e-4
    assert off.std() == pytest.approx(sigma, rel=0.1)  # rays off-axis are a little longer


def test_xtion_on_a_rendered_face(face_room):
    """The default (xtion) camera on the box face 1.98 m away: disparity noise and 1/8 px
    quantisation (sigma ~ z^2 (0.07 px, step / sqrt(12)) / (f b)), the face's mean depth
    unbiased, and no depth along the face's left edge (the projector's shadow side)."""
    setup = CameraSetup(width=320, height=240)
    assert setup.noise.model == "xtion"
    frame, pts, T = _face_points(face_room, setup, np.random.default_rng(4))
    exact, _, _ = _face_points(face_room, CameraSetup(width=320, height=240, noise=DepthNoise(model="none")))
    z = FACE_X - T[0, 3]
    fb = 580 * 0.075
    sigma = z * z / fb * math.hypot(0.07, 0.125 / math.sqrt(12))
    off = pts[:, 0] - FACE_X
    assert abs(np.mean(off[np.abs(off) < 0.05])) < 1.5e-3  # quantised to ~11 mm steps, dithered by the noise
    assert 0.6 * sigma < np.std(off[np.abs(off) < 0.05]) < 1.6 * sigma
    assert frame.n_points < exact.n_points  # shadow, edge and grazing dropouts
    seg = frame.segmentation == face_room.bodies["box"]
    cols = np.flatnonzero(seg.any(axis=0))
    left = seg[:, cols[0]] & ~np.isnan(exact.depth[:, cols[0]])
    assert np.isnan(frame.depth[:, cols[0]][left]).mean() > 0.5


def test_same_seed_same_cloud(face_room):
    setup = CameraSetup(width=160, height=120)
    cam = DepthCamera(face_room.client, setup)
    T = camera_pose_world(face_room)
    a = cam.capture(T, np.random.default_rng(5))
    b = cam.capture(T, np.random.default_rng(5))
    c = cam.capture(T, np.random.default_rng(6))
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.pixels, b.pixels)
    np.testing.assert_array_equal(a.depth, b.depth)
    assert not np.array_equal(a.points, c.points)
    with pytest.raises(ValueError):
        cam.capture(T)  # a noisy camera needs an rng


def test_quantisation_steps_inverse_depth():
    noise = DepthNoise(model="axial_quadratic", sigma0=0.0, k=0.0, quantisation=0.002)
    z = np.linspace(0.5, 4.5, 20001)
    out = apply_depth_noise(z, noise, np.random.default_rng(0))
    levels = 1.0 / out / noise.quantisation
    np.testing.assert_allclose(levels, np.round(levels), atol=1e-6)  # 1/z on a grid of 0.002 1/m
    assert np.all(np.abs(out - z) <= 0.5 * noise.quantisation * out * z * (1 + 1e-6))  # step ~ q z^2
    assert len(np.unique(out)) < len(z) / 10
    exact = apply_depth_noise(z, DepthNoise(model="none"), None)
    np.testing.assert_array_equal(exact, z)
