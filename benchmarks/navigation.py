"""Simulated seconds per wall second of navigation trials (Table 7 campaign), and where
the wall time goes: physics, LiDAR, camera, localisation, costmaps, planning (global
planner + DWA). In-process, one core.

    python benchmarks/navigation.py [--campaign navigation] [--trials 3] [--profile safe]
"""

from __future__ import annotations

import argparse
import time

from waiter_cli.campaigns.base import TrialContext
from waiter_cli.campaigns.registry import get_kind
from waiter_cli.campaigns.loading import load_campaign
from waiter_cli.runner.worker import quiet_fds

PARTS = ("physics_s", "lidar_s", "camera_s", "localisation_s", "costmap_s", "planning_s", "dwa_s")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--campaign", default="navigation")
    ap.add_argument("--trials", type=int, default=3)
    ap.add_argument("--profile", default=None)
    args = ap.parse_args()
    resolved = load_campaign(args.campaign, profile=args.profile)
    kind = get_kind(resolved.campaign.kind)
    # per-process costs paid once by a campaign worker, not per trial: imports (scipy,
    # pinocchio, pybullet) and the map; they were counted in trial 0 before
    t0 = time.perf_counter()
    import waiter_cli.kinematics.phoebe  # noqa: F401
    import waiter_cli.navigation.navigator  # noqa: F401
    from waiter_cli.campaigns.navigation.maps import load_nav_map
    from waiter_cli.sim.client import open_client

    load_nav_map(resolved.params.map, resolved.world)
    with quiet_fds(), open_client():
        pass
    print(f"warm-up (imports, map; once per process, not timed below): {time.perf_counter() - t0:.2f} s")
    cpu_s = 0.0
    tot = {k: 0.0 for k in PARTS}
    sim_s = wall_s = 0.0
    for i in range(args.trials):
        t0, c0 = time.perf_counter(), time.process_time()
        with quiet_fds():
            res = kind.run_trial(TrialContext(i, resolved.campaign.seed, resolved))
        w = time.perf_counter() - t0
        cpu_s += time.process_time() - c0
        m = res.metrics
        sim_s += m["nav_time_s"]
        wall_s += w
        for k in PARTS:
            tot[k] += m.get(k, 0.0)
        print(f"trial {i}: {res.status}, {m['nav_time_s']:.1f} s simulated in {w:.2f} s wall "
              f"({m['nav_time_s'] / w:.1f}x)")
    other = wall_s - sum(tot.values())
    print(f"\n{sim_s:.1f} s simulated in {wall_s:.2f} s wall: {sim_s / wall_s:.1f} simulated s per wall s "
          f"({sim_s / cpu_s:.1f} per CPU s; wall > CPU means the machine is loaded)")
    print("wall time per simulated second:")
    for k in PARTS:
        print(f"  {k[:-2]:<13} {1000 * tot[k] / sim_s:7.1f} ms  ({100 * tot[k] / wall_s:4.1f} %)")
    print(f"  {'other':<13} {1000 * other / sim_s:7.1f} ms  ({100 * other / wall_s:4.1f} %)  "
          f"(world building, navigator set-up, control loop)")


if __name__ == "__main__":
    main()
