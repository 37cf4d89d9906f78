"""Guests who walk (issue 29): people in PyBullet moved by the social force model, seen by the
LiDAR, tracked from it (not read from the simulator), kept out of the costmaps, predicted by
DWA; a campaign trial among guests is scored from ground truth and reproducible."""

from __future__ import annotations

import math

import numpy as np

from waiter_cli.navigation.costmap import PHOEBE_FOOTPRINT, Costmap
from waiter_cli.navigation.dwa import DWAParams, DWAPlanner
from waiter_cli.navigation.navigator import Navigator, NavParams
from waiter_cli.navigation.navparams import PeopleParams
from waiter_cli.navigation.people import PeopleTracker
from waiter_cli.sim.client import open_client
from waiter_cli.sim.guests import GuestCrowd
from waiter_cli.sim.world import build_world

from helpers import cli
from test_nav_sim import ROOM, room_map, scenario

ROBOT = (0.7, 1.75, 0.0)  # in ROOM, facing +x
CROSSING = {"people": [{"start": {"x": 2.4, "y": 0.4}, "route": [{"x": 2.4, "y": 3.1}, {"x": 2.4, "y": 0.4}],
                        "speed": 1.0}]}
UNMAPPED_BOX = {"name": "box", "shape": "box", "size": [0.4, 0.4, 0.9], "pose": {"x": 3.2, "y": 1.0, "z": 0.45}}


def _world(client, guests, extra=(), rng=0):
    scen = scenario(ROBOT, extra).model_copy(update={"guests": guests})
    sim = build_world(client, scen, ROOM, None)
    crowd = GuestCrowd(sim, scen.guests, np.random.default_rng(rng), PHOEBE_FOOTPRINT, avoid=[ROBOT])
    return sim, crowd


def _guests(block):
    from waiter_cli.config.scenario import Guests

    return Guests.model_validate(block)


