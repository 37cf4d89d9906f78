"""``serving``: Table 9 with drinks on the tray, and a shift of several orders (issue 28).

Task description: the integration trial (``campaigns/integration/kind.py``: the
configuration's world, the navigation map, the py_trees tree ticked to the end) with the
scenario's ``tray: load:`` on the tray: free rigid cups (``sim/cups.py``) whose liquid is
the first-mode slosh model of ``integration/spill.py``, driven after every physics step by
each cup's simulated motion. With ``drinks.limits`` the carry's accelerations are capped by
what the load allows. A configuration with ``orders`` runs the shift tree
(``integration/shift.py``): per order take the loaded tray from the counter (the tray table;
after the first order a fresh loaded tray is put there while the robot is away), carry it to
the order's table, place it, return to the counter; a failed step re-looks and is retried
``shift.retries`` times, then the order is reported failed and the shift goes on.

Randomizations (per trial seed): the integration kind's; a restocked tray's placement
(``restock/<order>``).

Success conditions: every order delivered (the tree's steps succeeded, no collision) and,
with ``drinks.fail_on_spill``, no spill and no tipped cup (``failure_stage`` ``spill``).
Rows add ``cups``, ``spills`` (events over all cups), ``cups_tipped``, ``cup_slide_max_mm``,
``cup_tilt_max_deg``, ``slosh_max_deg``, ``spill_margin_min_mm``, ``carry_time_s`` (the held
tray's drives), ``acc_limit`` (the base acceleration used, m/s^2) and in a shift ``orders``,
``orders_delivered`` and ``order_N_*`` per order; artifacts add ``slosh_t`` /
``slosh_deg`` (the largest surface angle over the cups against trial time).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from waiter_cli.campaigns.base import TrialContext, TrialResult
from waiter_cli.campaigns.errors import profiles as with_ideal
from waiter_cli.campaigns.integration.kind import Integration
from waiter_cli.campaigns.serving.params import DEFAULT_CONFIGURATIONS, PROFILES, ServingParams, make_params


class Serving(Integration):
    name = "serving"
    description = "Table 9 with cups on the tray (a spill model), and a shift of several orders"
    profiles = with_ideal(PROFILES)
    params_model = ServingParams
    default_scenario = DEFAULT_CONFIGURATIONS[0]["scenario"]
    key_metrics = ("spills", "cups_tipped", "cup_slide_max_mm", "carry_time_s", "orders_delivered")

    def make_params(self, profile: str, overrides: dict[str, Any], scenario=None, load=None):
        from waiter_cli.campaigns.errors import with_errors

        return make_params(*with_errors(profile, overrides, off={"manipulation": {"servo": {"enabled": False}}}), load)

    def hooks(self, ctx: TrialContext) -> "Hooks":
        """The integration trial (``Integration.run_trial``) with the load's hooks."""
        return Hooks(ctx)

    def tables(self, rows, resolved):
        from waiter_cli.campaigns.serving.report import serving_tables

        return serving_tables(rows, resolved)

    def terminal_table(self, rows, resolved):
        from waiter_cli.campaigns.serving.report import serving_table

        return [serving_table(rows, resolved)]

    def plots(self, rows, out_dir, resolved, artifacts_dir):
        from waiter_cli.campaigns.serving.report import serving_plots

        return serving_plots(rows, out_dir, resolved, artifacts_dir)

    def summary(self, rows):
        from waiter_cli.campaigns.serving.report import serving_summary

        return serving_summary(rows)


class Hooks:
    """What ``serving`` adds to the integration trial (see ``campaigns/integration/kind._trial``)."""

    def __init__(self, ctx: TrialContext):
        self.ctx = ctx
        self.acc_limit = float("nan")
        self.spill = None     # the SpillMonitor of the tray being served
        self.orders = None    # the shift's per-order records (integration/shift.py), None: one delivery
        self.shaper = None    # the carry's input shaper (integration/shaper.py)

    def params(self, p: ServingParams, sim) -> ServingParams:
        from waiter_cli.integration.spill import drink_limits

        p, self.acc_limit = drink_limits(p, sim.load)
        return p

    def start(self, trial) -> None:
        from waiter_cli.integration.spill import SpillMonitor

        if trial.sim.load:
            self.spill = SpillMonitor(trial.sim, zeta=trial.p.drinks.zeta, period_s=trial.p.drinks.sample_s).attach()
            d = trial.p.drinks
            if d.limits and d.shaper == "zvd":  # the carry's commands shaped on the slowest cup's mode
                from waiter_cli.integration.shaper import Shaper, zvd

                m = self.spill.model
                k = int(m.omega.argmin())
                self.shaper = Shaper(trial.sim, zvd(float(m.omega[k]), float(m.zeta[k])),
                                     lambda: trial.carry is not None).attach()

    def tree(self, trial, conf, belief):
        if not conf.orders:
            return None
        from waiter_cli.integration.shift import build_shift

        root, self.orders = build_shift(trial, conf, belief, self)
        return root

    def finish(self, trial, out: TrialResult) -> TrialResult:
        from waiter_cli.integration.shift import carry_time, order_metrics
        from waiter_cli.integration.spill import EMPTY_METRICS

        m = out.metrics
        if self.spill is not None:
            self.spill.detach()
        if self.shaper is not None:
            self.shaper.detach()
        m["shaped"] = int(self.shaper is not None)
        m["acc_limit"] = round(self.acc_limit, 3)
        if self.orders is None:  # one delivery: its cups, its carry
            m.update(self.spill.metrics() if self.spill is not None else dict(EMPTY_METRICS))
            m["carry_time_s"] = carry_time(trial.samples)
            samples = [self.spill.samples] if self.spill is not None else []
        else:
            m.update(order_metrics(self.orders))
            samples = [o.spill.samples for o in self.orders if o.spill is not None]
        if samples:
            s = samples[0]  # the first tray's slosh (the plot)
            out.artifacts["slosh_t"] = np.asarray(s["t"], float)
            out.artifacts["slosh_deg"] = np.asarray(s["slosh_deg"], np.float32)
            out.artifacts["slosh_margin_mm"] = np.asarray(s["margin_mm"], np.float32)
            out.artifacts["cup_slide_mm"] = np.asarray(s["slide_mm"], np.float32)
            out.artifacts["cup_tilt_deg"] = np.asarray(s["tilt_deg"], np.float32)
        if out.status == "pass" and trial.p.drinks.fail_on_spill and (m["spills"] or m["cups_tipped"]):
            return TrialResult("fail", m, "spill", f"{m['spills']} spill(s), {m['cups_tipped']} cup(s) tipped",
                               out.artifacts)
        if self.orders is not None and out.status == "pass" and m["orders_delivered"] < m["orders"]:
            return TrialResult("fail", m, "orders", f"{m['orders_delivered']} of {m['orders']} orders delivered",
                               out.artifacts)
        return out


KIND = Serving()
