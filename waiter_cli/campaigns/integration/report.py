"""Table 9 of the integration campaign, its summary, plots and the behaviour-tree traces.

``plots`` also writes ``artifacts/trial_NNNN/bt.json`` (every status change of the tree and
its final state) from each kept trial's artifacts, and ``plots/bt_trees.json``: the final
tree (unicode and HTML) of the first trial of each failure class, shown in the tables.
"""

from __future__ import annotations

import json
import re
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

from waiter_cli.report.figures import pyplot, save_figure
from waiter_cli.report.stats import rate_text
from waiter_cli.report.table import Block, Heading, Html, Paragraph, Table, num

CLASSES = ("failure_stage", "skill_stage")


def thesis_configurations() -> dict[str, dict]:
    """The thesis's Table 9 (``thesis/table9_integration.csv``, one row per failure kind) by
    configuration: tests, pass, fail and its failures as (count, kind)."""
    from waiter_cli.thesis import configurations

    return configurations("table9_integration")


def _generic(reason: str) -> str:
    s = re.sub(r"\(.*?\)", "", reason or "")
    s = re.sub(r"-?\d+(\.\d+)?", "N", s)
    return re.sub(r"\s+", " ", s).strip(" ;,")


def failure_class(r: dict) -> str:
    return f"{r.get('failure_stage') or r['status']}: {_generic(r.get('failure_reason', ''))}"


def _vals(rows, key, only_pass=False):
    out = [num(r.get(key)) for r in rows if not only_pass or r["status"] == "pass"]
    return [v for v in out if v is not None]


def _med_max(v):
    return (round(float(np.median(v)), 2), round(float(np.max(v)), 2)) if v else (None, None)


def table9(rows: list[dict], resolved: dict) -> Table:
    """Per configuration: tests, pass, fail, pass rate, each failure class with its count; then the
    thesis's configuration with its failure kinds (the thesis's CSV), its pass rate beside each of ours."""
    body: list[list] = []
    by = defaultdict(list)
    for r in rows:
        by[r.get("configuration", "?")].append(r)
    thesis = thesis_configurations()
    [(task, t)] = thesis.items()  # the thesis ran one configuration: the whole task
    for conf, rs in by.items():
        n, k = len(rs), sum(r["status"] == "pass" for r in rs)
        head = [f"waiter: {conf}", n, k, n - k, rate_text(k, n), rate_text(t["pass"], t["tests"])]
        fails = Counter(failure_class(r) for r in rs if r["status"] != "pass")
        if not fails:
            body.append(head + ["", 0])
        for i, (cls, c) in enumerate(fails.most_common()):
            body.append((head if i == 0 else [""] * len(head)) + [cls, c])
    for i, (count, kind) in enumerate(t["failures"] or [(0, "")]):
        head = ["thesis", t["tests"], t["pass"], t["fail"], rate_text(t["pass"], t["tests"]), ""]
        body.append((head if i == 0 else [""] * len(head)) + [kind, count])
    return Table(["configuration", "tests", "pass", "fail", "pass (Wilson 95 %)", "thesis pass (Wilson 95 %)",
                  "failure", "count"], body,
                 "Table 9: perceive, pick with both arms, carry across the cafe, place on the table",
                 align=["l", "r", "r", "r", "r", "r", "l", "r"],
                 notes=["waiter's failure: the deepest behaviour-tree leaf that failed in the tick where the "
                        "root failed, then the skill's stage and reason (numbers replaced by N to group); "
                        "the thesis's: its failure kinds.",
                        f"thesis: its one configuration, \"{task}\" ({t['tests']} trials; thesis/table9_integration.csv); "
                        "each of waiter's configurations is compared with it."])


def metrics_table(rows: list[dict]) -> Table:
    keys = [("carry_max_tilt_deg", True), ("tray_slip_mm", True), ("carry_min_clearance_m", True),
            ("place_error_mm", True), ("place_final_tilt_deg", True), ("sim_time_s", False), ("nav_time_s", False),
            ("path_length_m", False), ("collisions", False)]
    by = defaultdict(list)
    for r in rows:
        by[r.get("configuration", "?")].append(r)
    body = []
    for conf, rs in by.items():
        for key, passing in keys:
            med, mx = _med_max(_vals(rs, key, passing))
            body.append([conf, key + (" (passing)" if passing else ""), med, mx])
    return Table(["configuration", "metric", "median", "max"], body, "Carry, place and time", digits=[None, None, 2, 2])


