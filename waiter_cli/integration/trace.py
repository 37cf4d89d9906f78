"""The behaviour tree's trace: every status change, and the row fields read from it.

``StatusTrace`` is a py_trees visitor (``full``: it visits every node after each tick) that
records each change of a node's status as ``{tick, path, old, new, message}`` (``path``: the
node names from the root, joined by ``/``). ``run_tree`` ticks a tree until the root is no
longer RUNNING; ``outcome`` reads the row fields from the trace:

* ``failure_stage``: the deepest leaf that turned FAILURE in the tick where the root failed,
  ``failure_reason`` its feedback message;
* ``bt_ticks``: the ticks until the root finished;
* ``bt_path``: the leaves in the order they first ran, joined by ``>``, the failed one
  marked ``!`` and a retried one with ``xN`` (e.g. ``LookAtTheTray>DetectHandles>PickTray!``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import py_trees
from py_trees.common import Status


def node_path(node) -> str:
    names = []
    while node is not None:
        names.append(node.name)
        node = node.parent
    return "/".join(reversed(names))


class StatusTrace(py_trees.visitors.VisitorBase):
    def __init__(self):
        super().__init__(full=True)
        self.tick = 0
        self.events: list[dict] = []
        self._last: dict = {}

    def run(self, behaviour) -> None:
        old = self._last.get(behaviour.id, Status.INVALID)
        if behaviour.status != old:
            self.events.append({"tick": self.tick, "path": node_path(behaviour), "old": old.name,
                                "new": behaviour.status.name, "message": behaviour.feedback_message or ""})
            self._last[behaviour.id] = behaviour.status

    def finalise(self) -> None:
        self.tick += 1


@dataclass
class Outcome:
    status: str                # SUCCESS / FAILURE (or RUNNING: out of ticks)
    failure_stage: str = ""
    failure_reason: str = ""
    bt_ticks: int = 0
    bt_path: str = ""
    events: list[dict] = field(default_factory=list)
    tree_unicode: str = ""
    tree_html: str = ""


def run_tree(root, max_ticks: int = 200) -> Outcome:
    """Tick ``root`` until it is no longer RUNNING (at most ``max_ticks``)."""
    tree = py_trees.trees.BehaviourTree(root)
    trace = StatusTrace()
    tree.add_visitor(trace)
    tree.setup()
    while trace.tick < max_ticks:
        tree.tick()
        if root.status != Status.RUNNING:
            break
    out = outcome(root, trace)
    out.tree_unicode = py_trees.display.unicode_tree(root, show_status=True)
    out.tree_html = py_trees.display.xhtml_tree(root, show_status=True)
    tree.shutdown()
    return out


def _leaf_names(root) -> set[str]:
    return {node_path(n) for n in root.iterate() if not getattr(n, "children", None)
            and not isinstance(n, py_trees.decorators.Decorator)}


def outcome(root, trace: StatusTrace) -> Outcome:
    leaves = _leaf_names(root)
    ev = trace.events
    out = Outcome(root.status.name, bt_ticks=trace.tick, events=ev)
    order: list[str] = []
    runs: dict[str, int] = {}
    for e in ev:
        if e["path"] in leaves and e["new"] == "RUNNING":
            name = e["path"].rsplit("/", 1)[-1]
            if name not in runs:
                order.append(name)
            runs[name] = runs.get(name, 0) + 1
    failed = ""
    if root.status == Status.FAILURE:
        last = max(e["tick"] for e in ev)
        fails = [e for e in ev if e["tick"] == last and e["new"] == "FAILURE" and e["path"] in leaves]
        if fails:
            deepest = max(fails, key=lambda e: e["path"].count("/"))
            failed = deepest["path"].rsplit("/", 1)[-1]
            out.failure_stage, out.failure_reason = failed, deepest["message"]
        else:
            out.failure_stage, out.failure_reason = root.name, root.feedback_message
    elif root.status == Status.RUNNING:
        out.failure_stage, out.failure_reason = root.name, f"still running after {trace.tick} ticks"
    out.bt_path = ">".join(n + (f"x{runs[n]}" if runs[n] > 1 else "") + ("!" if n == failed else "")
                           for n in order)
    return out
