"""What recording a trial's motion costs (sim/recorder.py, for ``waiter replay``).

    python benchmarks/recording_overhead.py [--campaign integration] [--trials 1] [--repeat 2]

Runs the same trials in this process with the recording on and off, alternating
(``--repeat`` times each), and measures the CPU time of the process around the kind's
``run_trial`` (``time.process_time``). Prints each run, the median on/off difference as a
share of the trial's CPU time, and the recorder's own CPU time (its callbacks timed from
inside, a figure that the run-to-run noise of a whole trial does not blur), the samples,
the recording's size (compressed, as saved) and whether the non-timing columns of the rows
are the same on and off (the first run of each trial is a warm-up and not counted). Target:
<= 3 % of a trial's CPU time.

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
    """A Recorder that adds up the CPU time of its own callbacks."""

    cpu = 0.0

    def on_step(self) -> None:
        t0 = time.process_time()
        super().on_step()
        TimedRecorder.cpu += time.process_time() - t0

    def attach(self, sim) -> None:
        t0 = time.process_time()
        super().attach(sim)
        TimedRecorder.cpu += time.process_time() - t0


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
    return cpu, TimedRecorder.cpu, len(rec.t), buf.tell(), make_row(trial, resolved.campaign.seed, result, 0.0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--campaign", default="integration")
    ap.add_argument("--trials", type=int, default=1)
    ap.add_argument("--repeat", type=int, default=2)
    a = ap.parse_args()
    resolved = load_campaign(a.campaign, trials=a.trials)
    shares, own_shares, same = [], [], True
    for trial in range(a.trials):
        run(resolved, trial, False)  # warm-up: imports, caches
        on, off, rows = [], [], {}
        for r in range(a.repeat):
            for flag in (True, False):
                cpu, own, n, size, row = run(resolved, trial, flag)
                (on if flag else off).append(cpu)
                rows.setdefault(flag, row)
                print(f"trial {trial} run {r} recording {'on ' if flag else 'off'}: {cpu:7.2f} s CPU"
                      + (f", recorder {own * 1000:.1f} ms, {n} samples, {size / 1024:.0f} KiB" if flag else ""))
                if flag:
                    own_shares.append(own / cpu)
        keys = [k for k in rows[True] if not k.endswith("_s")]
        same &= all(repr(rows[True][k]) == repr(rows[False][k]) for k in keys)
        shares.append((statistics.median(on) - statistics.median(off)) / statistics.median(off))
    print(f"{a.campaign}, {a.trials} trial(s) x {a.repeat}: median on - off = {100 * statistics.median(shares):+.2f} % "
          f"of the trial's CPU time; the recorder's own callbacks {100 * max(own_shares):.2f} % (max); "
          f"rows {'identical' if same else 'DIFFER'} on and off (non-timing columns)")


if __name__ == "__main__":
    main()