def trials_table(rows: list[dict]) -> Table:
    cols = ["trial", "configuration", "status", "bt_path", "carry_max_tilt_deg", "tray_slip_mm",
            "carry_min_clearance_m", "place_error_mm", "collisions", "sim_time_s"]
    return Table(cols, [[r.get(c) for c in cols] for r in sorted(rows, key=lambda r: r["trial"])],
                 "Trials", fold=True, digits=[None, None, None, None, 2, 1, 3, 1, None, 1])


def integration_tables(rows: list[dict], resolved: dict) -> list[Block]:
    from waiter_cli.campaigns.failure_kinds import kinds_table

    thesis = thesis_configurations()
    [task] = thesis  # the thesis ran one configuration: each of ours is compared with it
    blocks: list[Block] = [table9(rows, resolved), Paragraph("Failure kinds, the thesis's and waiter's:"),
                           kinds_table(rows, thesis, lambda conf: task), metrics_table(rows)]
    trees = final_trees(rows, resolved)
    if trees:
        blocks.append(Heading("Final behaviour tree of the first trial of each failure class", 3))
        for cls, (trial, text, xhtml) in trees.items():
            blocks.append(Paragraph(f"trial {trial} ({cls}):"))
            blocks.append(Html(xhtml, text))  # py_trees' HTML tree in report.html, its unicode tree elsewhere
    blocks.append(trials_table(rows))
    return blocks


def final_trees(rows: list[dict], resolved: dict) -> dict[str, tuple[int, str, str]]:
    """{failure class: (trial, py_trees' unicode tree, its xhtml tree)} for the first trial of each class: the
    tree of the trial's profile and configuration with the statuses its ``bt_path`` records
    (the same tree ``bt.json`` keeps from the run)."""
    out: dict[str, tuple[int, str, str]] = {}
    for r in sorted(rows, key=lambda r: r["trial"]):
        if r["status"] == "pass" or failure_class(r) in out or not r.get("bt_path"):
            continue
        try:
            out[failure_class(r)] = (r["trial"], *_tree_text(r, resolved))
        except (KeyError, ValueError, TypeError):
            continue
    return out


def _tree_text(r: dict, resolved: dict) -> tuple[str, str]:
    import py_trees
    from py_trees.common import Status

    from waiter_cli.campaigns.integration.params import IntegrationParams
    from waiter_cli.integration.leaves import Trial
    from waiter_cli.integration.tree import build

    p = IntegrationParams.model_validate(resolved["params"])
    conf = next(c for c in p.configurations if c.name == r.get("configuration"))
    root = build(Trial(None, p, conf, None, None, None, None), conf.go_to_tray_table, (0.0, 0.0, 0.0))
    steps = {}
    for part in str(r["bt_path"]).split(">"):
        name = re.sub(r"(x\d+)?!?$", "", part)
        steps[name] = Status.FAILURE if part.endswith("!") else Status.SUCCESS
    for node in root.iterate():
        if node.name in steps:
            node.status = steps[node.name]
            if node.parent is not None and isinstance(node.parent, py_trees.decorators.Decorator):
                node.parent.status = node.status
    root.status = Status.FAILURE
    return (py_trees.display.unicode_tree(root, show_status=True),
            py_trees.display.xhtml_tree(root, show_status=True))


def integration_summary(rows: list[dict]) -> dict:
    out = {}
    for conf in sorted({r.get("configuration", "?") for r in rows}):
        rs = [r for r in rows if r.get("configuration") == conf]
        out[conf] = {"pass": sum(r["status"] == "pass" for r in rs), "tests": len(rs),
                     "failures": dict(Counter(failure_class(r) for r in rs if r["status"] != "pass")),
                     "median_sim_per_wall": _med_max([num(r.get("sim_time_s")) / num(r.get("trial_wall_s"))
                                                      for r in rs if num(r.get("trial_wall_s"))])[0]}
    return {"by_configuration": out}


