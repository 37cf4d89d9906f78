"""``selftest``: a robot-free kind that checks the runner itself (seeds, crashes, resume).

Each trial draws numbers from its seeded streams; parameters make chosen trials raise,
kill their worker, or sleep, and ``log_file`` records every execution (for resume tests):
one line ``<parent pid> <trial> <pid> <campaign name>`` per trial run.
"""

from __future__ import annotations

import os
import signal
import time

from pydantic import Field

from waiter_cli.config.base import Strict

from waiter_cli.campaigns.base import CampaignKind, TrialContext, TrialResult


class SelftestParams(Strict):
    fail_above: float = Field(0.8, description="a trial fails when its draw exceeds this")
    raise_on: list[int] = []
    crash_on: list[int] = []
    sleep_s: float = Field(0.0, ge=0)
    log_file: str | None = None


class Selftest(CampaignKind):
    name = "selftest"
    description = "runner self-check: seeded draws, chosen trials raise or crash"
    params_model = SelftestParams
    key_metrics = ("draw_a", "draw_b")

    def run_trial(self, ctx: TrialContext) -> TrialResult:
        p: SelftestParams = ctx.params
        if p.log_file:
            with open(p.log_file, "a") as fh:
                fh.write(f"{os.getppid()} {ctx.trial} {os.getpid()} {ctx.resolved.campaign.name}\n")
        if p.sleep_s:
            time.sleep(p.sleep_s)
        if ctx.trial in p.raise_on:
            raise RuntimeError(f"trial {ctx.trial} raised on purpose")
        if ctx.trial in p.crash_on:
            os.kill(os.getpid(), signal.SIGKILL)
        a = float(ctx.rng("a").random())
        b = float(ctx.rng("b").normal())
        t0 = time.perf_counter()
        result = TrialResult("pass" if a <= p.fail_above else "fail", {"draw_a": a, "draw_b": b})
        if result.status == "fail":
            result.failure_stage, result.failure_reason = "draw", f"draw {a:.3f} above {p.fail_above}"
        result.metrics["compute_s"] = time.perf_counter() - t0
        return result


KIND = Selftest()
