"""What recording a trial's motion costs (sim/recorder.py, for ``waiter replay``).

    python benchmarks/recording_overhead.py [--campaign integration] [--trials 1] [--repeat 2]

Runs the same trials in this process with the recording on and off, alternating
(``--repeat`` times each), and measures the CPU time of the process around the kind's
``run_trial`` (``time.process_time``; the first run of each trial is a warm-up, not counted).
Prints each run and:

* the median on - off difference as a share of the trial's CPU time (noisy on a busy machine);
* the CPU time of the recorder's samples inside the trial, timed from inside;
* the recorder alone: attached to the campaign's world and called as many times as the trial
  stepped (no physics), CPU-timed once around the loop, the most precise figure;
* the samples, the recording's size (compressed, as saved) and whether the rows' non-timing
  columns are the same on and off.

Target: <= 3 % of a trial's CPU time.

Kinds that seed OMPL once per process (manipulation) give rows that differ from run to run
in one process, so the row check is meaningful for perception and integration here.
"""

from __future__ import annotations

import argparse
import io
import statistics
import time

import numpy as np

from waiter_cli.campaigns.base import TrialContext
from waiter_cli.campaigns.loading import load_campaign
from waiter_cli.campaigns.registry import get_kind
from waiter_cli.runner.worker import make_row, quiet_fds
from waiter_cli.sim import recorder as rec_mod


class TimedRecorder(rec_mod.Recorder):
    """A Recorder that adds up the CPU time of its samples and its attachment (process_time:
    ~2 us a call, so only around the samples, not around every step's counter increment;
    that part is in the isolated figure)."""

    cpu = 0.0

    def _sample(self, t: float) -> None:
        t0 = time.process_time()
        super()._sample(t)
        TimedRecorder.cpu += time.process_time() - t0

    def attach(self, sim) -> None:
        t0 = time.process_time()
        super().attach(sim)
        TimedRecorder.cpu += time.process_time() - t0


def isolated(resolved, steps: int) -> tuple[float, int]:
    """CPU seconds of a recorder attached to the campaign's world and called ``steps`` times
    (as after as many physics steps, none taken here), timed once around the loop; samples."""
    from waiter_cli.sim.client import open_client
    from waiter_cli.sim.world import build_world

    scen = resolved.scenario
    with quiet_fds(), open_client(timestep=scen.physics.timestep) as client:
        sim = build_world(client, scen, resolved.world, np.random.default_rng(0), settle=False)
        rec = rec_mod.Recorder()
        t0 = time.process_time()
        rec.attach(sim)
        for _ in range(steps):
            rec.on_step()
        return time.process_time() - t0, len(rec.t)


def run(resolved, trial: int, on: bool):
    kind = get_kind(resolved.campaign.kind)
    rec = TimedRecorder()
    TimedRecorder.cpu = 0.0
    if on:
        rec_mod._ACTIVE.append(rec)
    try:
        with quiet_fds():
            t0 = time.process_time()
            result = kind.run_trial(TrialContext(trial, resolved.campaign.seed, resolved))
            cpu = time.process_time() - t0
    finally:
        if on:
            rec_mod._ACTIVE.remove(rec)
    arrays = rec.arrays()
    buf = io.BytesIO()
    if arrays:
        np.savez_compressed(buf, **arrays)
    return cpu, TimedRecorder.cpu, rec.steps, len(rec.t), buf.tell(), make_row(trial, resolved.campaign.seed, result, 0.0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--campaign", default="integration")
    ap.add_argument("--trials", type=int, default=1)
    ap.add_argument("--repeat", type=int, default=2)
    a = ap.parse_args()
    resolved = load_campaign(a.campaign, trials=a.trials)
    shares, own_shares, iso_shares, same = [], [], [], True
    for trial in range(a.trials):
        run(resolved, trial, False)  # warm-up: imports, caches
        on, off, rows = [], [], {}
        for r in range(a.repeat):
            for flag in (True, False):
                cpu, own, steps, n, size, row = run(resolved, trial, flag)
                (on if flag else off).append(cpu)
                rows.setdefault(flag, row)
                print(f"trial {trial} run {r} recording {'on ' if flag else 'off'}: {cpu:7.2f} s CPU"
                      + (f", recorder {own * 1000:.1f} ms, {steps} steps, {n} samples, {size / 1024:.0f} KiB"
                         if flag else ""))
                if flag:
                    own_shares.append(own / cpu)
                    on_steps = steps
        alone, n_alone = isolated(resolved, on_steps)
        iso_shares.append(alone / statistics.median(off))
        print(f"trial {trial}: the recorder alone over {on_steps} steps ({n_alone} samples): {alone * 1000:.1f} ms CPU "
              f"= {100 * iso_shares[-1]:.2f} % of the trial's")
        keys = [k for k in rows[True] if not k.endswith("_s")]
        same &= all(repr(rows[True][k]) == repr(rows[False][k]) for k in keys)
        shares.append((statistics.median(on) - statistics.median(off)) / statistics.median(off))
    print(f"{a.campaign}, {a.trials} trial(s) x {a.repeat}: median on - off = {100 * statistics.median(shares):+.2f} % "
          f"of the trial's CPU time; the recorder's samples in the trial {100 * max(own_shares):.2f} % (max), "
          f"alone {100 * max(iso_shares):.2f} % (max); "
          f"rows {'identical' if same else 'DIFFER'} on and off (non-timing columns)")


if __name__ == "__main__":
    main()
