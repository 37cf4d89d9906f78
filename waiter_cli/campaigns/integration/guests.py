"""Guests in an integration trial (issue 29's "busy cafe"): the scenario's ``guests:`` walk
while the robot perceives, picks, carries and places (``sim/guests.py``); the navigator tracks
them from the LiDAR on every drive (``nav.people.tracking: auto`` sees the scenario's guests).

While the tray is carried the guests keep away from the robot and the tray (their repulsion
is from the hull of the footprint and the tray's outline, as the true tray stands), and a
guest touching the tray is a guest contact. Scoring (ground truth, as ``navigation_guests``):
``guests``, ``guest_contacts``, ``min_guest_distance_m``, ``approach_min_m``, ``intrusion_s``,
``stops`` over the whole trial, ``waits`` and ``people_tracked`` summed over its drives.
"""

from __future__ import annotations

import numpy as np


def add_guests(trial):
    """The scenario's guests in ``trial.sim``; random ones away from the robot's start, the
    tray and the place table. Returns the :class:`~waiter_cli.sim.guests.GuestCrowd`."""
    from waiter_cli.navigation.costmap import PHOEBE_FOOTPRINT
    from waiter_cli.sim.guests import GuestCrowd

    sim = trial.sim
    scen = sim.scenario
    avoid = [sim.robot_start[:2], (scen.tray.pose.x, scen.tray.pose.y)]
    avoid += [(o.pose.x, o.pose.y) for o in sim.world.objects if getattr(o, "name", None) == trial.p.place.table]
    crowd = GuestCrowd(sim, scen.guests, trial.ctx.rng("guests"), PHOEBE_FOOTPRINT, avoid=avoid)
    h = sim.tray_model.handles
    hx, hy = max(abs(h.plus_x[0]), abs(h.minus_x[0])), trial.p.carry.tray_half_width_m
    box = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])  # the tray's outline in its frame
    crowd.held = lambda: [(sim.tray_id, box)] if trial.carry is not None else []
    return crowd


def guest_metrics(crowd, trial) -> dict:
    from types import SimpleNamespace

    from waiter_cli.campaigns.navigation.crowd import guest_metrics as nav_metrics

    drives = SimpleNamespace(waits=trial.metrics.get("waits", 0),  # summed over the drives by drive_leaves._navigate
                             people_tracks=trial.metrics.get("people_tracked", 0))
    return nav_metrics(crowd, drives, None)


def guest_artifacts(crowd, trial) -> dict:
    """The guests' and the robot's true tracks in the map frame, for the report's plot."""
    from waiter_cli.campaigns.navigation.crowd import guest_tracks
    from waiter_cli.navigation.mapframe import MapFrame

    return guest_tracks(crowd, trial.map_frame or MapFrame())
