"""The workspace study's table and plot (rows of a manipulation campaign with ``params.workspace``).

Table: per configuration (tray) and table height, the placements, passes, ``reach``
outcomes (no stance and grasp pair: decided before any motion), the pass rate among the
placements not reported ``reach`` with its Wilson 95 % interval, and the other failures by
stage. Plot ``plots/workspace.png``: one panel per table height, each placement at its
offset on the table top (seen from above, the robot below), coloured by outcome.
"""

from __future__ import annotations

import re
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

from waiter_cli.report.figures import pyplot, save_figure
from waiter_cli.report.stats import wilson
from waiter_cli.report.table import Block, Heading, Paragraph, Table, num

REACH = "reach"
COLOURS = {"pass": "#2ca02c", REACH: "#7f7f7f"}
OTHER = ["#d62728", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#1f77b4"]


def is_workspace(rows: list[dict]) -> bool:
    return any("table_height_m" in r for r in rows)


def outcome(r: dict) -> str:
    return "pass" if r["status"] == "pass" else (r.get("failure_stage") or r["status"])


def _interval(k: int, n: int) -> str:
    if n == 0:
        return "-"
    lo, hi = wilson(k, n)
    return f"{100 * k / n:.0f} % [{100 * lo:.0f}, {100 * hi:.0f}]"


def workspace_table(rows: list[dict]) -> Table:
    groups: dict[tuple, list[dict]] = defaultdict(list)
    for r in rows:
        groups[(r.get("configuration", "?"), num(r.get("table_height_m")))].append(r)
    body = []
    for (conf, h), rs in sorted(groups.items(), key=lambda kv: (str(kv[0][0]), kv[0][1] or 0.0)):
        n = len(rs)
        reach = sum(outcome(r) == REACH for r in rs)
        npass = sum(r["status"] == "pass" for r in rs)
        others = Counter(outcome(r) for r in rs if outcome(r) not in ("pass", REACH))
        body.append([conf, h, n, npass, reach, _interval(reach, n), _interval(npass, n - reach),
                     ", ".join(f"{s} {c}" for s, c in others.most_common()) or None])
    return Table(
        columns=["configuration", "table height (m)", "placements", "pass", "reach", "reach share",
                 "pass among reachable (Wilson 95 %)", "other failures"],
        rows=body,
        caption="Workspace: tray placements over the table top, table heights and robot starts",
        align=list("lrrrrrrl"),
        notes=["reach = no base stance and grasp pair from which the whole sequence is feasible (decided by the "
               "arms' kinematics before any motion); its reason names what was out of reach"])


def _grouped(reason: str) -> str:
    """A reach reason with its numbers as N (heights, margins, fractions), to count alike ones."""
    return re.sub(r"(?<![A-Za-z\d.])\d+(\.\d+)?", "N", reason)


def reach_reasons(rows: list[dict]) -> Table | None:
    c = Counter((r.get("configuration", "?"), _grouped(r.get("failure_reason", ""))) for r in rows
                if outcome(r) == REACH)
    if not c:
        return None
    return Table(columns=["configuration", "why out of reach (numbers as N; each row has its own)", "placements"],
                 rows=[[conf, why, k] for (conf, why), k in c.most_common()],
                 caption="Placements reported reach, by reason", align=list("llr"))


def workspace_blocks(rows: list[dict]) -> list[Block]:
    out: list[Block] = [Heading("Workspace study", 3), workspace_table(rows)]
    t = reach_reasons(rows)
    if t is not None:
        out.append(t)
    out.append(Paragraph("Offsets are the tray centre from the centre of the table top: dx away from the robot, "
                         "dy to its left; the robot starts where a navigation stop would leave it "
                         "(start_distance_m from the table's edge, start_lateral_mm, start_yaw_deg)."))
    return out


def workspace_plot(rows: list[dict], out_dir: Path) -> Path | None:
    """``plots/workspace.png``: per table height, the placements coloured by outcome."""
    rows = [r for r in rows if num(r.get("table_height_m")) is not None]
    if not rows:
        return None
    heights = sorted({num(r["table_height_m"]) for r in rows})
    stages = sorted({outcome(r) for r in rows} - {"pass", REACH})
    colours = dict(COLOURS, **{s: OTHER[i % len(OTHER)] for i, s in enumerate(stages)})
    markers = {c: m for c, m in zip(sorted({r.get("configuration", "?") for r in rows}), "os^Dv")}
    plt = pyplot()
    fig, axes = plt.subplots(1, len(heights), figsize=(3.2 * len(heights) + 1.4, 3.6), squeeze=False, sharey=True)
    lim = max(80.0, max(max(abs(num(r.get("tray_dx_mm")) or 0), abs(num(r.get("tray_dy_mm")) or 0)) for r in rows))
    for ax, h in zip(axes[0], heights):
        sel = [r for r in rows if num(r["table_height_m"]) == h]
        for r in sel:
            dx, dy, yaw = (num(r.get(k)) or 0.0 for k in ("tray_dx_mm", "tray_dy_mm", "tray_yaw_deg"))
            x, y = -dy, dx  # seen from above with the robot at the bottom: its left is the plot's left
            ax.scatter([x], [y], c=colours[outcome(r)], marker=markers[r.get("configuration", "?")],
                       s=36, edgecolors="k", linewidths=0.4, zorder=3)
            a = np.radians(yaw)
            ax.plot([x - 9 * np.cos(a), x + 9 * np.cos(a)], [y - 9 * np.sin(a), y + 9 * np.sin(a)],
                    color=colours[outcome(r)], lw=0.8, zorder=2)
        n, k = len(sel), sum(r["status"] == "pass" for r in sel)
        ax.set_title(f"table {h:.2f} m: {k}/{n} pass", fontsize=9)
        ax.set_xlim(-1.15 * lim, 1.15 * lim)
        ax.set_ylim(-1.15 * lim, 1.15 * lim)
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.set_xlabel("tray offset to the robot's right (mm)")
    axes[0][0].set_ylabel("tray offset away from the robot (mm)")
    handles = [plt.Line2D([], [], ls="", marker="o", color=colours[o], label=o) for o in ["pass", REACH] + stages
               if any(outcome(r) == o for r in rows)]
    handles += [plt.Line2D([], [], ls="", marker=m, color="k", mfc="none", label=c) for c, m in markers.items()]
    axes[0][-1].legend(handles=handles, loc="center left", bbox_to_anchor=(1.02, 0.5), fontsize=8, frameon=False)
    out = Path(out_dir) / "workspace.png"
    fig.suptitle("Workspace: placements by outcome (line = tray's long axis)", fontsize=10)
    return save_figure(fig, out)


__all__ = ["is_workspace", "workspace_blocks", "workspace_plot", "workspace_table"]