def test_a_bad_guests_block_is_one_error_line_naming_the_file_and_field(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("name: s\nworld: cafe\ntray: null\nguests:\n  count: 2\n  speed: [1.5, 0.5]\n")
    res = cli("validate", f)
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert res.exit_code == 2 and len(lines) == 1, res.output
    assert "s.yaml" in lines[0] and "guests" in lines[0] and "speed" in lines[0], lines[0]


def test_a_guest_walks_its_route_is_seen_by_the_lidar_and_random_guests_are_seeded():
    with open_client(timestep=1 / 120) as client:
        sim, crowd = _world(client, _guests(CROSSING))
        sim.step_seconds(1.5)
        x, y = crowd.pos[0]
        assert abs(x - 2.4) < 0.15 and 1.2 < y < 2.4, (x, y)  # 1-1.3 m/s along the route (pushed off the wall)
        scan = sim.make_lidar().scan(sim.lidar_pose(), np.random.default_rng(0))
        lx, ly = sim.lidar_pose()[:2, 3]
        bearing = math.atan2(y - ly, x - lx)
        beam = int(np.argmin(np.abs(sim.make_lidar().angles - bearing)))
        assert abs(scan[beam] - (math.hypot(x - lx, y - ly) - 0.25)) < 0.05  # the cylinder's near side
    tracks = []
    for seed in (3, 3, 4):
        with open_client(timestep=1 / 120) as client:
            sim, crowd = _world(client, _guests({"count": 2, "clearance": 0.8}), rng=seed)
            sim.step_seconds(2.0)
            tracks.append(np.array(crowd.tracks))
    assert np.array_equal(tracks[0], tracks[1]) and not np.array_equal(tracks[0], tracks[2])
    assert np.hypot(*(tracks[0][-1] - tracks[0][0]).T).min() > 0.8  # both walked


def _sense_loop(client_guests, seconds, tracking, extra=()):
    """A standing robot's navigator sensing for ``seconds`` while the guest crosses in front."""
    with open_client(timestep=1 / 120) as client:
        sim, crowd = _world(client, _guests(client_guests), extra)
        rngs = {k: np.random.default_rng(i) for i, k in enumerate(("lidar", "camera", "odometry", "pf"))}
        nav = Navigator(sim, room_map(), NavParams(people=PeopleParams(tracking=tracking)), rngs, ROBOT)
        with nav.driving():
            for cycle in range(int(seconds * nav.p.controller_hz)):
                nav._actuate(0.0, 0.0, 1.0 / nav.p.controller_hz)
                est = nav._sense(cycle, None)
                nav._update_costmaps(cycle, est)
        return nav, np.array(crowd.tracks).reshape(-1, 2), crowd


def test_the_tracker_follows_a_walking_guest_from_the_lidar_and_an_unmapped_box_stays_static():
    nav, track, crowd = _sense_loop(CROSSING, 2.0, "on", extra=[UNMAPPED_BOX])
    people = nav.tracker.people(nav.t)
    assert len(people) == 1, people
    assert np.hypot(*(people[0, :2] - crowd.pos[0])) < 0.25
    assert np.hypot(*(people[0, 2:4] - crowd.vel[0])) < 0.3, (people[0, 2:4], crowd.vel[0])
    box = [t for t in nav.tracker.tracks if np.hypot(t.x[0] - 3.2, t.x[1] - 1.0) < 0.5]
    assert box and not any(t.dynamic for t in box)  # tracked, but marked as an obstacle as before


def test_people_are_kept_out_of_the_costmaps_and_marked_when_tracking_is_off():
    marked = {}
    for mode in ("on", "off"):
        nav, track, _ = _sense_loop(CROSSING, 2.5, mode)
        cells = np.argwhere(nav.obstacles())
        xy = nav.static.origin + (cells[:, ::-1] + 0.5) * nav.static.resolution
        d = np.hypot(*(xy[:, None, :] - track[None, 10:]).transpose(2, 0, 1)).min(axis=1)
        marked[mode] = int((d < 0.3).sum())  # obstacle cells on the guest's true path
    assert marked["off"] > 20 and marked["on"] <= 2, marked


def test_dwa_predicts_a_crossing_person_and_ignores_one_walking_away():
    cm = Costmap.empty((120, 120), 0.05, (-1.0, -3.0), inscribed_radius=0.3, inflation_radius=0.5)
    dwa = DWAPlanner(DWAParams(max_vel_x=0.35, max_rot=1.0, acc_x=1.5, acc_theta=3.0, vx_samples=10,
                               vth_samples=20))
    path = np.stack([np.linspace(0, 4, 81), np.zeros(81)], -1)
    free = dwa.compute((0, 0, 0), (0.35, 0.0), path, cm)
    crossing = np.array([[1.0, -0.9, 0.0, 1.0, 0.25]])  # reaches the path ~0.6 m ahead in ~1 s
    away = np.array([[-1.2, 0.0, -1.0, 0.0, 0.25]])  # behind, walking away
    yielded = dwa.compute((0, 0, 0), (0.35, 0.0), path, cm, people=crossing)
    assert free.ok and free.v > 0.3
    assert yielded.blocked or yielded.v < free.v - 0.1 or abs(yielded.w) > 0.2, yielded
    same = dwa.compute((0, 0, 0), (0.35, 0.0), path, cm, people=away)
    assert (same.v, same.w) == (free.v, free.w)


def test_a_trial_among_guests_is_scored_from_ground_truth_and_reproducible():
    from waiter_cli.campaigns.base import TrialContext
    from waiter_cli.campaigns.loading import load_campaign
    from waiter_cli.campaigns.registry import get_kind

    resolved = load_campaign("navigation_guests")
    kind = get_kind("navigation_guests")
    rows = [kind.run_trial(TrialContext(25, resolved.campaign.seed, resolved)) for _ in range(2)]  # 4 guests
    a, b = ({k: v for k, v in r.metrics.items() if not k.endswith("_s")} for r in rows)
    assert a == b
    assert rows[0].status == "pass" and a["outcome"] == "pass", (rows[0].failure_reason, a)
    assert a["guests"] == 4 and a["guest_contacts"] == 0 and a["min_guest_distance_m"] > 0
    assert a["people_tracked"] >= 1  # the guests were tracked from the LiDAR
    assert rows[0].artifacts["guest_tracks"].shape[1:] == (4, 2)


def test_a_guest_whose_route_runs_through_the_standing_robot_walks_round_it_with_room():
    """The robot's body repels a guest as furniture does (HM95's border potential, beside the
    person-robot term): a guest walking at the robot's side goes round its front well clear of
    it, not brushing along it at the no-closer barrier (``YIELD_M``, 0.15 m) as before."""
    through = {"people": [{"start": {"x": 0.7, "y": 0.4}, "route": [{"x": 0.7, "y": 3.1}], "speed": 1.0}]}
    with open_client(timestep=1 / 120) as client:
        sim, crowd = _world(client, _guests(through))
        sim.step_seconds(6.0)
        assert crowd.contacts == 0 and crowd.pos[0][1] > 2.3, crowd.pos[0]  # got past the robot (at y 1.75)
        assert crowd.min_clearance > 0.25, crowd.min_clearance


def test_a_guests_block_of_no_guests_runs_and_scores_nothing():
    with open_client(timestep=1 / 120) as client:
        sim, crowd = _world(client, _guests({"count": 0}))
        sim.step_seconds(0.5)
        assert crowd.n == 0 and crowd.track_array().shape == (1, 0, 2) and crowd.contacts == 0
