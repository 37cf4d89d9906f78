"""Guests in a navigation trial (issue 29): put the scenario's guests in the world and score
the drive among them from ground truth (see :mod:`.guests` for the metrics' definitions)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from waiter_cli.navigation.localisation import wrap


def add_guests(sim, setup, rng, goal_world):
    """The scenario's guests in ``sim``, random ones away from the robot's start and the goal."""
    from waiter_cli.navigation.costmap import PHOEBE_FOOTPRINT
    from waiter_cli.sim.guests import GuestCrowd

    return GuestCrowd(sim, setup, rng, PHOEBE_FOOTPRINT, avoid=[sim.robot_start[:2], goal_world[:2]])


def count_stops(times: np.ndarray, poses: np.ndarray, min_s: float = 0.5, near_end_m: float = 0.3) -> int:
    """Stops of the true robot (see the module docstring) in a track of ``times`` and poses."""
    if len(times) < 3:
        return 0
    dt = np.maximum(np.diff(times), 1e-9)
    v = np.hypot(*np.diff(poses[:, :2], axis=0).T) / dt
    w = np.abs(wrap(np.diff(poses[:, 2]))) / dt
    far = np.hypot(*(poses[1:, :2] - poses[-1, :2]).T) > near_end_m
    rest = (v < 0.02) & (w < 0.05)
    moved, stops, run = False, 0, 0.0
    for i in range(len(v)):
        if v[i] > 0.05:
            moved = True
        if rest[i] and moved and far[i]:
            run += dt[i]
            if run >= min_s and run - dt[i] < min_s:
                stops += 1
        else:
            run = 0.0
    return stops


def guest_metrics(crowd, res, goal_world) -> dict[str, Any]:
    times = np.asarray(crowd.times)
    poses = np.asarray(crowd.robot_track, dtype=float)
    return {"guests": crowd.n, "guest_contacts": int(crowd.contacts),
            "guest_contacted": ",".join(crowd.contact_with),
            "min_guest_distance_m": round(float(crowd.min_clearance), 3) if math.isfinite(crowd.min_clearance) else "",
            "approach_min_m": round(float(crowd.min_approach), 3) if math.isfinite(crowd.min_approach) else "",
            "intrusion_s": round(crowd.intrusion_s, 2), "stops": count_stops(times, poses),
            "waits": int(getattr(res, "waits", 0)), "people_tracked": int(getattr(res, "people_tracks", 0))}


def guest_tracks(crowd, frame) -> dict[str, np.ndarray]:
    """The guests' and the robot's true tracks in the map frame (every 0.2 s), for the plots."""
    g = crowd.track_array(every=2)
    T, n = g.shape[:2]
    gm = frame.points_to_map(g.reshape(-1, 2)).reshape(T, n, 2) if n else g
    robot = frame.poses_to_map(np.asarray(crowd.robot_track[::2], dtype=float))
    return {"guest_tracks": gm.astype(np.float32), "robot_track": robot.astype(np.float32)}
