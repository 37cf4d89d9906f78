"""The shift: a py_trees behaviour tree that serves a list of orders (issue 28).

Per order (``Order N: TABLE``, a Selector)::

    Sequence "Serve N":
        SetOrder (the order's table and random streams; from the 2nd order: a fresh loaded
                  tray on the counter if the last one left it, its cups' spill monitor)
        [GoToTrayTable, when the robot is not at the counter]
        Retry(1 + retries) "TakeTray": Sequence(memory=False) LookAtTheTray -> RetryUntilSuccessful(3)
            DetectHandles -> AlignBase -> PickTray      (a failed take re-looks and tries again)
        Holding -> LookUp -> MoveBack
        Retry(1 + retries) "Deliver": GoToTable     (its look at the table's surface inside)
        PlaceTray -> Delivered -> BackOff -> ReturnToCounter
    OrderFailed (the order is reported failed and the shift goes on; with the tray still in
                 the grippers it cannot, and the shift fails)

Table 9's leaves (``leaves.py``, ``drive_leaves.py``) do every step; the shift only sets
which table ``params.place.table`` is (``SetOrder``) and gives each order after the first its
own random streams (``<stream>/order<N>``; the first order draws Table 9's). Each order's
record (:class:`OrderRecord`) holds its table, result, the failing step and its spill monitor;
:func:`order_metrics` turns them into the row's ``orders``, ``orders_delivered`` and
``order_N_*`` columns.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import py_trees
from py_trees.common import Status

from waiter_cli.skills import Failure

from .drive_leaves import GoToTable, GoToTrayTable, MoveBack, _straight
from .leaves import AlignBase, DetectHandles, Look, PickTray, PlaceTray, SkillLeaf, Trial


@dataclass
class OrderRecord:
    index: int
    table: str
    spill: object = None          # the SpillMonitor of this order's cups
    holding: bool = False
    delivered: bool = False
    reason: str = ""
    sample0: int = 0              # the trial's samples before this order
    carry_s: float = float("nan")
    extra: dict = field(default_factory=dict)


class OrderStreams:
    """The trial's context with every random stream suffixed ``/order<N>`` (a new stream per order)."""

    def __init__(self, ctx, index: int):
        self._ctx, self._suffix = ctx, f"order{index}"

    def rng(self, stream: str):
        return self._ctx.rng(f"{stream}/{self._suffix}")

    def stream_seed(self, stream: str) -> int:
        return self._ctx.stream_seed(f"{stream}/{self._suffix}")

    def __getattr__(self, name):
        return getattr(self._ctx, name)


def order_tree(tree, goal_table: str, table: str):
    """The tree's parameters for an order to ``table``: the thesis tree's fixed GoToTable goal is
    in front of the campaign's place table (``goal_table``) only, so an order to another table
    goes to the stance GoToTable finds there (the thesis had no goal for it)."""
    return tree if table == goal_table or tree.fixed_goal is None else tree.model_copy(update={"fixed_goal": None})


class SetOrder(SkillLeaf):
    def __init__(self, name, trial, rec: OrderRecord, hooks, ctx0):
        super().__init__(name, trial)
        self.rec, self.hooks, self.ctx0 = rec, hooks, ctx0
        self.tree0, self.goal_table = trial.p.tree, trial.p.place.table  # a fixed goal is the campaign table's

    def act(self):
        from waiter_cli.integration.spill import SpillMonitor
        from waiter_cli.sim.cups import on_table, restock
        from waiter_cli.sim.world import TRAY_DROP, draw_jitter

        t, rec = self.trial, self.rec
        t.ctx = self.ctx0 if rec.index == 0 else OrderStreams(self.ctx0, rec.index)
        t.p = t.p.model_copy(update={"place": t.p.place.model_copy(update={"table": rec.table}),
                                     "tree": order_tree(self.tree0, self.goal_table, rec.table)})
        rec.sample0 = len(t.samples["t"])
        counter = t.sim.scenario.tray.table
        if rec.index > 0 and not on_table(t.sim, counter):
            if self.hooks.spill is not None:
                self.hooks.spill.detach()
            self.hooks.spill = None
            restock(t.sim, draw_jitter(t.ctx.rng("restock"), t.sim.scenario.tray.jitter), f"served{rec.index - 1}",
                    TRAY_DROP)
        if self.hooks.spill is None and t.sim.load:
            d = t.p.drinks
            self.hooks.spill = SpillMonitor(t.sim, zeta=d.zeta, period_s=d.sample_s).attach()
        rec.spill = self.hooks.spill
        return f"order {rec.index}: {rec.table}"


class Mark(SkillLeaf):
    """Records a step of the order (``Holding``, ``Delivered``)."""

    def __init__(self, name, trial, rec: OrderRecord, what: str):
        super().__init__(name, trial)
        self.rec, self.what = rec, what

    def act(self):
        if self.what == "holding":
            self.rec.holding = True
        else:
            self.rec.holding, self.rec.delivered = False, True
            if self.rec.spill is not None:  # served: the guest's from here
                self.rec.spill.detach()
            s = self.trial.samples
            self.rec.carry_s = carry_time({k: v[self.rec.sample0:] for k, v in s.items()})
        return self.what


class BackOff(SkillLeaf):
    """Reverse straight from the table the tray was put on (no tray held)."""

    def act(self):
        t = self.trial
        belief, fail = _straight(self, self.bb.base_belief, speed=t.p.carry.dock_speed,
                                 distance=-(t.p.carry.back_m + 0.1))
        self.bb.base_belief = belief
        return fail or "backed off"

    keys = (("base_belief", py_trees.common.Access.WRITE),)


