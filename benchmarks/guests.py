"""CPU cost of guests (issue 29): the Table 7 drive with 0 and with 8 guests, same trials
(same seeds: the same start jitter and sensor noise), CPU time of each trial in this process.

    python benchmarks/guests.py [TRIALS] [GUESTS]

Prints per trial the CPU seconds without and with guests and the ratio of the sums (the
target: <= 1.5). Run it on an otherwise idle machine; CPU time (not wall time) is what is
compared, so other load matters less.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import yaml

CAMPAIGN = {"kind": "navigation_guests", "scenario": "nav_cafe", "seed": 2026, "profile": "safe",
            "keep_artifacts": 0}
GOAL = {"x": -0.13, "y": 0.0, "yaw": 0.0}


def resolved_for(guests: int, trials: int, tmp: Path):
    from waiter_cli.campaigns.loading import load_campaign

    scen = {"name": f"nav_cafe_g{guests}", "extends": "nav_cafe"}
    if guests:
        scen["guests"] = {"count": guests}
    data = {**CAMPAIGN, "name": f"bench_guests_{guests}", "trials": trials,
            "params": {"configurations": [{"name": "Table 7 goal", "scenario": scen, "goal": GOAL,
                                           "trials": trials}]}}
    f = tmp / f"g{guests}.yaml"
    f.write_text(yaml.safe_dump(data))
    return load_campaign(str(f))


def main(argv: list[str]) -> int:
    from waiter_cli.campaigns.base import TrialContext
    from waiter_cli.campaigns.registry import get_kind

    trials = int(argv[0]) if argv else 5
    guests = int(argv[1]) if len(argv) > 1 else 8
    kind = get_kind("navigation_guests")
    with tempfile.TemporaryDirectory() as d:
        res = {g: resolved_for(g, trials, Path(d)) for g in (0, guests)}
        kind.run_trial(TrialContext(0, 2026, res[0]))  # warm-up: imports, map, kinematics
        cpu = {0: [], guests: []}
        for i in range(trials):
            for g in (0, guests):
                t0 = time.process_time()
                r = kind.run_trial(TrialContext(i, 2026, res[g]))
                cpu[g].append(time.process_time() - t0)
                parts = " ".join(f"{k[:-2]} {r.metrics.get(k, 0):.2f}" for k in ("physics_s", "lidar_s", "dwa_s",
                                                                                   "costmap_s", "people_s"))
                print(f"trial {i} guests {g}: {r.status:4s} cpu {cpu[g][-1]:.2f} s  sim "
                      f"{r.metrics.get('nav_time_s')} s  ({parts}; wall s)")
    ratio = sum(cpu[guests]) / sum(cpu[0])
    print(f"CPU per trial: {sum(cpu[0]) / trials:.2f} s empty, {sum(cpu[guests]) / trials:.2f} s with {guests} "
          f"guests: ratio {ratio:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
