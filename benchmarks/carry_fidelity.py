"""Is the cheaper carry physically the same carry? The same seeded carries under the reference
settings and under new ones, compared trial by trial.

    python benchmarks/carry_fidelity.py [--trials 0,20,1,21] [--set carry.model=frozen_arms ...]

Each integration trial runs in this process up to the start of the carry (the behaviour tree's
``MoveBack`` leaf, where ``start_carry`` begins); there the process forks: the child continues
with the new settings (``--set``, applied to the trial's parameters), the parent with the
campaign's own, so both carries start from the same simulator and Python state (the pick, the
perception and every seeded stream behind them are shared, not re-run). Per trial: max tilt
during the carry, the tray's slip in the grasp, the place error, pass/fail, and the CPU seconds
from the fork to the trial's end (``time.process_time`` of each process). Accepts the new
settings only if each mean is within 10 % of the reference's (or 0.3 deg / 1 mm, whichever is
larger) and no trial that passes under the reference fails under the new settings.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import tempfile
import time

METRICS = (("carry_max_tilt_deg", 0.3), ("tray_slip_mm", 1.0), ("place_error_mm", 1.0))


def _apply(params, item: str) -> None:
    import yaml

    key, _, value = item.partition("=")
    *path, last = key.split(".")
    obj = params
    for k in path:
        obj = getattr(obj, k)
    object.__setattr__(obj, last, yaml.safe_load(value))


def run_pair(resolved, trial: int, sets: list[str]) -> tuple[dict, dict]:
    from waiter_cli.campaigns.base import TrialContext
    from waiter_cli.campaigns.registry import get_kind
    from waiter_cli.runner.worker import make_row, quiet_fds
    from waiter_cli.sim.world import SimWorld

    kind = get_kind(resolved.campaign.kind)
    out = tempfile.mktemp(prefix="carry_fidelity_", suffix=".json")
    state = {"child": None, "c0": None}

    def set_node(self, value):
        self.__dict__["_node"] = value
        if value == "PlaceTray" and "at_place" not in state:  # where the carry ended (diagnostics)
            import numpy as np

            T_b, T_t = self.base_matrix(), self.tray_pose()
            rel = np.linalg.inv(T_b) @ T_t
            state["at_place"] = {"base_xy_mm": [round(1000 * v, 1) for v in T_b[:2, 3]],
                                 "tray_in_base_mm": [round(1000 * v, 1) for v in rel[:3, 3]]}
        if value == "MoveBack" and state["c0"] is None:
            state["c0"] = time.process_time()
            pid = os.fork()
            if pid == 0:  # the new settings from here on
                state["child"] = True
                state["c0"] = time.process_time()
                for item in sets:
                    _apply(resolved.params, item)
            else:
                state["child"] = pid

    saved = SimWorld.__dict__.get("node")
    SimWorld.node = property(lambda s: s.__dict__.get("_node", ""), set_node)
    try:
        with quiet_fds():
            result = kind.run_trial(TrialContext(trial, resolved.campaign.seed, resolved))
        row = make_row(trial, resolved.campaign.seed, result, 0.0)
        row["carry_cpu_s"] = time.process_time() - (state["c0"] or 0.0)
        row.update(state.get("at_place", {}))
    except Exception as exc:  # noqa: BLE001 -- the pair's failure is reported, not fatal
        row = {"trial": trial, "status": "error", "failure_reason": repr(exc)}
    finally:
        if saved is not None:
            SimWorld.node = saved
    if state["child"] is True:
        with open(out, "w") as fh:
            json.dump(row, fh, default=str)
        os._exit(0)
    new = {"trial": trial, "status": "error", "failure_reason": "no carry (MoveBack never ran)"}
    if state["child"]:
        os.waitpid(state["child"], 0)
        with open(out) as fh:
            new = json.load(fh)
        os.unlink(out)
    return row, new


def _f(r: dict, k: str) -> float:
    try:
        return float(r.get(k))
    except (TypeError, ValueError):
        return float("nan")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--campaign", default="integration")
    ap.add_argument("--trials", default="0,20,1,21,2,22,3,23,4,24,5,25,6,26,7,27,8,28,9,29")
    ap.add_argument("--set", action="append", default=None, help="the new settings (default carry.model=frozen_arms)")
    a = ap.parse_args()
    from waiter_cli.campaigns.loading import load_campaign

    sets = a.set or ["carry.model=frozen_arms"]
    trials = [int(x) for x in a.trials.split(",")]
    pairs = []
    print(f"new settings: {' '.join(sets)}")
    print(f"{'trial':>5} {'conf':<13} | {'ref':<5} {'tilt':>6} {'slip':>6} {'place':>6} {'cpu':>6} | "
          f"{'new':<5} {'tilt':>6} {'slip':>6} {'place':>6} {'cpu':>6}")
    for i in trials:
        resolved = load_campaign(a.campaign, trials=max(trials) + 1)
        ref, new = run_pair(resolved, i, sets)
        pairs.append((ref, new))
        cells = []
        for r in (ref, new):
            cells.append(f"{r.get('status', ''):<5} {_f(r, 'carry_max_tilt_deg'):6.2f} {_f(r, 'tray_slip_mm'):6.2f} "
                         f"{_f(r, 'place_error_mm'):6.1f} {_f(r, 'carry_cpu_s'):6.1f}")
        print(f"{i:>5} {str(ref.get('configuration', ''))[:13]:<13} | {cells[0]} | {cells[1]}", flush=True)
        for tag, r in (("ref", ref), ("new", new)):
            if "base_xy_mm" in r:
                print(f"      {tag} at PlaceTray: base xy {r['base_xy_mm']} mm, tray in base {r['tray_in_base_mm']} mm")
            if r.get("status") != "pass":
                print(f"      {tag}: {r.get('failure_stage', '')} {str(r.get('failure_reason', ''))[:150]}")
    ok = True
    for k, floor in METRICS:
        x = [v for v in (_f(r, k) for r, _ in pairs) if not math.isnan(v)]
        y = [v for v in (_f(n, k) for _, n in pairs) if not math.isnan(v)]
        if not x or not y:
            print(f"{k}: no values")
            ok = False
            continue
        mx, my = statistics.mean(x), statistics.mean(y)
        tol = max(0.1 * abs(mx), floor)
        within = abs(my - mx) <= tol
        ok &= within
        print(f"{k}: mean ref {mx:.3f}, new {my:.3f}, |diff| {abs(my - mx):.3f} <= {tol:.3f}: {within}")
    broke = [r["trial"] for r, n in pairs if r.get("status") == "pass" and n.get("status") != "pass"]
    ok &= not broke
    cr = [_f(r, "carry_cpu_s") for r, _ in pairs]
    cn = [_f(n, "carry_cpu_s") for _, n in pairs]
    print(f"passes ref {sum(r.get('status') == 'pass' for r, _ in pairs)}/{len(pairs)}, new "
          f"{sum(n.get('status') == 'pass' for _, n in pairs)}/{len(pairs)}; passing under ref, failing under new: "
          f"{broke or 'none'}")
    print(f"CPU from the carry's start to the trial's end: median ref {statistics.median(cr):.2f} s, "
          f"new {statistics.median(cn):.2f} s")
    print("ACCEPTED" if ok else "NOT ACCEPTED")


if __name__ == "__main__":
    main()
