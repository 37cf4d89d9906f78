"""``navigation_guests``: Tables 7 and 8's drives with guests walking in the cafe (issue 29).

Task description: as ``navigation_scenarios`` (each configuration a scenario and a goal in the
map frame), in scenarios with a ``guests:`` block: people (``sim/guests.py``, a social force
model) walk their routes while the robot drives; the navigator tracks them from the LiDAR
(``navigation/people.py``), predicts them in its local planner and waits for them
(``PeopleParams``; ``params.nav.people.tracking: off`` is the negative control: people are
costmap obstacles like any other).

Randomizations (per trial seed): those of the navigation kinds, and the ``guests`` stream:
random guests' starts, routes and speeds.

Success conditions: as ``navigation_scenarios`` (reached without any contact, localised; a
``refuse`` configuration refused). ``outcome`` uses BARN's statuses: ``pass``, ``collision``
(any contact: a guest, furniture, a wall), ``timeout`` (not reached in time, or the robot gave
up blocked), ``refused`` (the global planner refused the goal), ``fail`` (anything else, e.g.
localisation lost). Scoring from ground truth only: ``guest_contacts`` (PyBullet contact
episodes robot-guest), ``min_guest_distance_m`` (closest approach of a guest's cylinder to the
robot's footprint), ``approach_min_m`` (the same, only while the robot itself drove towards that guest: what the
robot made, not the guests), ``intrusion_s`` (time with a guest within ``INTRUSION_M`` of the footprint),
``stops`` (the true robot at rest, linear < 0.02 m/s and angular < 0.05 rad/s for >= 0.5 s,
after it had moved and farther than 0.3 m from where it ended).
"""

from __future__ import annotations

from waiter_cli.campaigns.base import TrialContext, TrialResult
from waiter_cli.campaigns.navigation.scenarios import NavigationScenarios


def barn_outcome(status: str, stage: str, res, refused: bool) -> str:
    if res.collisions:
        return "collision"
    if refused:
        return "refused"
    if status == "pass":
        return "pass"
    if stage in ("timeout", "local_planner", "recovery"):
        return "timeout"
    return "fail"


class NavigationGuests(NavigationScenarios):
    name = "navigation_guests"
    description = "Tables 7 and 8's drives with guests walking (issue 29)"
    key_metrics = ("min_guest_distance_m", "guest_contacts", "intrusion_s", "nav_time_s", "stops")

    def run_trial(self, ctx: TrialContext) -> TrialResult:
        result = super().run_trial(ctx)
        m = result.metrics
        refused = m.get("outcome") == "refused"
        m["table8_outcome"] = m["outcome"]
        res = _Res(int(m.get("collisions") or 0))
        m["outcome"] = barn_outcome(result.status, result.failure_stage, res, refused)
        m.setdefault("guests", 0)
        return result

    def tables(self, rows, resolved):
        from waiter_cli.campaigns.navigation.guests_report import guests_tables

        return guests_tables(rows, resolved)

    def terminal_table(self, rows, resolved):
        from waiter_cli.campaigns.navigation.guests_report import guests_terminal

        return [guests_terminal(rows, resolved)]

    def plots(self, rows, out_dir, resolved, artifacts_dir):
        from waiter_cli.campaigns.navigation.guests_report import guest_plots

        return guest_plots(rows, out_dir, resolved, artifacts_dir)

    def summary(self, rows):
        from waiter_cli.campaigns.navigation.guests_report import guests_summary

        return guests_summary(rows)


class _Res:
    def __init__(self, collisions: int):
        self.collisions = collisions


KIND = NavigationGuests()
