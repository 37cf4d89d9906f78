"""Issue 29's "busy cafe": guests walk in an integration trial; the carried tray is part of what
they keep away from and what counts as touching them, and of the robot's shape in the local
planner's people terms."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from waiter_cli.config.resolve import load_scenario
from waiter_cli.navigation.costmap import PHOEBE_FOOTPRINT
from waiter_cli.navigation.dwa import DWAPlanner
from waiter_cli.sim.client import open_client
from waiter_cli.sim.guests import GuestCrowd
from waiter_cli.sim.world import build_world

from test_integration import LOOK_AWAY, _yaml

HERE = Path(__file__).parent
TRAY_BOX = np.array([[0.2, 0.125], [-0.2, 0.125], [-0.2, -0.125], [0.2, -0.125]])


def _tray_world(client, guest_xy):
    """integration_short (the tray 0.5 m ahead on the tray table) with one guest standing at ``guest_xy``."""
    from waiter_cli.config.scenario import Guests

    scen, world = load_scenario("integration_short", HERE / "x")
    scen = scen.model_copy(update={"guests": Guests.model_validate(
        {"people": [{"start": {"x": guest_xy[0], "y": guest_xy[1]}, "route": [{"x": guest_xy[0], "y": guest_xy[1]}]}]})})
    sim = build_world(client, scen, world, np.random.default_rng(0))
    return sim, GuestCrowd(sim, scen.guests, np.random.default_rng(0), PHOEBE_FOOTPRINT)


def test_guests_keep_away_from_and_touch_the_carried_tray_too():
    with open_client(timestep=1 / 120) as client:
        sim, crowd = _tray_world(client, (2.0, 6.45))  # beyond the tray (at 2.0, 5.95, its long axis along x)
        pose = sim.robot.base_pose()  # (2.0, 5.45), facing +y
        free = float(crowd.clearances(pose)[0])
        crowd.held = lambda: [(sim.tray_id, TRAY_BOX)]
        held = float(crowd.clearances(pose)[0])
        assert free > 0.4 and abs(held - (6.45 - 5.95 - 0.125 - 0.25)) < 0.02, (free, held)  # the tray's far side
    for carrying in (False, True):
        with open_client(timestep=1 / 120) as client:
            sim, crowd = _tray_world(client, (2.0, 6.05))  # standing in the tray (it lies on its table)
            if carrying:
                crowd.held = lambda: [(sim.tray_id, TRAY_BOX)]
            sim.step_seconds(0.3)
            assert crowd.contacts == int(carrying), (carrying, crowd.contacts)


def test_the_local_planner_keeps_people_away_from_the_carried_tray():
    dwa = DWAPlanner()
    person = np.array([[1.3, 0.0, 0.0, 0.0, 0.25]])  # standing 1.3 m ahead of the base centre
    pose = np.zeros(3)
    traj = np.array([[[0.2, 0.0, 0.0], [0.4, 0.0, 0.0]]], np.float32)  # one rollout 0.4 m ahead
    times = np.array([0.2, 0.4])
    cost_free, illegal_free = dwa.people_terms(pose, traj, times, person)
    dwa.carrying(np.array([[0.47, -0.1, 0.16], [0.47, 0.1, 0.16]]))  # a tray 0.47 m ahead
    cost_held, illegal_held = dwa.people_terms(pose, traj, times, person)
    assert not illegal_free[0] and illegal_held[0]  # the tray would come within the hard margin
    assert cost_held[0] > cost_free[0]
    assert dwa.people_speed_cap(pose, person) < DWAPlanner().people_speed_cap(pose, person)


def test_a_trial_in_the_busy_cafe_has_the_guest_metrics_and_is_reproducible(tmp_path):
    from waiter_cli.campaigns.base import TrialContext
    from waiter_cli.campaigns.loading import load_campaign
    from waiter_cli.campaigns.registry import get_kind

    f = _yaml(tmp_path, "busy", "integration_short", extra=LOOK_AWAY)  # fails at DetectHandles: quick
    text = f.read_text().replace("scenario: integration_short, trials",
                                 "scenario: {name: short_guests, extends: integration_short, guests: {count: 2}}, trials")
    f.write_text(text)
    r = load_campaign(str(f))
    rows = [get_kind("integration").run_trial(TrialContext(0, r.campaign.seed, r)) for _ in range(2)]
    a, b = ({k: v for k, v in out.metrics.items() if not k.endswith("_s") and v == v} for out in rows)  # not NaN
    assert a == b
    assert rows[0].failure_stage == "DetectHandles"
    assert a["guests"] == 2 and a["guest_contacts"] == 0 and a["min_guest_distance_m"] > 0
    assert rows[0].metrics["intrusion_s"] >= 0 and "stops" in a
    arts = rows[0].artifacts  # the tracks for the report's plot (map frame)
    assert arts["guest_tracks"].shape[1:] == (2, 2) and len(arts["robot_track"]) == len(arts["guest_tracks"])
    np.savez(tmp_path / "trial_0000.npz", **arts)
    from waiter_cli.campaigns.navigation.guests_report import guest_tracks_plot

    png = guest_tracks_plot([{**a, "trial": 0, "status": rows[0].status}], tmp_path, {}, tmp_path)
    assert png is not None and png.stat().st_size > 1000
