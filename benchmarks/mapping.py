"""Mapping benchmark: `waiter map` (frontier exploration) on each world from each start, wall
time and scores (F1 after registration, coverage of reachable free space, registration error).

    python benchmarks/mapping.py [--seed S] [WORLD:SCENARIO ...]

Default: cafe:cafe flat:flat flat:flat_corner office:office office:office_room. Prints one
line per run and writes nothing (use `waiter map` for the files). F1 is the strict one (every
truth surface next to the connected free space), F1occ the same recall with the precision
against every truly occupied cell (a map cell inside a wall is not wrong), F1vis the visible
one; narrow: how often the
narrow-passage follower took over from DWA (a passage ahead, or DWA stalled)."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

RUNS = ["cafe:cafe", "flat:flat", "flat:flat_corner", "office:office", "office:office_room"]


def main() -> None:
    from waiter_cli.config.resolve import load_scenario, load_world
    from waiter_cli.navigation.mapping import build_map
    from waiter_cli.runner.worker import quiet_fds

    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="*", default=RUNS)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    print(f"{'world:scenario':22s} {'wall_s':>7s} {'sim_s':>6s} {'F1':>6s} {'F1occ':>6s} {'F1vis':>6s} {'F1all':>6s} {'cover':>6s} "
          f"{'reg_mm':>7s} {'reg_deg':>8s} {'traj_rms_mm':>11s} {'coll':>4s} {'narrow':>6s} stop")
    for run in a.runs:
        world, scen = run.split(":")
        s, _ = load_scenario(scen, Path.cwd() / "x")
        t0 = time.perf_counter()
        with quiet_fds():
            res = build_map(load_world(world), s, seed=a.seed)
        wall = time.perf_counter() - t0
        f, d = res.scores["f1"]["best"], res.scores["registration"]["difference"]
        narrow = sum(what.startswith(("narrow passage", "DWA stalled")) for _, what in res.explored.events)
        print(f"{run:22s} {wall:7.1f} {res.explored.sim_s:6.0f} {f['f1']:6.3f} {f['f1_occupied_precision']:6.3f} {f['f1_visible']:6.3f} "
              f"{f['f1_all_cells']:6.3f} {res.coverage:6.3f} {d['translation_mm']:7.1f} {d['yaw_deg']:8.3f} "
              f"{res.scores['trajectory_error']['from_start']['rms_mm']:11.1f} {res.explored.collisions:4d} "
              f"{narrow:6d} {res.explored.stop_reason}", flush=True)


if __name__ == "__main__":
    main()
