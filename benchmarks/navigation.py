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
from waiter_cli.config.resolve import load_campaign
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
    tot = {k: 0.0 for k in PARTS}
    sim_s = wall_s = 0.0
    for i in range(args.trials):
        t0 = time.perf_counter()
        with quiet_fds():
            res = kind.run_trial(TrialContext(i, resolved.campaign.seed, resolved))
        w = time.perf_counter() - t0
        m = res.metrics
        sim_s += m["nav_time_s"]
        wall_s += w
        for k in PARTS:
            tot[k] += m.get(k, 0.0)
        print(f"trial {i}: {res.status}, {m['nav_time_s']:.1f} s simulated in {w:.2f} s wall "
              f"({m['nav_time_s'] / w:.1f}x)")
    other = wall_s - sum(tot.values())
    print(f"\n{sim_s:.1f} s simulated in {wall_s:.2f} s wall: {sim_s / wall_s:.1f} simulated s per wall s")
    print("wall time per simulated second:")
    for k in PARTS:
        print(f"  {k[:-2]:<13} {1000 * tot[k] / sim_s:7.1f} ms  ({100 * tot[k] / wall_s:4.1f} %)")
    print(f"  {'other':<13} {1000 * other / sim_s:7.1f} ms  ({100 * other / wall_s:4.1f} %)  "
          f"(world building, map loading, control loop)")


if __name__ == "__main__":
    main()