class OrderFailed(py_trees.behaviour.Behaviour):
    """The order is reported failed (the failing step's message); SUCCESS so the shift goes
    on, FAILURE when the tray is still held (nowhere to go with it)."""

    def __init__(self, name, rec: OrderRecord, serve):
        super().__init__(name)
        self.rec, self.serve = rec, serve

    def update(self):
        failed = [n for n in self.serve.iterate() if n.status == Status.FAILURE and not getattr(n, "children", None)]
        leaf = failed[-1] if failed else None
        self.rec.reason = f"{leaf.name}: {leaf.feedback_message}" if leaf is not None else "failed"
        self.feedback_message = f"order {self.rec.index} failed ({self.rec.reason})"
        return Status.FAILURE if self.rec.holding else Status.SUCCESS


def _order(trial: Trial, conf, rec: OrderRecord, hooks, ctx0, retries: int, first: bool):
    p = trial.p
    take = py_trees.composites.Sequence("Take", memory=True, children=[
        Look("LookAtTheTray", trial, p.look.pan, p.look.tilt),
        py_trees.decorators.Retry("RetryUntilSuccessful", DetectHandles("DetectHandles", trial),
                                  p.tree.detect_retries),
        *([AlignBase("AlignBase", trial)] if p.tree.align else []),
        PickTray("PickTray", trial)])
    seq = [SetOrder("SetOrder", trial, rec, hooks, ctx0)]
    if first and conf.go_to_tray_table:
        seq.append(GoToTrayTable("GoToTrayTable", trial))
    seq += [py_trees.decorators.Retry("TakeTray", take, 1 + retries),
            Mark("Holding", trial, rec, "holding"),
            Look("LookUp", trial, p.look_up.pan, p.look_up.tilt),
            MoveBack("MoveBack", trial),
            py_trees.decorators.Retry("Deliver", GoToTable("GoToTable", trial), 1 + retries),
            PlaceTray("PlaceTray", trial),
            Mark("Delivered", trial, rec, "delivered"),
            BackOff("BackOff", trial),
            GoToTrayTable("ReturnToCounter", trial)]
    serve = py_trees.composites.Sequence(f"Serve {rec.index}", memory=True, children=seq)
    return py_trees.composites.Selector(f"Order {rec.index}: {rec.table}", memory=True,
                                        children=[serve, OrderFailed("OrderFailed", rec, serve)])


def build_shift(trial: Trial, conf, base_belief, hooks) -> tuple[py_trees.behaviour.Behaviour, list[OrderRecord]]:
    """The shift's tree for ``conf.orders`` on a cleared blackboard, and the order records."""
    py_trees.blackboard.Blackboard.clear()
    recs = [OrderRecord(i, table) for i, table in enumerate(conf.orders)]
    retries = trial.p.shift.retries
    orders = [_order(trial, conf, r, hooks, trial.ctx, retries, i == 0) for i, r in enumerate(recs)]
    root = py_trees.composites.Sequence("Shift", memory=True, children=orders)
    writer = root.attach_blackboard_client(name="start")
    for key in ("base_belief", "q_seed", "surface"):
        writer.register_key(key=key, access=py_trees.common.Access.WRITE)
    writer.base_belief = tuple(float(v) for v in base_belief)
    writer.q_seed = None
    writer.surface = None
    return root, recs


def carry_time(samples: dict) -> float:
    """Simulated seconds the tray was carried (the carry monitor's samples, phase ``carry``)."""
    t = [ti for ti, ph in zip(samples["t"], samples["phase"]) if ph == "carry"]
    return round(max(t) - min(t), 2) if t else float("nan")


def order_metrics(recs: list[OrderRecord]) -> dict:
    """The row's shift columns: totals over the orders and ``order_N_*`` per order."""
    from waiter_cli.integration.spill import EMPTY_METRICS

    m: dict = {"orders": len(recs), "orders_delivered": 0, "orders_served_clean": 0}
    tot = dict(EMPTY_METRICS)
    for r in recs:
        sm = r.spill.metrics() if r.spill is not None else dict(EMPTY_METRICS)
        clean = r.delivered and not sm["spills"] and not sm["cups_tipped"]
        m["orders_delivered"] += int(r.delivered)
        m["orders_served_clean"] += int(clean)
        for k in ("cups", "spills", "cups_tipped"):
            tot[k] += sm[k]
        for k in ("cup_slide_max_mm", "cup_tilt_max_deg", "slosh_max_deg"):
            tot[k] = max(tot[k], sm[k])
        tot["spill_margin_min_mm"] = min(tot["spill_margin_min_mm"], sm["spill_margin_min_mm"]) \
            if tot["spill_margin_min_mm"] == tot["spill_margin_min_mm"] else sm["spill_margin_min_mm"]
        pre = f"order_{r.index}_"
        m.update({pre + "table": r.table, pre + "pass": int(clean), pre + "delivered": int(r.delivered),
                  pre + "spills": sm["spills"], pre + "tipped": sm["cups_tipped"],
                  pre + "slide_mm": sm["cup_slide_max_mm"], pre + "carry_s": r.carry_s, pre + "reason": r.reason})
    m.update(tot)
    carries = [r.carry_s for r in recs if r.carry_s == r.carry_s]
    m["carry_time_s"] = round(sum(carries) / len(carries), 2) if carries else float("nan")
    return m


__all__ = ["OrderRecord", "build_shift", "carry_time", "order_metrics", "Failure"]