def integration_plots(rows: list[dict], out_dir: Path, resolved: dict, artifacts_dir: Path) -> list[Path]:
    """bt.json per kept trial, the first final tree per failure class, the map with the driven
    paths coloured by tray tilt, tilt and height over time with the phases, failures by BT node."""
    plt = pyplot()
    out_dir.mkdir(parents=True, exist_ok=True)
    loaded = {}
    for r in sorted(rows, key=lambda r: r["trial"]):
        f = artifacts_dir / f"trial_{r['trial']:04d}.npz"
        if f.is_file():
            with np.load(f, allow_pickle=False) as a:
                loaded[r["trial"]] = {k: a[k] for k in a.files}
    trees: dict = {}
    for r in sorted(rows, key=lambda r: r["trial"]):
        a = loaded.get(r["trial"])
        if a is None or "bt_json" not in a:
            continue
        bt = json.loads(bytes(a["bt_json"]).decode())
        d = artifacts_dir / f"trial_{r['trial']:04d}"
        d.mkdir(exist_ok=True)
        (d / "bt.json").write_text(json.dumps(bt, indent=1))
        if r["status"] != "pass" and failure_class(r) not in trees:
            trees[failure_class(r)] = {"trial": r["trial"], "tree": bt["tree"], "html": bt["tree_html"]}
    (out_dir / "bt_trees.json").write_text(json.dumps(trees, indent=1))
    paths = [_map_plot(plt, rows, loaded, resolved, out_dir), _tilt_plot(plt, rows, loaded, out_dir),
             _failures_plot(plt, rows, out_dir)]
    if any(r.get("guests") for r in rows):  # guests walked (issue 29's busy cafe): their tracks
        from waiter_cli.campaigns.navigation.guests_report import guest_tracks_plot

        paths.append(guest_tracks_plot(rows, out_dir, resolved, artifacts_dir))
    return [p for p in paths if p is not None]


def _map_plot(plt, rows, loaded, resolved, out_dir):
    from waiter_cli.config.outlines import shapes
    from waiter_cli.config.world import World

    fig, ax = plt.subplots(figsize=(5, 9))
    world = World.model_validate(resolved["world"]) if "world" in resolved else None
    if world is not None:
        (x0, x1), (y0, y1) = world.interior.x, world.interior.y
        ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], "k-", lw=1)
        for sh in shapes(world):  # each top as its outline, turned with its yaw
            ax.add_patch(plt.Polygon(sh.boundary(), closed=True, color="0.7"))
    sc = None
    for a in loaded.values():
        d = a.get("driven")
        if d is None or not len(d):
            continue
        free = ~np.isfinite(d[:, 2])
        ax.plot(d[free, 0], d[free, 1], ".", color="0.5", ms=1)
        sc = ax.scatter(d[~free, 0], d[~free, 1], c=d[~free, 2], s=2, cmap="viridis", vmin=0, vmax=3)
    if sc is not None:
        fig.colorbar(sc, ax=ax, label="tray tilt (deg)")
    ax.set_aspect("equal")
    ax.set_title("driven paths (grey: without the tray)")
    return save_figure(fig, out_dir / "paths.png")


def _tilt_plot(plt, rows, loaded, out_dir):
    if not loaded:
        return None
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    colours = {"pick": "tab:blue", "carry": "tab:orange", "place": "tab:green"}
    first = True
    confs = {r["trial"]: r.get("configuration") for r in rows}
    for trial, a in loaded.items():
        if "t" not in a or not len(a["t"]):
            continue
        label = f"trial {trial}" + (f" ({confs[trial]})" if confs.get(trial) else "")
        a1.plot(a["t"], a["tilt"], lw=0.8, label=label)
        a2.plot(a["t"], a["z"], lw=0.8, label=label)
        if first:
            for ph in colours:
                sel = a["t"][a["phase"] == ph]
                if len(sel):
                    for ax in (a1, a2):
                        ax.axvspan(sel.min(), sel.max(), color=colours[ph], alpha=0.15, label=ph if ax is a1 else None)
            first = False
    a1.set_ylabel("tray tilt (deg)")
    a2.set_ylabel("tray height (m)")
    a2.set_xlabel("trial time (simulated s)")
    handles, labels = a1.get_legend_handles_labels()
    if handles:  # the trials, then the phases
        order = sorted(range(len(labels)), key=lambda i: not labels[i].startswith("trial "))
        a1.legend([handles[i] for i in order], [labels[i] for i in order], loc="upper left",
                  bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
    return save_figure(fig, out_dir / "tilt_height.png")


def _failures_plot(plt, rows, out_dir):
    """Failed trials by BT node; none (and a stale file removed) when every trial passed."""
    c = Counter(r.get("failure_stage") or r["status"] for r in rows if r["status"] != "pass")
    if not c:
        (out_dir / "failures_by_node.png").unlink(missing_ok=True)
        return None
    fig, ax = plt.subplots(figsize=(6, 3))
    names = list(c)
    ax.barh(names, [c[n] for n in names])
    ax.set_xlabel("failed trials")
    ax.set_title("failures by behaviour-tree node")
    return save_figure(fig, out_dir / "failures_by_node.png")
