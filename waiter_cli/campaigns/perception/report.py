"""Table 5 and Figure 25 of the perception campaign (and the segmented-cloud picture)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from waiter_cli.report.figures import pyplot, save_figure

AXES = ("x", "y", "z")
SIDES = ("left", "right")
TABLE5_COLUMNS = [f"{s}_{kind}_{a}" for s in SIDES for kind in ("actual", "computed") for a in AXES]


def _fmt(v, nd=4) -> str:
    if v is None:
        return "—"
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    return "—" if not np.isfinite(f) else f"{f:.{nd}f}"


def _errors_mm(rows: list[dict], side: str) -> np.ndarray:
    vals = [r.get(f"{side}_err_3d_mm", np.nan) for r in rows]
    vals = np.array([v for v in vals if v is not None], dtype=float)
    return vals[np.isfinite(vals)]


def _thesis_errors_mm() -> dict[str, np.ndarray]:
    from waiter_cli.thesis import table

    t5 = table("table5_perception")
    out = {}
    for side in SIDES:
        out[side] = np.array([1000 * np.sqrt(sum((float(r[f"{side}_computed_{a}"]) - float(r[f"{side}_actual_{a}"])) ** 2
                                                 for a in AXES)) for r in t5])
    return out


def perception_tables(rows: list[dict], resolved: dict) -> str:
    header = ["test"] + TABLE5_COLUMNS + ["left_err_3d_mm", "right_err_3d_mm", "status"]
    lines = ["Handle positions in base_footprint (m), as in the thesis's Table 5:", "",
             "| " + " | ".join(header) + " |", "|" + "---:|" * (len(header) - 1) + ":---|"]
    for r in rows:
        cells = [str(r["trial"] + 1)] + [_fmt(r.get(c)) for c in TABLE5_COLUMNS]
        cells += [_fmt(r.get("left_err_3d_mm"), 1), _fmt(r.get("right_err_3d_mm"), 1), r["status"]]
        lines.append("| " + " | ".join(cells) + " |")
    lines += [""] + error_summary(rows)
    if resolved["campaign"]["profile"] == "thesis":
        lines += ["", "The thesis's own Table 5 (m), beside ours:", "",
                  "| test | " + " | ".join(TABLE5_COLUMNS) + " |", "|" + "---:|" * (len(TABLE5_COLUMNS) + 1)]
        from waiter_cli.thesis import table

        for r in table("table5_perception"):
            lines.append(f"| {r['test']} | " + " | ".join(_fmt(r[c]) for c in TABLE5_COLUMNS) + " |")
    failures = [r for r in rows if r["status"] != "pass"]
    if failures:
        lines += ["", "Failed trials:", ""] + [f"- trial {r['trial']}: {r['failure_stage']}: {r['failure_reason']}"
                                               for r in failures]
    return "\n".join(lines) + "\n"


def error_summary(rows: list[dict]) -> list[str]:
    lines = ["3D error per handle (mm):", "", "| handle | found | mean | max | thesis mean | thesis max |",
             "|:---|---:|---:|---:|---:|---:|"]
    thesis = _thesis_errors_mm()
    for side in SIDES:
        e = _errors_mm(rows, side)
        t = thesis[side]
        mean = f"{e.mean():.1f}" if len(e) else "—"
        mx = f"{e.max():.1f}" if len(e) else "—"
        lines.append(f"| {side} | {len(e)}/{len(rows)} | {mean} | {mx} | {t.mean():.1f} | {t.max():.1f} |")
    return lines


def perception_terminal_table(rows: list[dict]) -> str:
    """Errors per trial and axis (mm), narrow enough for a terminal."""
    head = ["trial"] + [f"{s[0].upper()} {a}" for s in SIDES for a in AXES + ("3d",)] + ["status"]
    lines = ["Computed - actual handle position (mm):", "", "| " + " | ".join(head) + " |",
             "|" + "---:|" * (len(head) - 1) + ":---|"]
    for r in rows[:40]:
        cells = [str(r["trial"])] + [_fmt(r.get(f"{s}_err_{a}_mm"), 1) for s in SIDES for a in AXES + ("3d",)]
        lines.append("| " + " | ".join(cells + [r["status"]]) + " |")
    if len(rows) > 40:
        lines.append(f"| ... {len(rows) - 40} more in table.md | |")
    return "\n".join(lines + [""] + error_summary(rows)) + "\n"


def perception_plots(rows: list[dict], out_dir: Path, artifacts_dir: Path) -> list[Path]:
    plt = pyplot()

    written = []
    trials = [r["trial"] + 1 for r in rows]
    fig, axs = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for ax, side in zip(axs, SIDES):
        for a, marker in zip(AXES, "os^"):
            ax.plot(trials, [r.get(f"{side}_err_{a}_mm", np.nan) for r in rows], marker=marker, label=f"{a} error")
        ax.plot(trials, [r.get(f"{side}_err_3d_mm", np.nan) for r in rows], "k--", lw=1, label="3D error")
        ax.axhline(0, color="grey", lw=0.5)
        ax.set_title(f"{side} handle")
        ax.set_xlabel("trial")
        ax.grid(alpha=0.3)
    axs[0].set_ylabel("computed - actual (mm)")
    axs[1].legend(loc="best", fontsize=8)
    fig.suptitle("Variation of the computed handle positions (cf. thesis Fig. 25)")
    written.append(save_figure(fig, out_dir / "variation.png"))
    arts = sorted(Path(artifacts_dir).glob("trial_*.npz")) if Path(artifacts_dir).exists() else []
    if arts:
        written.append(_cloud_plot(arts[0], out_dir / "segmented_cloud.png", plt))
    return written


def _cloud_plot(npz: Path, out: Path, plt) -> Path:
    d = np.load(npz)
    fig, axs = plt.subplots(1, 2, figsize=(12, 5))
    views = (("top view", 1, 0, "y (m)", "x (m)"), ("side view (from the robot)", 1, 2, "y (m)", "z (m)"))
    for ax, (title, i, j, xl, yl) in zip(axs, views):
        if "cloud" in d:
            c = d["cloud"]
            ax.scatter(c[:, i], c[:, j], s=0.2, c="lightgrey", label="cloud (cropped view)")
        if "tray" in d:
            t = d["tray"]
            ax.scatter(t[:, i], t[:, j], s=0.5, c="tab:blue", label="tray cluster")
        for side, col in (("left", "tab:orange"), ("right", "tab:green")):
            if f"handle_{side}" in d and len(d[f"handle_{side}"]):
                h = d[f"handle_{side}"]
                ax.scatter(h[:, i], h[:, j], s=1.5, c=col, label=f"{side} handle points")
            if f"computed_{side}" in d:
                ax.plot(d[f"computed_{side}"][i], d[f"computed_{side}"][j], "rx", ms=10, mew=2)
            if f"actual_{side}" in d:
                ax.plot(d[f"actual_{side}"][i], d[f"actual_{side}"][j], "k+", ms=12, mew=1.5)
        if "tray" in d:
            t = d["tray"]
            lo, hi = t.min(axis=0) - 0.08, t.max(axis=0) + 0.08
            ax.set_xlim(hi[i], lo[i])  # y to the left, as the robot sees it
            ax.set_ylim(lo[j], hi[j])
        ax.set_aspect("equal")
        ax.set_title(f"{title}: x computed, + actual")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.grid(alpha=0.3)
    axs[0].legend(loc="upper right", fontsize=7, markerscale=8)
    fig.suptitle(f"Segmented cloud, {npz.stem.replace('_', ' ')}")
    save_figure(fig, out)
    return out
