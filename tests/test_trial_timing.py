"""Every kind's rows carry the timing columns ``sim_time_s`` (simulated seconds) and
``trial_cpu_s`` (the trial process's CPU seconds), which row comparisons leave out (``_s``)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from helpers import run, selftest_yaml

HERE = Path(__file__).parent


def test_a_robot_free_trial_has_no_simulated_time_and_its_cpu(tmp_path):
    f = tmp_path / "st.yaml"
    f.write_text(selftest_yaml(2))
    res = run(f, "--out", tmp_path / "out", "--workers", "1")
    assert res.exit_code == 0, res.output
    rows = list(csv.DictReader((tmp_path / "out" / "st" / "trials.csv").open()))
    assert [float(r["sim_time_s"]) for r in rows] == [0.0, 0.0]
    assert all(float(r["trial_cpu_s"]) >= 0.0 for r in rows)


def test_every_simworld_step_adds_its_time_step_to_the_process_tally():
    from waiter_cli.config.resolve import load_scenario
    from waiter_cli.sim.client import open_client
    from waiter_cli.sim.settings import PhysicsSettings
    from waiter_cli.sim.world import SIMULATED, build_world

    scen, world = load_scenario("cafe", HERE / "x")
    with open_client(timestep=scen.physics.timestep) as client:
        sim = build_world(client, scen, world, np.random.default_rng(0), settle=False)
        SIMULATED[0] = 0.0
        sim.step(24)
        with PhysicsSettings(client) as ps:
            ps.set_time_step(1 / 30)
            sim.step(3)
        assert abs(SIMULATED[0] - (24 * scen.physics.timestep + 0.1)) < 1e-12
