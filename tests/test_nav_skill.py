"""The navigator on a shared client: the physics settings are restored after ``go_to`` (also
when it raises), held bodies (touching the robot: no collision; touching the world: a
collision), and the ``drive`` skill's verdict. Small scenes, few physics steps."""

from __future__ import annotations

import contextlib

import numpy as np
import pybullet as p
import pytest
from test_nav_sim import ROOM, room_map, scenario  # noqa: E402  (tests/ is on sys.path)

from waiter_cli.config.scenario import TraySetup
from waiter_cli.navigation.navigator import Navigator, NavParams
from waiter_cli.navigation.navparams import NavResult
from waiter_cli.navigation.planner import GOAL_TOO_CLOSE
from waiter_cli.navigation.skill import drive, nav_failure
from waiter_cli.sim.client import open_client
from waiter_cli.sim.settings import PhysicsSettings, physics_parameters
from waiter_cli.sim.world import build_world
from waiter_cli.skills import Failure

START = (1.0, 1.0, 0.0)
CLIENT = {"fixedTimeStep": 1.0 / 120.0, "numSolverIterations": 50}  # the scenario's step, the client's 50
# touches the front of the robot's base (at x = 1.143 for the robot at START), 5 cm above the floor
FRONT_BOX = {"name": "box", "shape": "box", "size": [0.1, 0.3, 0.15], "pose": {"x": 1.1925, "y": 1.0, "z": 0.125}}
STAND = {"name": "stand", "shape": "box", "size": [0.6, 0.6, 0.6], "pose": {"x": 3.0, "y": 2.5, "z": 0.3}}


def rngs():
    return {k: np.random.default_rng(i) for i, k in enumerate(("lidar", "camera", "odometry", "pf"))}


@contextlib.contextmanager
def scene(extra=(), tray: TraySetup | None = None):
    scen = scenario(START, extra)
    if tray is not None:
        scen = scen.model_copy(update={"tray": tray})
    with open_client(timestep=scen.physics.timestep) as client:
        yield build_world(client, scen, ROOM, None)


def navigator(sim, **kw):
    held = kw.pop("held", ())
    return Navigator(sim, room_map(), NavParams(timeout_s=30.0, **kw), rngs(), START, held=held)


def test_physics_settings_are_restored_on_an_exception():
    with open_client(timestep=1.0 / 240.0) as client:
        before = physics_parameters(client)
        with pytest.raises(ValueError), PhysicsSettings(client, solver_iterations=7) as ps:
            ps.set_time_step(0.01)
            assert physics_parameters(client) == {"fixedTimeStep": 0.01, "numSolverIterations": 7}
            raise ValueError
        assert physics_parameters(client) == before
        with pytest.raises(RuntimeError):
            ps.set_time_step(0.02)  # outside the with-block


def test_go_to_restores_the_time_step_and_solver_iterations_when_it_raises():
    """The defaults drive at 1/30 s with 10 solver iterations; the client has 1/120 s and 50.
    (A go_to that returns: tests/test_nav_sim.py's ``navigate`` checks every drive.)"""
    with scene() as sim:
        assert physics_parameters(sim.client) == CLIENT
        limits = sim.robot.limits
        nav = navigator(sim)
        assert physics_parameters(sim.client) == CLIENT and sim.robot.limits is limits  # __init__ changes nothing
        seen, compute = [], nav.dwa.compute

        def failing(*a, **k):
            seen.append(physics_parameters(sim.client))
            if len(seen) == 5:
                raise RuntimeError("boom")
            return compute(*a, **k)

        nav.dwa.compute = failing
        with pytest.raises(RuntimeError, match="boom"):
            nav.go_to((2.6, 1.4, 0.5))
        assert seen[0] == {"fixedTimeStep": 1.0 / 120.0, "numSolverIterations": 10}
        assert seen[-1] == {"fixedTimeStep": 1.0 / 30.0, "numSolverIterations": 10}  # driving, coarse step
        assert physics_parameters(sim.client) == CLIENT
        assert sim.robot.limits is limits


def test_a_held_body_touching_the_robot_is_not_a_collision():
    with scene(extra=[FRONT_BOX]) as sim:
        for held, expect in (((), ["box"]), (("box",), []), ((sim.bodies["box"],), [])):
            with sim.preserved():
                nav = navigator(sim, held=held)
                nav.stop(0.2)
                assert nav.collided_with == expect, held
                assert nav.collisions == len(expect)


def test_a_held_tray_on_a_table_and_a_held_box_on_the_floor_are_collisions():
    tray = TraySetup(table="stand", pose={"x": 3.0, "y": 2.5, "yaw": 0.0})
    with scene(extra=[STAND], tray=tray) as sim:
        with sim.preserved():
            nav = navigator(sim)
            nav.stop(0.2)
            assert nav.collisions == 0  # the robot touches neither
        with sim.preserved():
            nav = navigator(sim, held=("tray",))
            nav.stop(0.2)
            assert nav.collided_with == ["tray-stand"] and nav.collisions == 1
        half = [0.05, 0.05, 0.05]
        box = p.createMultiBody(0.2, p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=sim.client),
                                basePosition=[2.0, 2.5, 0.05], physicsClientId=sim.client)
        nav = navigator(sim, held=(box,))  # an id, not in sim.bodies
        nav.stop(0.2)
        assert nav.collided_with == [f"body{box}-floor"]


def test_drive_returns_a_failure_for_a_refused_goal_and_restores_the_client():
    with scene() as sim:
        out = drive(sim, room_map(), NavParams(timeout_s=30.0), rngs(), START, (4.9, 1.0, 0.0))
        assert isinstance(out, Failure) and out.stage == "global_planner" and GOAL_TOO_CLOSE in out.reason
        assert physics_parameters(sim.client) == CLIENT


def test_nav_failure_is_the_one_verdict_rule():
    assert nav_failure(NavResult(True)) is None
    assert nav_failure(NavResult(False, "timeout", "late")) == Failure("timeout", "late")
    assert nav_failure(NavResult(True, collisions=2, collided_with=["a", "tray-b"])) == Failure(
        "collision", "2 contact(s) with a,tray-b")
    assert nav_failure(NavResult(False, "local_planner", "blocked", collisions=1, collided_with=["a"])) == Failure(
        "collision", "1 contact(s) with a; then local_planner: blocked")
    assert nav_failure(NavResult(False, "collision", "stuck", collisions=1, collided_with=["a"])) == Failure(
        "collision", "1 contact(s) with a")
