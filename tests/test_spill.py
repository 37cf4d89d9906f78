"""Cups on the tray and the spill model (issue 28): a hard brake at carry speed spills a full
cup, the carry's own profile does not, a cup at rest on a still tray never spills; the model's
first-mode frequency and quasi-static angle; bad load input is a one-line error."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from waiter_cli.config.load import Cup
from waiter_cli.config.resolve import load_scenario
from waiter_cli.integration.spill import (SpillModel, SpillMonitor, load_acceleration_limit,
                                          natural_frequency)
from waiter_cli.sim.client import open_client
from waiter_cli.sim.cups import hold_tray, move_tray, tray_com
from waiter_cli.sim.world import build_world

HERE = Path(__file__).parent
FULL = {"kind": "cup", "x": 0.0, "y": 0.0, "radius": 0.04, "height": 0.09, "mass": 0.3, "friction": 0.6,
        "fill": 0.92}
CARRY_SPEED = 0.35  # the default profile's max_vel_x


def _scenario(load):
    scen, world = load_scenario({"extends": "serving", "name": "spill_test", "tray": {"load": load}}, HERE / "x")
    return scen, world


def _drive(load, brake: float | None, seconds: float = 5.0):
    """The tray (pinned by a stiff constraint, lifted 5 cm) driven along x: up to carry speed
    at the load's acceleration limit, then stopped at that limit or (``brake``, m/s^2) hard;
    (monitor metrics, the cups' final slide) from the real simulation."""
    scen, world = _scenario(load)
    with open_client(timestep=scen.physics.timestep) as client:
        sim = build_world(client, scen, world, np.random.default_rng(0))
        mon = SpillMonitor(sim).attach()
        cid = hold_tray(sim)
        x0, y0, z0 = tray_com(sim)  # the constraint holds the tray's centre of mass
        dt, a = sim.time_step, min(0.3, load_acceleration_limit(scen.tray.load))
        for k in range(120):
            move_tray(sim, cid, (x0, y0), z0 + 0.05 * (k + 1) / 120)
            sim.step(1)
        x = v = t = 0.0
        while t < seconds:
            if t < 2.0:
                v = min(CARRY_SPEED, v + a * dt)
            else:
                v = max(0.0, v - (brake if brake is not None else a) * dt)
            x, t = x + v * dt, t + dt
            move_tray(sim, cid, (x0 + x, y0), z0 + 0.05)
            sim.step(1)
        return mon.metrics()


def test_first_mode_frequency_and_quasi_static_angle():
    # omega^2 = g 1.841/R tanh(1.841 h/R): a coffee cup (R 37 mm, 7.6 cm deep) rings at ~3.4 Hz
    w = natural_frequency(0.037, 0.0765)
    assert w == pytest.approx(math.sqrt(9.81 * 1.841 / 0.037 * math.tanh(1.841 * 0.0765 / 0.037)))
    assert 3.0 < w / (2 * math.pi) < 3.8
    model = SpillModel([Cup(**FULL)], zeta=0.2)
    for _ in range(4000):  # a steady 1 m/s^2 along x: the surface settles at tan(theta) = a/g
        model.step(np.array([[1.0, 0.0, 9.81]]), 1 / 240)
    assert math.tan(math.radians(model.angle_deg()[0])) == pytest.approx(1.0 / 9.81, rel=1e-3)


def test_acceleration_limit_keeps_the_surface_below_the_rim():
    cup = Cup(**FULL)
    a = load_acceleration_limit([cup], safety=1.0)
    r_in = cup.radius - 0.003
    assert r_in * a / 9.81 == pytest.approx(cup.height - cup.fill_height)  # at the limit the surface is at the rim
    assert load_acceleration_limit([cup, Cup(**{**FULL, "fill": 0.5, "x": 0.1})]) == load_acceleration_limit([cup])
    assert load_acceleration_limit([]) == math.inf


def test_cup_at_rest_on_a_still_tray_never_spills():
    scen, world = _scenario([FULL, {**FULL, "x": -0.1, "fill": 1.0}])
    with open_client(timestep=scen.physics.timestep) as client:
        sim = build_world(client, scen, world, np.random.default_rng(0))
        mon = SpillMonitor(sim).attach()
        sim.step_seconds(3.0)
        m = mon.metrics()
    assert m["spills"] == 0 and m["cups_tipped"] == 0
    assert m["cup_slide_max_mm"] < 1.0 and m["slosh_max_deg"] < 1.0


def test_hard_brake_at_carry_speed_spills_a_full_cup_and_the_carry_profile_does_not():
    gentle = _drive([FULL], brake=None)
    assert gentle["spills"] == 0 and gentle["cups_tipped"] == 0, gentle
    assert gentle["spill_margin_min_mm"] > 0
    hard = _drive([FULL], brake=6.0)  # 0.35 m/s to rest in 6 cm
    assert hard["spills"] >= 1, hard
    assert hard["slosh_max_deg"] > 3 * gentle["slosh_max_deg"]


@pytest.mark.parametrize("cup, needles", [
    ({"x": 0.15, "radius": 0.04}, ["tray", "load.0.x", "does not fit"]),
    ({"y": 0.1, "radius": 0.04}, ["load.0.y", "does not fit"]),
    ({"fill": 1.2}, ["tray.load.0.fill", "<= 1"]),
])
def test_bad_load_is_a_one_line_error(tmp_path, cup, needles):
    from typer.testing import CliRunner

    from waiter_cli.cli import app

    f = tmp_path / "s.yaml"
    f.write_text(f"name: s\nextends: serving\ntray:\n  load:\n    - {cup}\n".replace("'", ""))
    res = CliRunner().invoke(app, ["validate", str(f)])
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and "s.yaml" in lines[0], res.output
    for n in needles:
        assert n in lines[0], (n, lines[0])


def test_the_zvd_shaped_command_leaves_the_drink_still_where_the_raw_one_rings_it():
    from waiter_cli.integration.shaper import zvd

    cup = Cup(**FULL)
    model = SpillModel([cup])
    w, z = float(model.omega[0]), float(model.zeta[0])
    imp = zvd(w, z)
    assert sum(a for _, a in imp) == pytest.approx(1.0)
    dt = 1 / 240
    t = np.arange(0, 4.0, dt)
    raw = np.clip(t / 0.5, 0, 1) * CARRY_SPEED  # 0.7 m/s^2 for 0.5 s, then cruise
    shaped = sum(a * np.interp(t - d, t, raw, left=0.0) for d, a in imp)
    residual = {}
    for name, v in (("raw", raw), ("shaped", shaped)):
        m = SpillModel([cup])
        acc = np.gradient(v, dt)
        angles = []
        for a in acc:
            m.step(np.array([[a, 0.0, 9.81]]), dt)
            angles.append(m.angle_deg()[0])
        residual[name] = max(angles[int(1.5 / dt):])  # after the ramp and the shaper's delay
    assert residual["raw"] > 1.0
    assert residual["shaped"] < 0.15 * residual["raw"], residual
