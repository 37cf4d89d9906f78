"""The carry model (sim/carry_model.py): the arms fixed while they only hold a posture, the
fingers joints; the hand-overs keep every link's pose and velocity."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from waiter_cli.config.resolve import load_scenario
from waiter_cli.sim.carry_model import link_states, to_carry_model, to_full_model
from waiter_cli.sim.client import open_client
from waiter_cli.sim.world import build_world

HERE = Path(__file__).parent


def _same(a, b, pos=1e-9, vel=1e-6):
    for name, (T, v, w) in a.items():
        T2, v2, w2 = b[name]
        np.testing.assert_allclose(T2, T, atol=pos, err_msg=name)
        np.testing.assert_allclose(v2, v, atol=vel, err_msg=name)
        np.testing.assert_allclose(w2, w, atol=vel, err_msg=name)


@pytest.fixture(scope="module")
def moving():
    scen, world = load_scenario("cafe", HERE / "x")
    with open_client(timestep=scen.physics.timestep) as client:
        sim = build_world(client, scen, world, np.random.default_rng(0))
        sim.robot.set_arm_positions("right", [1.2, -1.3, 0.1, -0.5, 0.2, 0.3, 0.0])
        sim.robot.close_gripper("right", 5.0)
        sim.step(600)  # the arm reaches its posture and holds it
        sim.robot.drive(0.2, 0.3)
        sim.step(120)
        yield sim


def test_the_hand_overs_keep_every_link_pose_and_velocity(moving):
    sim = moving
    before = link_states(sim)
    n_links = len(sim.robot.links)
    fingers = sim.robot.gripper_position("right")
    to_carry_model(sim)
    assert sim.robot.frozen_arm_q is not None and len(sim.robot.links) < n_links
    assert "right_arm_gripper_finger1_joint" in sim.robot.joints  # the fingers stay joints
    assert sim.robot.gripper_position("right") == pytest.approx(fingers, abs=1e-12)
    assert sim.names[sim.robot.body] == "robot"
    # poses to 1 um (the merged frames are written to the URDF text); the arm joints moved a few mrad/s in the held posture: their links' velocities relative to
    # the base are dropped (|v| of a link 0.7 m out at 5 mrad/s: 3.5 mm/s)
    _same(before, link_states(sim), pos=1e-6, vel=5e-3)
    sim.step(24)
    mid = link_states(sim)
    to_full_model(sim)
    assert sim.robot.frozen_arm_q is None and len(sim.robot.links) == n_links
    _same(mid, link_states(sim), pos=1e-6, vel=1e-6)
    sim.step(24)  # and it drives on
    assert sim.robot.base_pose()[0] != pytest.approx(before["base_footprint"][0][0, 3], abs=1e-3)


def test_a_recording_keeps_the_full_models_joints_through_the_hand_overs():
    from waiter_cli.sim.recorder import recording

    scen, world = load_scenario("cafe", HERE / "x")
    with recording(True) as rec, open_client(timestep=scen.physics.timestep) as client:
        sim = build_world(client, scen, world, np.random.default_rng(0))
        width = len(rec.q[-1])
        to_carry_model(sim)
        sim.step(48)
        to_full_model(sim)
        sim.step(48)
    assert {len(q) for q in rec.q} == {width}
    assert sim.robot.body in rec.bodies
