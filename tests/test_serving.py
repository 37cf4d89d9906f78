"""The serving kind (issue 28): the carry's accelerations capped by the load, the shift's tree
(per order: take with a retry, carry, place, return; a failed order reported, the shift goes
on), its row columns; the shipped campaign validates."""

from __future__ import annotations

from pathlib import Path

import py_trees
import pytest

from waiter_cli.campaigns.registry import get_kind
from waiter_cli.config.resolve import load_scenario
from waiter_cli.integration.spill import drink_limits, load_acceleration_limit

HERE = Path(__file__).parent


def _load(ref):
    return load_scenario(ref, HERE / "x")


def _params(profile, overrides=None):
    return get_kind("serving").make_params(profile, overrides or {}, None, _load)


def test_the_carry_respects_the_drinks_unless_told_not_to():
    scen, _ = _load("serving")
    a = load_acceleration_limit(scen.tray.load, 0.4)
    fast = {"nav": {"acc_x": 2.0, "acc_theta": 4.0}}
    p, used = drink_limits(_params("default", fast), scen.tray.load)
    assert used == pytest.approx(a) and p.nav.acc_x == pytest.approx(a) and p.nav.acc_x < 2.0
    assert p.nav.acc_theta == pytest.approx(a / 0.6)
    assert p.nav.min_trans_vel <= p.nav.acc_x / p.nav.controller_hz  # DWA can still start from rest
    gentle, _ = drink_limits(_params("default"), scen.tray.load)  # 0.3 m/s^2 is within the cups' limit
    assert gentle.nav.acc_x == 0.3
    off, used = drink_limits(_params("default", {**fast, "drinks": {"limits": False}}), scen.tray.load)
    assert off.nav.acc_x == 2.0 and used == 2.0
    thesis, _ = drink_limits(_params("thesis"), scen.tray.load)  # the thesis's own method, no caps
    assert thesis.nav.acc_x == 2.0
    empty, _ = drink_limits(_params("default", fast), [])
    assert empty.nav.acc_x == 2.0


def test_the_thesis_profile_runs_integrations_thesis_tree_and_its_fixed_goal_only_at_its_table():
    """Serving's thesis profile takes what integration's thesis tree changes (hard-coded handles,
    a Pick that answers success, the fixed goal); a shift's order to another table has no goal."""
    from waiter_cli.integration.shift import order_tree

    thesis = get_kind("integration").make_params("thesis", {}, None, _load)
    serving = _params("thesis")
    assert serving.manipulation.thesis == thesis.manipulation.thesis
    assert serving.tree.fixed_goal == thesis.tree.fixed_goal and serving.tree.fixed_goal is not None
    assert _params("default").tree.fixed_goal is None
    assert order_tree(serving.tree, "serving_table", "serving_table").fixed_goal == serving.tree.fixed_goal
    assert order_tree(serving.tree, "serving_table", "guest_table_1").fixed_goal is None


def test_the_shift_tree_serves_every_order_with_a_retry_and_a_fallback():
    from waiter_cli.integration.leaves import Trial
    from waiter_cli.integration.shift import OrderFailed, build_shift

    p = _params("default")
    conf = next(c for c in p.configurations if c.orders)
    assert conf.orders == ["serving_table", "guest_table_1", "guest_table_2"]

    class Hooks:
        spill = None

    root, recs = build_shift(Trial(None, p, conf, None, None, None, None), conf, (0.0, 0.0, 0.0), Hooks())
    assert [c.name for c in root.children] == [f"Order {i}: {t}" for i, t in enumerate(conf.orders)]
    for order in root.children:
        assert isinstance(order, py_trees.composites.Selector)
        serve, fallback = order.children
        assert isinstance(fallback, OrderFailed)
        names = [c.name for c in serve.children]
        assert names[:2] == ["SetOrder", "TakeTray"] and names[-3:] == ["Delivered", "BackOff", "ReturnToCounter"]
        take = serve.children[1]
        assert isinstance(take, py_trees.decorators.Retry) and take.num_failures == 2  # retry once
        assert [c.name for c in take.decorated.children] == ["LookAtTheTray", "RetryUntilSuccessful", "AlignBase",
                                                             "PickTray"]
    assert [r.table for r in recs] == conf.orders


def test_order_columns_count_deliveries_and_drinks():
    from waiter_cli.integration.shift import OrderRecord, order_metrics

    recs = [OrderRecord(0, "serving_table", delivered=True, carry_s=60.0),
            OrderRecord(1, "guest_table_1", reason="GoToTable: reach: no free stance"),
            OrderRecord(2, "guest_table_2", delivered=True, carry_s=40.0)]
    m = order_metrics(recs)
    assert (m["orders"], m["orders_delivered"], m["spills"], m["cups_tipped"]) == (3, 2, 0, 0)
    assert m["order_1_pass"] == 0 and m["order_1_reason"].startswith("GoToTable")
    assert m["carry_time_s"] == 50.0
