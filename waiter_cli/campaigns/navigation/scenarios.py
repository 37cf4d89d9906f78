"""``navigation_scenarios`` (thesis Table 8): four test configurations x 5 runs; see
:mod:`waiter_cli.campaigns.navigation.kind` for what one drive does."""

from __future__ import annotations

from typing import Any

from waiter_cli.campaigns.base import TrialContext, TrialResult
from waiter_cli.campaigns.configurations import configuration_for
from waiter_cli.campaigns.navigation.kind import LOST_M, Navigation, drive_trial, verdict
from waiter_cli.campaigns.navigation.params import ScenariosParams
from waiter_cli.navigation.skill import nav_failure


class NavigationScenarios(Navigation):
    name = "navigation_scenarios"
    description = "four test configurations x 5 runs (thesis Table 8)"
    params_model = ScenariosParams

    def make_params(self, profile: str, overrides: dict[str, Any], scenario=None, load=None):
        """Also resolves every configuration's scenario (and its world) with ``load``: they are
        validated when the campaign is loaded (a mistake in one is one clear error line),
        recorded in campaign.yaml and covered by the fingerprint, so editing a configuration's
        scenario invalidates old results; trials use these resolved copies."""
        params = super().make_params(profile, overrides, scenario, load)
        if load is not None:
            for conf in params.configurations:
                load(conf.scenario)
        return params

    def run_trial(self, ctx: TrialContext) -> TrialResult:
        p: ScenariosParams = ctx.params
        conf, _ = configuration_for(p.configurations, ctx.trial)
        scen, world = ctx.resolved.scenario_for(conf.scenario)
        m, res, arts = drive_trial(ctx, scen, world, conf.goal, p.nav, p.map, p.artifacts)
        m = {"configuration": conf.name, "expected_outcome": conf.outcome, "outcome": _outcome(res, m),
             "scenario": conf.scenario, **m}
        if conf.outcome == "refuse":
            refused = res.stage == "global_planner" and "inflated zone" in res.reason
            m["refusal_reason"] = res.reason if refused else ""
            failure = nav_failure(res)
            if failure is not None and failure.stage == "collision":
                return TrialResult("fail", m, failure.stage, failure.reason, arts)
            if refused:
                return TrialResult("pass", m, artifacts=arts)
            return TrialResult("fail", m, "global_planner", "goal too close to the wall was not refused"
                               + (" (the robot drove there)" if res.reached else f"; {res.stage}: {res.reason}"), arts)
        m["refusal_reason"] = ""
        status, stage, reason = verdict(res, m)
        return TrialResult(status, m, stage, reason, arts)

    def tables(self, rows, resolved):
        from waiter_cli.campaigns.navigation.report import table8

        return table8(rows, resolved)

    def terminal_table(self, rows, resolved):
        from waiter_cli.campaigns.navigation.report import table8_configurations

        return [table8_configurations(rows, resolved)]

    def plots(self, rows, out_dir, resolved, artifacts_dir):
        from waiter_cli.campaigns.navigation.report import nav_plots

        return nav_plots(rows, out_dir, resolved, artifacts_dir, scatter=False)

    def summary(self, rows):
        from waiter_cli.campaigns.navigation.report import table8_summary

        return table8_summary(rows)


def _outcome(res, m=None) -> str:
    if res.collisions:
        return "collision"
    if res.reached and m is not None and m["pos_error_mm"] > 1000 * LOST_M:
        return "localisation lost"
    if res.reached:
        return "reached"
    if res.stage == "global_planner" and "inflated zone" in res.reason:
        return "refused"
    return res.stage or "failed"


KIND = NavigationScenarios()
