"""Table 6 of the manipulation campaign, per-trial rows, summary and plots."""

from __future__ import annotations

from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

from waiter_cli.campaigns.manipulation.workspace_report import is_workspace, workspace_blocks, workspace_plot
from waiter_cli.report.figures import pyplot, save_figure
from waiter_cli.report.stats import rate_text
from waiter_cli.report.table import Block, Heading, Table, cell_text, num


def _thesis() -> dict[str, dict]:
    """The thesis's Table 6 (``thesis/table6_manipulation.csv``) by configuration."""
    from waiter_cli.thesis import configurations

    return configurations("table6_manipulation")


def _by_config(rows):
    out = defaultdict(list)
    for r in rows:
        out[r.get("configuration", "?")].append(r)
    return out


def _num(r, k) -> float:
    v = num(r.get(k))
    return np.nan if v is None else v


def _stat(values, fn) -> float | None:
    """``fn`` of the finite values, None if there are none."""
    a = np.array([v for v in values if np.isfinite(v)], dtype=float)
    return float(fn(a)) if len(a) else None


def _median_max(values) -> str:
    return f"{cell_text(_stat(values, np.median), 3)} / {cell_text(_stat(values, np.max), 3)}"


def table6(rows: list[dict], resolved: dict) -> Table:
    """Trials, passes and failures per configuration, the failures grouped by stage and reason."""
    body: list[list] = []
    thesis = _thesis()
    for conf, rs in _by_config(rows).items():
        n, npass = len(rs), sum(r["status"] == "pass" for r in rs)
        th = thesis.get(conf)
        head = [conf, n, npass, n - npass, rate_text(npass, n), rate_text(th["pass"], th["tests"]) if th else None]
        fails = Counter((r.get("failure_stage") or r["status"], _generic(r.get("failure_reason", "")))
                        for r in rs if r["status"] != "pass")
        if not fails:
            body.append(head + [None, 0])
        for i, ((stage, reason), c) in enumerate(fails.most_common()):
            body.append((head if i == 0 else [""] * len(head)) + [f"{stage}: {reason}", c])
    return Table(["configuration", "tests", "pass", "fail", "pass (Wilson 95 %)", "thesis pass (Wilson 95 %)",
                  "failure stage: reason", "count"], body, align=["l", "r", "r", "r", "r", "r", "l", "r"])


def _generic(reason: str) -> str:
    """The reason without its numbers, so like failures group together."""
    import re

    s = re.sub(r"\(.*?\)", "", reason or "")
    s = re.sub(r" at -?\d+(\.\d+)?% of the line", " part-way along the line", s)
    s = re.sub(r", fraction -?\d+(\.\d+)?", "", s)
    s = re.sub(r"tilted -?\d+(\.\d+)? deg", "tilted beyond the tolerance", s)
    s = re.sub(r"finger\d_link", "finger", s)
    s = re.sub(r"-?\d+(\.\d+)?", "#", s)
    return " ".join(s.replace(" :", ":").split())


def manipulation_tables(rows: list[dict], resolved: dict) -> list[Block]:
    """Table 6 (ours, then the thesis's), statistics per configuration and every trial."""
    from waiter_cli.thesis import table

    thesis = [[r["configuration"], int(r["tests"]), int(r["pass"]), int(r["fail"]), int(r["failure_count"]),
               r["failure_stage_reason"]] for r in table("table6_manipulation")]
    stats = []
    for conf, rs in _by_config(rows).items():
        tilt = [_num(r, "max_tilt_deg") for r in rs if r["status"] == "pass"]
        lift = [1000 * _num(r, "lift_height_m") for r in rs]
        wall = [_num(r, "wall_s") for r in rs]
        plan = [_num(r, "plan_s") for r in rs]
        length = [_num(r, "plan_length_rad") for r in rs]
        stats.append([conf, _median_max(tilt), _stat(lift, np.median), _stat(plan, np.median),
                      _stat(length, np.median), _median_max(wall)])
    trials = [[r["trial"], r.get("configuration", ""), r["status"], r.get("failure_stage", ""),
               r.get("failure_reason", ""), _num(r, "max_tilt_deg"), 1000 * _num(r, "lift_height_m"),
               _num(r, "plan_s"), _num(r, "plan_length_rad")] for r in rows]
    from waiter_cli.campaigns.failure_kinds import kinds_table

    return [Heading("Table 6 (simulated)", 2), table6(rows, resolved),
            Table(["configuration", "tests", "pass", "fail", "count", "failure stage/reason"], thesis,
                  "Thesis Table 6:"),
            Heading("Failure kinds: the thesis's and waiter's", 2), kinds_table(rows, _thesis()),
            Heading("Statistics per configuration", 2),
            Table(["configuration", "max tilt (pass) deg: median / max", "lift height mm (median)", "plan s (median)",
                   "path length rad (median)", "trial wall s (median / max)"], stats,
                  align=["l"] + ["r"] * 5, digits=[None, None, 3, 3, 3, None]),
            *alignment_blocks(rows), *(workspace_blocks(rows) if is_workspace(rows) else []),
            Heading("Trials", 2),
            Table(["trial", "configuration", "status", "failure stage", "failure reason", "max tilt deg", "lift mm",
                   "plan s", "path rad"], trials, "Every trial:", digits=[None] * 5 + [2, 1, 3, 2], fold=True)]


