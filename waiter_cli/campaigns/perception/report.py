"""Table 5 and Figure 25 of the perception campaign (and the segmented-cloud picture)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from waiter_cli.campaigns.base import failed_trials
from waiter_cli.report.figures import pyplot, save_figure
from waiter_cli.report.table import Block, Paragraph, Table, num

AXES = ("x", "y", "z")
SIDES = ("left", "right")
TABLE5_COLUMNS = [f"{s}_{kind}_{a}" for s in SIDES for kind in ("actual", "computed") for a in AXES]
TRIAL_NOTE = "trial: the trial's index in trials.csv (from 0), as `waiter run trial FILE --trial N` takes it."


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


def perception_tables(rows: list[dict], resolved: dict) -> list[Block]:
    """Our Table 5, the 3D error summary, the thesis's Table 5 (thesis profile) and the failed trials."""
    header = ["trial"] + TABLE5_COLUMNS + ["left_err_3d_mm", "right_err_3d_mm", "status"]
    body = [[r["trial"], *(num(r.get(c)) for c in TABLE5_COLUMNS), num(r.get("left_err_3d_mm")),
             num(r.get("right_err_3d_mm")), r["status"]] for r in rows]
    doc: list[Block] = [Table(header, body, "Handle positions in base_footprint (m), as in the thesis's Table 5:",
                              digits=[None] + [4] * len(TABLE5_COLUMNS) + [1, 1, None], fold=True,
                              notes=[TRIAL_NOTE]),
                        error_summary(rows)]
    raw = np.array([r["n_raw"] for r in rows if isinstance(r.get("n_raw"), (int, float)) and r["n_raw"] >= 0], dtype=float)
    if len(raw):
        cam = resolved.get("scenario", {}).get("sensors", {}).get("camera", {})
        of = f" of {cam['width'] * cam['height']:,}" if "width" in cam and "height" in cam else ""
        doc.append(Paragraph(f"Valid depth pixels per cloud (n_raw): median {np.median(raw):,.0f}{of} "
                             f"(min {raw.min():,.0f}, max {raw.max():,.0f})."))
    if resolved["campaign"]["profile"] == "thesis":
        from waiter_cli.thesis import table

        thesis = [[int(r["test"]), *(num(r[c]) for c in TABLE5_COLUMNS)] for r in table("table5_perception")]
        doc.append(Table(["thesis test"] + TABLE5_COLUMNS, thesis,
                         "The thesis's own Table 5 (m), beside ours (its tests numbered 1..10, as the thesis does):",
                         digits=[None] + [4] * len(TABLE5_COLUMNS)))
    return doc + failed_trials(rows)


def error_summary(rows: list[dict]) -> Table:
    """Mean and max 3D error per handle, ours beside the thesis's."""
    thesis = _thesis_errors_mm()
    body = []
    for side in SIDES:
        e, t = _errors_mm(rows, side), thesis[side]
        body.append([side, f"{len(e)}/{len(rows)}", float(e.mean()) if len(e) else None,
                     float(e.max()) if len(e) else None, float(t.mean()), float(t.max())])
    return Table(["handle", "found", "mean", "max", "thesis mean", "thesis max"], body, "3D error per handle (mm):",
                 ["l"] + ["r"] * 5, digits=[None, None, 1, 1, 1, 1])


TERMINAL_ROWS = 40


def perception_terminal_table(rows: list[dict]) -> list[Block]:
    """Errors per trial and axis (mm), narrow enough for a terminal, and the error summary."""
    keys = [f"{s}_err_{a}_mm" for s in SIDES for a in AXES + ("3d",)]
    head = ["trial"] + [f"{s[0].upper()} {a}" for s in SIDES for a in AXES + ("3d",)] + ["status"]
    body = [[r["trial"], *(num(r.get(k)) for k in keys), r["status"]] for r in rows[:TERMINAL_ROWS]]
    notes = [f"... {len(rows) - TERMINAL_ROWS} more in table.md"] if len(rows) > TERMINAL_ROWS else []
    return [Table(head, body, "Computed - actual handle position (mm):", notes=notes,
                  digits=[None] + [1] * len(keys) + [None]),
            error_summary(rows)]


def perception_plots(rows: list[dict], out_dir: Path, artifacts_dir: Path) -> list[Path]:
    plt = pyplot()

    written = []
    trials = [r["trial"] for r in rows]  # as in trials.csv and `waiter run trial --trial N`
    fig, axs = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for ax, side in zip(axs, SIDES):
        for a, marker in zip(AXES, "os^"):
            ax.plot(trials, [r.get(f"{side}_err_{a}_mm", np.nan) for r in rows], marker=marker, label=f"{a} error")
        ax.plot(trials, [r.get(f"{side}_err_3d_mm", np.nan) for r in rows], "k--", lw=1, label="3D error")
        ax.axhline(0, color="grey", lw=0.5)
        ax.set_title(f"{side} handle")
        ax.set_xlabel("trial (as in trials.csv)")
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
    if axs[0].get_legend_handles_labels()[0]:  # a trial that found no tray has nothing to label
        axs[0].legend(loc="upper right", fontsize=7, markerscale=8)
    fig.suptitle(f"Segmented cloud, {npz.stem.replace('_', ' ')}")
    save_figure(fig, out)
    return out
