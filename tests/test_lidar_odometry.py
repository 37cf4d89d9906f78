"""The Hokuyo model (thesis Table 4: +-40 mm; no return beyond range, NaN on grazing hits) and
the wheel odometry's per-trial systematic wheel-radius error, seeded."""

from __future__ import annotations

import numpy as np
import pytest

from waiter_cli.config.scenario import LidarSetup, OdometryNoise, RangeNoise, Scenario
from waiter_cli.config.world import World
from waiter_cli.sim.client import open_client
from waiter_cli.sim.odometry import WheelOdometry
from waiter_cli.sim.world import build_world

HALL = World(name="hall", interior={"x": [-1.0, 3.0], "y": [-12.0, 12.0]})


@pytest.fixture(scope="module")
def hall():
    scen = Scenario(name="hall", world="hall", tray=None, robot={"start": {"x": 0.0, "y": 0.0, "yaw": 0.0}})
    with open_client() as client:
        yield build_world(client, scen, HALL, None)


def test_hokuyo_noise_matches_table_4_and_is_seeded(hall):
    from waiter_cli.sim.lidar import Lidar

    setup = LidarSetup(beams=361, fov_deg=270, noise=RangeNoise(model="hokuyo"))
    lidar = Lidar(hall.client, setup, hall.robot.body)
    exact, _, _ = lidar.cast(hall.lidar_pose())
    scans = np.array([lidar.scan(hall.lidar_pose(), np.random.default_rng(s)) for s in range(40)])
    again = lidar.scan(hall.lidar_pose(), np.random.default_rng(0))
    assert np.array_equal(np.isnan(again), np.isnan(scans[0])) and np.allclose(again, scans[0], equal_nan=True)
    ok = np.isfinite(scans).all(axis=0)
    err = scans[:, ok] - exact[ok]
    assert 0.017 < err.std() < 0.023  # sigma 0.02 m: +-40 mm as a 95 % bound
    assert np.mean(np.abs(err) <= 0.04) > 0.93


def test_hokuyo_returns_nothing_on_grazing_hits_and_beyond_range(hall):
    from waiter_cli.sim.lidar import Lidar

    angles = np.linspace(-135, 135, 271)
    lidar = Lidar(hall.client, LidarSetup(beams=271, fov_deg=270, range_max=30.0), hall.robot.body)
    r = lidar.scan(hall.lidar_pose(), np.random.default_rng(0))
    # the robot at (0, 0) facing +x in a 4 x 24 m hall: beams straight along the hall meet the
    # end walls head-on, beams straight ahead the near wall; beams between 95 and 135 deg meet
    # the wall behind the robot (x = -1) more than 80 deg from its normal: NaN
    assert np.isfinite(r[np.abs(np.abs(angles) - 90) < 5]).all()
    assert np.isfinite(r[np.abs(angles) < 60]).all()
    steep = (np.abs(angles) > 95) & (np.abs(angles) < 135)
    assert np.isnan(r[steep]).any()
    assert not np.isnan(r[~steep & (np.abs(np.abs(angles) - 90) >= 5)]).all()
    short = Lidar(hall.client, LidarSetup(beams=271, fov_deg=270, range_max=2.0), hall.robot.body)
    r2 = short.scan(hall.lidar_pose(), np.random.default_rng(0))
    assert np.isinf(r2).any() and np.nanmax(r2[np.isfinite(r2)]) < 2.0


def test_wheel_radius_error_is_systematic_per_trial_and_seeded():
    noise = OdometryNoise(slip_sigma=0.0, radius_sigma=0.005)
    a = WheelOdometry.from_noise(noise, np.random.default_rng(3))
    b = WheelOdometry.from_noise(noise, np.random.default_rng(3))
    c = WheelOdometry.from_noise(noise, np.random.default_rng(4))
    assert a.radius_error == b.radius_error != c.radius_error and a.radius_error != (0.0, 0.0)
    for odo in (a, c):
        odo.update(0.0, 0.0)
        for k in range(1, 101):  # both wheels 100 rad: a straight line, bent by the radius difference
            odo.update(k * 1.0, k * 1.0)
    el, er = a.radius_error
    assert a.distance == pytest.approx(100 * a.radius * (1 + (el + er) / 2), rel=1e-6)
    assert a.yaw == pytest.approx(100 * a.radius * (er - el) / a.separation, rel=1e-3)
    exact = WheelOdometry.from_noise(OdometryNoise(slip_sigma=0.0, radius_sigma=0.0), None)
    assert exact.radius_error == (0.0, 0.0)


def test_navigator_obstacle_layer_skips_nan_beams():
    """A NaN beam (grazing, invalid) says nothing about the cells along it: the obstacle layer
    keeps what is marked there; a no-return beam (+inf) clears up to raytrace_range."""
    from types import SimpleNamespace

    from waiter_cli.navigation.costmap import Costmap
    from waiter_cli.navigation.sensing import SensingMixin

    layer = Costmap.empty((40, 40), 0.05)
    layer.obstacles[20, 30] = layer.obstacles[30, 20] = True  # 0.5 m east and north of the sensor
    nav = SimpleNamespace(p=SimpleNamespace(raytrace_range=3.0, obstacle_range=2.5), lidar_layer=layer,
                          lidar=SimpleNamespace(angles=np.array([0.0, np.pi / 2])), range_max=10.0,
                          scan=np.array([np.nan, np.inf]), tracker=None)  # no people tracked
    SensingMixin._lidar_update(nav, (1.025, 1.025, 0.0))
    assert layer.obstacles[20, 30]  # behind a NaN beam: kept
    assert not layer.obstacles[30, 20]  # along a no-return beam: cleared