def alignment_blocks(rows: list[dict]) -> list[Block]:
    """How far the base moved to its stance and how well it got there (trials that aligned)."""
    moved = [r for r in rows if _num(r, "align_s") > 0]
    if not moved:
        return []
    body = []
    for conf, rs in _by_config(moved).items():
        body.append([conf, len(rs)] + [_median_max([abs(_num(r, k)) for r in rs]) for k in (
            "stance_dx_mm", "stance_dy_mm", "stance_dyaw_deg", "align_s", "true_residual_x_mm", "true_residual_y_mm",
            "true_residual_yaw_deg")])
    return [Heading("Alignment to the stance", 2),
            Table(["configuration", "aligned", "|dx| mm", "|dy| mm", "|dyaw| deg", "align s (simulated)",
                   "residual |x| mm", "residual |y| mm", "residual |yaw| deg"], body,
                  "Stance found from the perceived handles and driven to on the wheels (median / max):",
                  align=["l"] + ["r"] * 8,
                  notes=["residual: the base's true pose relative to the tray after aligning, minus the stance it "
                         "aimed at (ground truth, for scoring only)"])]


def manipulation_summary(rows: list[dict]) -> dict:
    out = {}
    for conf, rs in _by_config(rows).items():
        ok = [r for r in rs if r["status"] == "pass"]
        out[conf] = {"trials": len(rs), "pass": len(ok),
                     "failures": dict(Counter(r.get("failure_stage", "") for r in rs if r["status"] != "pass")),
                     "max_tilt_deg_pass": float(max([_num(r, "max_tilt_deg") for r in ok] or [np.nan])),
                     "plan_s_median": float(np.nanmedian([_num(r, "plan_s") for r in rs])) if rs else None}
    return out


def manipulation_plots(rows: list[dict], out_dir: Path, artifacts_dir: Path) -> list[Path]:
    plt = pyplot()

    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    files = sorted(Path(artifacts_dir).glob("trial_*.npz")) if artifacts_dir and Path(artifacts_dir).exists() else []
    if files:
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        for f in files[:6]:
            d = np.load(f, allow_pickle=False)
            if "t" not in d:
                continue
            a1.plot(d["t"], d["tilt"], label=f.stem)
            a2.plot(d["t"], 1000 * (d["z"] - d["z"][0]), label=f.stem)
        a1.set_ylabel("tray tilt (deg)")
        a2.set_ylabel("tray height change (mm)")
        a2.set_xlabel("simulated time (s)")
        a1.legend(fontsize=7)
        a1.set_title("Tray tilt and height over the pick and place")
        paths.append(save_figure(fig, out_dir / "tilt.png"))
    stages = sorted({r.get("failure_stage") or r["status"] for r in rows if r["status"] != "pass"})
    if stages:  # no failure, no plot (the report says so); a stale one is removed
        paths.append(_failures_plot(plt, rows, stages, out_dir))
    else:
        (out_dir / "failures.png").unlink(missing_ok=True)
    if is_workspace(rows):
        paths.append(workspace_plot(rows, out_dir))
    return paths


def _failures_plot(plt, rows: list[dict], stages: list[str], out_dir: Path) -> Path:
    """The failed trials per configuration, stacked by stage."""
    fig, ax = plt.subplots(figsize=(8, 4))
    confs = list(_by_config(rows))
    x = np.arange(len(confs))
    bottom = np.zeros(len(confs))
    for s in stages:
        vals = np.array([sum((r.get("failure_stage") or r["status"]) == s for r in _by_config(rows)[c] if r["status"] != "pass")
                         for c in confs], dtype=float)
        ax.bar(x, vals, bottom=bottom, label=s)
        bottom += vals
    ax.set_xticks(x, confs)
    ax.set_ylabel("failed trials")
    ax.set_title("Failures by stage")
    ax.legend()
    return save_figure(fig, out_dir / "failures.png")
