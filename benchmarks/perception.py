"""Wall time of one perception trial, split into scene setup, render, cloud conversion,
transform and each pipeline stage (median over trials, in-process, one core).

    python benchmarks/perception.py [--trials 10] [--profile default] [--width 640 --height 480]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

from waiter_cli.campaigns.base import TrialContext
from waiter_cli.campaigns.registry import get_kind
from waiter_cli.campaigns.loading import load_campaign
from waiter_cli.runner.worker import quiet_fds


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--campaign", default="perception")
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--profile", default=None)
    ap.add_argument("--width", type=int, default=None)
    ap.add_argument("--height", type=int, default=None)
    args = ap.parse_args()
    resolved = load_campaign(args.campaign, profile=args.profile)
    if args.width:
        cam = resolved.scenario.sensors.camera.model_copy(update={"width": args.width, "height": args.height})
        sensors = resolved.scenario.sensors.model_copy(update={"camera": cam})
        resolved.scenario = resolved.scenario.model_copy(update={"sensors": sensors})
    kind = get_kind(resolved.campaign.kind)
    walls, stages = [], {}
    with quiet_fds():
        kind.run_trial(TrialContext(0, resolved.campaign.seed, resolved))  # warm-up (imports, model load)
        for i in range(args.trials):
            t0 = time.perf_counter()
            res = kind.run_trial(TrialContext(i, resolved.campaign.seed, resolved))
            walls.append(time.perf_counter() - t0)
            for k, v in res.metrics.items():
                if k.endswith("_s"):
                    stages.setdefault(k, []).append(v)
    cam = resolved.scenario.sensors.camera
    print(f"perception trial, profile {resolved.campaign.profile}, {cam.width}x{cam.height}, "
          f"{args.trials} trials: median wall {statistics.median(walls) * 1000:.0f} ms "
          f"(min {min(walls) * 1000:.0f}, max {max(walls) * 1000:.0f})")
    for k, v in stages.items():
        print(f"  {k[:-2]:<10} {statistics.median(v) * 1000:7.1f} ms")
    noise = cam.noise
    print(f"  camera noise {noise.model}; frames per reading {resolved.campaign.params.get('pipeline', {}).get('readings', {})}"
          f" (profile default: see perception/params.py); load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
