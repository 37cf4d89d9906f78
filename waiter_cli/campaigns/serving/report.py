"""The serving campaign's tables and plots: per configuration the deliveries and the drinks
(spills, tipped cups, how far the cups slid on the tray, carry time), per order of a shift the
same, and the slosh angle against time of one trial (``plots/slosh.png``); the integration
kind's plots (paths, tilt, failures by BT node, every trial's ``bt.json``) beside them."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np

from waiter_cli.report.table import Block, Table, num


def _by_conf(rows):
    by = defaultdict(list)
    for r in rows:
        by[r.get("configuration", "?")].append(r)
    return by


def _sum(rs, k):
    return int(sum(num(r.get(k)) or 0 for r in rs))


def _max(rs, k):
    v = [num(r.get(k)) for r in rs if num(r.get(k)) is not None]
    return round(float(np.max(v)), 1) if v else None


def _median(rs, k):
    v = [num(r.get(k)) for r in rs if num(r.get(k)) is not None and np.isfinite(num(r.get(k)))]
    return round(float(np.median(v)), 1) if v else None


def serving_table(rows: list[dict], resolved: dict) -> Table:
    """Per configuration: tests, pass, orders delivered, spills, tipped cups, cup slide, carry time."""
    body = []
    for conf, rs in _by_conf(rows).items():
        orders = _sum(rs, "orders") if any("orders" in r for r in rs) else len(rs)
        delivered = _sum(rs, "orders_delivered") if any("orders" in r for r in rs) else \
            sum(r["status"] == "pass" or r.get("failure_stage") == "spill" for r in rs)
        body.append([conf, len(rs), sum(r["status"] == "pass" for r in rs), f"{delivered}/{orders}",
                     _sum(rs, "spills"), _sum(rs, "cups_tipped"), _max(rs, "cup_slide_max_mm"),
                     _max(rs, "slosh_max_deg"), _median(rs, "carry_time_s"), _median(rs, "acc_limit")])
    return Table(["configuration", "tests", "pass", "delivered", "spills", "cups tipped", "cup slide max (mm)",
                  "slosh max (deg)", "carry median (s)", "base acc (m/s^2)"], body,
                 "Serving: deliveries and drinks",
                 notes=["pass: delivered with no spill and no tipped cup; spills: events over all cups "
                        "(integration/spill.py, first-mode slosh model)"])


def orders_table(rows: list[dict]) -> Table | None:
    body = []
    for r in sorted(rows, key=lambda r: r["trial"]):
        for k in range(int(num(r.get("orders")) or 0)):
            g = lambda f: r.get(f"order_{k}_{f}")  # noqa: E731
            body.append([r["trial"], k, g("table"), "pass" if g("pass") else "fail", g("spills"), g("tipped"),
                         g("slide_mm"), g("carry_s"), g("reason") or ""])
    if not body:
        return None
    return Table(["trial", "order", "table", "result", "spills", "tipped", "cups moved (mm)", "carry (s)", "reason"],
                 body, "Shift: per order", fold=True)


def trials_table(rows: list[dict]) -> Table:
    cols = ["trial", "configuration", "status", "failure_stage", "spills", "cups_tipped", "cup_slide_max_mm",
            "slosh_max_deg", "spill_margin_min_mm", "carry_time_s", "sim_time_s"]
    return Table(cols, [[r.get(c) for c in cols] for r in sorted(rows, key=lambda r: r["trial"])], "Trials",
                 fold=True)


def serving_tables(rows: list[dict], resolved: dict) -> list[Block]:
    blocks: list[Block] = [serving_table(rows, resolved)]
    t = orders_table(rows)
    if t is not None:
        blocks.append(t)
    blocks.append(trials_table(rows))
    return blocks


def serving_summary(rows: list[dict]) -> dict:
    return {"by_configuration": {c: {"tests": len(rs), "pass": sum(r["status"] == "pass" for r in rs),
                                     "spills": _sum(rs, "spills"), "cups_tipped": _sum(rs, "cups_tipped"),
                                     "orders": _sum(rs, "orders"), "orders_delivered": _sum(rs, "orders_delivered")}
                                 for c, rs in _by_conf(rows).items()}}


def serving_plots(rows: list[dict], out_dir: Path, resolved: dict, artifacts_dir: Path) -> list[Path]:
    from waiter_cli.campaigns.integration.report import integration_plots
    from waiter_cli.report.figures import pyplot, save_figure

    paths = integration_plots(rows, out_dir, resolved, artifacts_dir)
    for r in sorted(rows, key=lambda r: r["trial"]):
        f = artifacts_dir / f"trial_{r['trial']:04d}.npz"
        if not f.is_file():
            continue
        with np.load(f, allow_pickle=False) as a:
            if "slosh_t" not in a.files:
                continue
            t, deg, margin = a["slosh_t"], a["slosh_deg"], a["slosh_margin_mm"]
        plt = pyplot()
        fig, (ax, bx) = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
        ax.plot(t, deg, lw=0.8)
        ax.set_ylabel("slosh angle (deg)\nlargest over cups")
        bx.plot(t, margin, lw=0.8, color="tab:red")
        bx.axhline(0.0, color="k", lw=0.6)
        bx.set_ylabel("surface below rim (mm)")
        bx.set_xlabel("simulated time (s)")
        ax.set_title(f"trial {r['trial']} ({r.get('configuration')}): the first tray's cups")
        paths.append(save_figure(fig, out_dir / "slosh.png"))
        break
    return paths
