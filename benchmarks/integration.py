"""Simulated seconds per wall second of integration trials (Table 9 campaign) with W workers.

Writes a copy of the campaign with ``--trials`` trials per configuration (the same seed, so
trial i of the copy is a trial of the real campaign's kind, not the campaign's trial i),
runs it through ``waiter run campaign`` into a temporary folder and prints, per trial,
``sim_time_s``, ``trial_wall_s`` (the trial's own wall time, in its worker process),
their ratio, ``trial_cpu_s`` (its process's CPU time: on a shared machine the wall time
also counts the other processes) and the carry figures, then the medians per
configuration and overall (target: sim/wall >= 20 with 2 workers) and the campaign's
simulated seconds per wall second.

    python benchmarks/integration.py [--campaign integration] [--trials 2] [--workers 2]
                                     [--profile default] [--set carry.drive_timestep=0.0041667 ...] [--out DIR]
"""

from __future__ import annotations

import argparse
import csv
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml


def _set(params: dict, item: str) -> None:
    key, _, value = item.partition("=")
    *path, last = key.split(".")
    d = params
    for k in path:
        d = d.setdefault(k, {})
    d[last] = yaml.safe_load(value)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--campaign", default="integration")
    ap.add_argument("--trials", type=int, default=2, help="trials per configuration")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--profile", default=None)
    ap.add_argument("--set", action="append", default=[], help="params override, e.g. carry.drive_timestep=0.01")
    ap.add_argument("--out", default=None, help="folder for the campaign copy and its results (default: a temp folder)")
    args = ap.parse_args()
    from waiter_cli.campaigns.loading import find_file

    src = find_file(args.campaign, "campaigns", "campaign")
    camp = yaml.safe_load(Path(src).read_text())
    params = camp.setdefault("params", {})
    confs = params.get("configurations") or [{"name": "default", "scenario": camp["scenario"]}]
    for c in confs:
        c["trials"] = args.trials
    params["configurations"] = confs
    for item in args.set:
        _set(params, item)
    camp["trials"] = args.trials * len(confs)
    camp["keep_artifacts"] = 0
    camp.pop("expect", None)
    tmp = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="bench_integration_"))
    tmp.mkdir(parents=True, exist_ok=True)
    f = tmp / f"{camp['name']}.yaml"
    f.write_text(yaml.safe_dump(camp, sort_keys=False))
    cmd = [sys.executable, "-m", "waiter_cli", "run", "campaign", str(f), "--out", str(tmp / "out"),
           "--workers", str(args.workers)] + (["--profile", args.profile] if args.profile else [])
    print(" ".join(cmd), flush=True)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=False, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    rows = list(csv.DictReader(next((tmp / "out").rglob("trials.csv")).open()))
    ratios: dict[str, list[float]] = {}
    per_cpu: dict[str, list[float]] = {}
    print(f"{'trial':>5} {'configuration':<14} {'status':<6} {'sim_s':>7} {'wall_s':>7} {'sim/wall':>8} {'cpu_s':>6} "
          f"{'sim/cpu':>7} {'tilt_deg':>8} {'slip_mm':>7} {'place_mm':>8}  failure")
    for r in sorted(rows, key=lambda r: int(r["trial"])):
        sim, tw = float(r.get("sim_time_s") or "nan"), float(r.get("trial_wall_s") or "nan")
        cpu = float(r.get("trial_cpu_s") or "nan")
        if tw > 0:
            ratios.setdefault(r["configuration"], []).append(sim / tw)
        if cpu > 0:
            per_cpu.setdefault(r["configuration"], []).append(sim / cpu)
        print(f"{r['trial']:>5} {r['configuration']:<14} {r['status']:<6} {sim:7.1f} {tw:7.1f} {sim / tw:8.2f} "
              f"{cpu:6.1f} {sim / cpu:7.2f} {r.get('carry_max_tilt_deg', ''):>8} {r.get('tray_slip_mm', ''):>7} "
              f"{r.get('place_error_mm', ''):>8}  {r.get('failure_stage', '')} {r.get('failure_reason', '')}")
    for conf, v in ratios.items():
        c = per_cpu.get(conf, [])
        print(f"{conf}: {len(v)} trials, median sim/wall {statistics.median(v):.2f}"
              + (f", median sim/cpu {statistics.median(c):.2f}" if c else ""))
    allv = [x for v in ratios.values() for x in v]
    allc = [x for v in per_cpu.values() for x in v]
    if allc:
        print(f"all: median sim/cpu {statistics.median(allc):.2f} (simulated s per CPU s of the trial's process: "
              f"what sim/wall would be on an otherwise idle core)")
    if allv:
        total = sum(float(r.get("sim_time_s") or 0) for r in rows)
        print(f"all: median sim/wall {statistics.median(allv):.2f} (target >= 20 with 2 workers); "
              f"campaign: {total:.0f} simulated s in {wall:.0f} wall s with {args.workers} workers "
              f"({total / wall:.2f} simulated s per wall s)")


if __name__ == "__main__":
    main()
