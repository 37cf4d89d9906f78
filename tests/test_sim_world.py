"""The cafe scene in PyBullet: what is built, where the tray and robot are, jitter."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from waiter_cli.config.resolve import load_scenario
from waiter_cli.sim.client import open_client
from waiter_cli.sim.contacts import body_contacts, robot_contacts
from waiter_cli.sim.world import build_world

HERE = Path(__file__).parent


def scenario(ref):
    return load_scenario(ref, HERE / "x")


@pytest.fixture(scope="module")
def cafe():
    scen, world = scenario("cafe")
    with open_client(timestep=scen.physics.timestep) as client:
        yield build_world(client, scen, world, np.random.default_rng(0))


def test_cafe_builds_everything(cafe):
    names = set(cafe.bodies)
    assert {"floor", "wall_north", "wall_south", "wall_east", "wall_west", "tray"} <= names
    assert {o.name for o in cafe.world.objects} <= names
    assert cafe.robot.body not in cafe.bodies.values()
    n_bodies = p.getNumBodies(physicsClientId=cafe.client)
    assert n_bodies == len(cafe.bodies) + 1  # + the robot
    # a table is one multibody: foot (base), column, top
    assert p.getNumJoints(cafe.bodies["tray_table"], physicsClientId=cafe.client) == 2
    np.testing.assert_allclose(cafe.table_pose("tray_table")[:3, 3], [2.0, 6.0, 0.637])
    np.testing.assert_allclose(cafe.table_pose("cafe_table_1")[:3, 3], [2.4, -1.6, 0.775])


def test_walls_enclose_the_interior(cafe):
    hit = p.rayTestBatch([[0.0, 0.0, 0.5]] * 4, [[20, 0, 0.5], [-20, 0, 0.5], [0, 30, 0.5], [0, -30, 0.5]],
                         physicsClientId=cafe.client)
    got = {cafe.names[h[0]]: h[3] for h in hit}
    assert got["wall_east"][0] == pytest.approx(4.3, abs=1e-6)
    assert got["wall_west"][0] == pytest.approx(-5.1, abs=1e-6)
    assert got["wall_north"][1] == pytest.approx(10.45, abs=1e-6)
    assert got["wall_south"][1] == pytest.approx(-11.05, abs=1e-6)


def test_tray_rests_on_its_table_and_stays(cafe):
    T0 = cafe.tray_pose()
    assert T0[2, 3] == pytest.approx(0.637, abs=1e-3)
    assert T0[2, 2] > math.cos(math.radians(0.5))  # level
    np.testing.assert_allclose(T0[:2, 3], [2.0, 5.95], atol=1e-3)
    assert body_contacts(cafe.client, cafe.tray_id, cafe.bodies["tray_table"])  # touching the table
    with cafe.preserved():
        cafe.step_seconds(2.0)
        T1 = cafe.tray_pose()
    assert np.abs(T1[:3, 3] - T0[:3, 3]).max() < 5e-4
    assert np.abs(T1[:3, :3] - T0[:3, :3]).max() < 1e-3
    np.testing.assert_allclose(cafe.tray_pose(), T0, atol=1e-12)  # preserved() restored the state


def test_robot_starts_at_the_scenario_pose(cafe):
    x, y, yaw = cafe.robot.base_pose()
    assert (x, y) == pytest.approx((2.0, 5.38), abs=2e-3)
    assert yaw == pytest.approx(math.pi / 2, abs=2e-3)
    assert cafe.robot_start == pytest.approx((2.0, 5.38, 1.5707963))
    pan, tilt = cafe.robot.ptu_angles()
    assert (pan, tilt) == pytest.approx((0.0, 0.0), abs=1e-3)
    assert not robot_contacts(cafe.client, cafe.robot, cafe.bodies, ignore=("floor",))
    floor = robot_contacts(cafe.client, cafe.robot, cafe.bodies)
    assert {c.other for c in floor} == {"floor"}
    assert {c.robot_link for c in floor} >= {"left_wheel_link", "right_wheel_link"}


def test_handles_in_base_match_the_geometry(cafe):
    T_tray = cafe.tray_pose()
    x, y, yaw = cafe.robot.base_pose()
    h = cafe.handles_in_base()
    for side, key in (("left", "minus_x"), ("right", "plus_x")):   # robot faces +y, tray x = world x
        pt = np.asarray(getattr(cafe.tray_model.handles, key))
        w = T_tray[:3, :3] @ pt + T_tray[:3, 3]
        d = w[:2] - (x, y)
        expect = [math.cos(yaw) * d[0] + math.sin(yaw) * d[1], -math.sin(yaw) * d[0] + math.cos(yaw) * d[1],
                  w[2] - cafe.base_matrix()[2, 3]]
        np.testing.assert_allclose(h[side], expect, atol=2e-4)
    assert h["left"][1] > 0 > h["right"][1]
    # roughly the thesis numbers: 0.57 m ahead, +-0.272 m sideways, 0.637 + 0.055 m up
    np.testing.assert_allclose(h["left"], [0.57, 0.272, 0.692], atol=3e-3)
    np.testing.assert_allclose(h["right"], [0.57, -0.272, 0.692], atol=3e-3)


JITTER = {"name": "j", "extends": "cafe_tray_jitter", "robot": {"start_jitter": {"xy": 0.05, "yaw_deg": 3.0}}}


def _build(ref, seed):
    scen, world = scenario(ref)
    with open_client() as client:
        sw = build_world(client, scen, world, np.random.default_rng(seed))
        return sw.robot_start, sw.tray_start, sw.tray_pose(), sw.robot.base_pose()


def test_jitter_follows_the_rng_and_repeats():
    a = _build(JITTER, 7)
    b = _build(JITTER, 7)
    c = _build(JITTER, 8)
    assert a[0] == b[0] and a[1] == b[1] and a[3] == b[3]
    np.testing.assert_array_equal(a[2], b[2])  # bit-identical after settling
    assert a[1] != c[1] and a[0] != c[0]
    u = np.random.default_rng(7).uniform(-1, 1, 6)  # robot (x, y, yaw), then tray (x, y, yaw)
    assert a[0] == pytest.approx((2.0 + 0.05 * u[0], 5.38 + 0.05 * u[1], 1.5707963 + math.radians(3) * u[2]))
    assert a[1] == pytest.approx((2.0 + 0.03 * u[3], 5.95 + 0.03 * u[4], math.radians(5) * u[5]))
    np.testing.assert_allclose(a[2][:2, 3], a[1][:2], atol=1e-3)  # the tray stays where it was put


def test_no_tray():
    scen, world = scenario({"name": "empty", "extends": "cafe", "tray": None})
    with open_client() as client:
        sw = build_world(client, scen, world, None)
        assert sw.tray_id is None and "tray" not in sw.bodies
        with pytest.raises(ValueError):
            sw.tray_pose()


def test_sensor_factories(cafe):
    cam = cafe.make_camera()
    assert (cam.width, cam.height) == (640, 480) and cam.f == pytest.approx(577.2, abs=0.1)
    lidar = cafe.make_lidar()
    assert len(lidar.angles) == 1081
    odo = cafe.make_odometry(np.random.default_rng(0))
    assert odo.pose == pytest.approx(cafe.robot.base_pose())
    assert odo.update(*cafe.robot.wheel_angles()) == pytest.approx(cafe.robot.base_pose())
