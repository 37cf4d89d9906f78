"""Tables 7 and 8 of the navigation campaigns, their summaries and plots."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from waiter_cli.campaigns.base import failed_trials
from waiter_cli.report.figures import pyplot, save_figure
from waiter_cli.report.table import Block, Paragraph, Table, cell_text, num

T7_COLUMNS = ["goal_x", "goal_y", "goal_theta", "achieved_x", "achieved_y", "achieved_theta"]
TRIAL_NOTE = ("trial: the trial's index in trials.csv (from 0), as `waiter run trial FILE --trial N` takes it "
              "(the thesis numbers its tests 1..10).")


def _vals(rows, key, only_pass=False):
    out = [r.get(key) for r in rows if (r["status"] == "pass" or not only_pass)]
    out = np.array([v for v in out if v is not None and v != ""], dtype=float)
    return out[np.isfinite(out)]


def _profile(resolved) -> str:
    return resolved.get("campaign", {}).get("profile", "")


def table7(rows: list[dict], resolved: dict) -> list[Block]:
    """Our Table 7 (goal and achieved pose per trial), its summary and the failed trials."""
    head = ["trial"] + T7_COLUMNS + ["pos_error_mm", "map_error_mm", "nav_error_mm", "yaw_error_rad", "nav_time_s",
                                    "path_length_m", "collisions", "status"]
    body = [[r["trial"], *(num(r.get(c)) for c in T7_COLUMNS), num(r.get("pos_error_mm")),
             num(r.get("map_error_mm")), num(r.get("nav_error_mm")), num(r.get("yaw_error_rad")),
             num(r.get("nav_time_s")), num(r.get("path_length_m")), r.get("collisions"), r["status"]] for r in rows]
    caption = (f"Repeatability of one goal (map frame), achieved pose from the simulator's ground truth placed in "
               f"the map frame by the map frame's true pose in the world (thesis Table 7; profile "
               f"{_profile(resolved)}). pos_error_mm is the world-frame error, map registration included; "
               f"map_error_mm is the part due to the map (where its drawing puts the goal against where its frame "
               f"does), nav_error_mm the true pose against the map's drawing:")
    return [Table(head, body, caption, digits=[None] + [4] * len(T7_COLUMNS) + [1, 1, 1, 4, 1, 2, None, None],
                  fold=True, notes=[TRIAL_NOTE]),
            table7_paragraph(rows), *failed_trials(rows)]


def table7_paragraph(rows: list[dict]) -> Paragraph:
    """Reached / passed / collisions and the mean errors, beside the thesis's."""
    from waiter_cli.thesis import table

    s = table7_summary(rows)
    e = [1000 * np.hypot(float(r["achieved_x"]) - float(r["goal_x"]), float(r["achieved_y"]) - float(r["goal_y"]))
         for r in table("table7_navigation_repeatability")]
    f = {k: cell_text(s.get(k), 4 if k.startswith("yaw") else 1)
         for k in ("pos_error_mm_mean", "pos_error_mm_max", "yaw_error_rad_mean", "yaw_error_rad_max",
                   "map_error_mm_mean", "nav_error_mm_mean")}
    return Paragraph(f"Reached {s['reached']}/{s['trials']}, passed {s['pass']}/{s['trials']}, "
                     f"collisions {s['collisions']}. Position error in the world frame mean {f['pos_error_mm_mean']} mm "
                     f"(max {f['pos_error_mm_max']}; of it the map's registration {f['map_error_mm_mean']} mm, "
                     f"navigation against the map {f['nav_error_mm_mean']} mm), yaw error mean {f['yaw_error_rad_mean']} rad "
                     f"(max {f['yaw_error_rad_max']}); thesis: 44.6 mm (max 74 mm), ~0.011 rad. "
                     f"(The thesis's rows recomputed: mean {np.mean(e):.1f} mm, max {np.max(e):.1f} mm.)")


def table7_terminal(rows: list[dict], resolved: dict) -> list[Block]:
    """One screen: the achieved poses and errors (the full table is in table.md), the summary, the failures."""
    head = ["trial", "achieved_x", "achieved_y", "achieved_theta", "err_mm", "yaw_err", "time_s", "coll", "status"]
    keys = ["achieved_x", "achieved_y", "achieved_theta", "pos_error_mm", "yaw_error_rad", "nav_time_s"]
    body = [[r["trial"], *(num(r.get(k)) for k in keys), r.get("collisions"), r["status"]] for r in rows]
    return [Table(head, body, digits=[None, 4, 4, 4, 1, 4, 1, None, None]), table7_paragraph(rows),
            *failed_trials(rows)]


def table7_summary(rows: list[dict]) -> dict:
    out = {"trials": len(rows), "pass": sum(r["status"] == "pass" for r in rows),
           "reached": sum(bool(r.get("reached")) for r in rows),
           "collisions": int(sum(int(r.get("collisions") or 0) for r in rows))}
    reached = [r for r in rows if r.get("reached")]
    for k in ("pos_error_mm", "map_error_mm", "nav_error_mm", "yaw_error_rad", "loc_error_mm", "nav_time_s",
              "path_length_m"):
        v = _vals(reached, k)
        if len(v):
            out[f"{k}_mean"], out[f"{k}_max"] = float(np.mean(v)), float(np.max(v))
    speed = [float(r["nav_time_s"]) / float(r["drive_wall_s"]) for r in reached if float(r.get("drive_wall_s") or 0) > 0]
    if speed:  # simulated seconds per wall second (a timing: differs run to run)
        out["sim_per_wall_median"], out["sim_per_wall_min"] = float(np.median(speed)), float(np.min(speed))
    return out


def table8_summary(rows: list[dict]) -> dict:
    out: dict = {}
    for r in rows:
        c = out.setdefault(r.get("configuration", "?"), {"tests": 0, "reached": 0, "refused": 0, "failed": 0,
                                                          "as_expected": 0, "collisions": 0, "reasons": {}})
        c["tests"] += 1
        oc = r.get("outcome", "")
        c["reached"] += oc == "reached"
        c["refused"] += oc == "refused"
        c["as_expected"] += r["status"] == "pass"
        c["collisions"] += int(r.get("collisions") or 0)
        if r["status"] != "pass":
            c["failed"] += 1
            key = f"{r['failure_stage']}: {r['failure_reason']}"
            c["reasons"][key] = c["reasons"].get(key, 0) + 1
    return out


def table8_configurations(rows: list[dict], resolved: dict) -> Table:
    """Outcomes per configuration, beside the thesis's pass/fail."""
    from waiter_cli.thesis import table

    thesis = {r["configuration"]: r for r in table("table8_navigation_scenarios")}
    body = []
    for name, c in table8_summary(rows).items():
        t = thesis.get(name)
        body.append([name, c["tests"], c["reached"], c["refused"], c["collisions"], c["as_expected"],
                     f"{t['pass']}/{t['fail']}" if t else None,
                     "; ".join(f"{n}x {k}" for k, n in c["reasons"].items()) or None])
    return Table(["configuration", "tests", "reached", "refused", "collisions", "as expected", "thesis pass/fail",
                  "failure stage: reason"], body,
                 f"Navigation test configurations (thesis Table 8; profile {_profile(resolved)}):",
                 ["l"] + ["r"] * 6 + ["l"],
                 ["'as expected': the goal reached without contact, or (goal too close to the wall) the goal "
                  "refused by the global planner because it lies in the inflated zone, as the thesis requires "
                  "(the thesis lists that as 0 pass / 5 fail). 'refused': refused by the global planner."])


def table8(rows: list[dict], resolved: dict) -> list[Block]:
    """The configurations table and every trial."""
    body = [[r["trial"], r.get("configuration", ""), r.get("outcome", ""), r["status"], r.get("collisions", ""),
             num(r.get("pos_error_mm")), num(r.get("nav_time_s")), num(r.get("max_speed")), r["failure_stage"],
             r["failure_reason"] or r.get("refusal_reason", "")] for r in rows]
    trials = Table(["trial", "configuration", "outcome", "status", "collisions", "pos_error_mm", "nav_time_s",
                    "max_speed", "failure_stage", "failure_reason"], body,
                   "Every trial:", align=["r", "l", "l", "l", "r", "r", "r", "r", "l", "l"],
                   digits=[None] * 5 + [1, 1, 2, None, None], fold=True)
    return [table8_configurations(rows, resolved), trials]


def nav_plots(rows: list[dict], out_dir: Path, resolved: dict, artifacts_dir: Path, scatter: bool) -> list[Path]:
    plt = pyplot()

    from waiter_cli.campaigns.navigation.maps import load_nav_map
    from waiter_cli.config.resolve import load_world

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    world = load_world(resolved["world"]["name"]) if "world" in resolved else load_world("cafe")
    from waiter_cli.navigation.mapframe import MapFrame

    try:
        nav_map = load_nav_map(resolved.get("params", {}).get("map", ""), world)
        grid, frame = nav_map.grid, nav_map.frame
    except Exception:
        grid, frame = None, MapFrame()
    arts = {}
    d = Path(artifacts_dir)
    if d.exists():
        for f in sorted(d.glob("trial_*.npz")):
            arts[int(f.stem.split("_")[1])] = np.load(f)
    aspect = (grid.bounds[3] - grid.bounds[1]) / max(1e-6, grid.bounds[2] - grid.bounds[0]) if grid is not None else 1.8
    fig, ax = plt.subplots(figsize=(6, 11) if aspect >= 1 else (11, 6))
    if grid is not None:
        img = np.full(grid.data.shape, 0.6)
        img[grid.data == 0] = 1.0
        img[grid.data >= 65] = 0.0
        x0, y0, x1, y1 = grid.bounds
        ax.imshow(img, cmap="gray", origin="lower", extent=(x0, x1, y0, y1), vmin=0, vmax=1)
    from waiter_cli.config.outlines import top_outline
    from waiter_cli.config.world import Table

    for obj in world.objects:  # table tops are not in the LiDAR map: outline them (map frame, by the map frame's pose)
        if isinstance(obj, Table):
            ax.plot(*frame.points_to_map(top_outline(world, obj.name).boundary()).T, color="tab:brown", lw=0.6, ls=":")
    cmap = plt.get_cmap("tab10")
    for r in rows:
        a = arts.get(r["trial"])
        if a is None:
            continue
        col = cmap(r["trial"] % 10)
        if len(a["planned"]):
            ax.plot(*a["planned"][:, :2].T, color=col, lw=0.8, ls="--")
        if len(a["driven"]):
            ax.plot(*a["driven"][:, :2].T, color=col, lw=1.2, label=f"trial {r['trial']}")
            ax.plot(*a["driven"][0, :2], "o", color=col, mfc="none", ms=7)  # the start
        if r.get("configuration") is not None and len(a["driven"]) == 0:
            pass
    for r in rows:
        if r.get("goal_x") is not None:
            ax.plot(r["goal_x"], r["goal_y"], "r*", ms=7)
    keys = [plt.Line2D([], [], color="k", ls="--", lw=0.8, label="planned"),
            plt.Line2D([], [], color="k", lw=1.2, label="driven"),
            plt.Line2D([], [], color="k", marker="o", mfc="none", ls="", label="start"),
            plt.Line2D([], [], color="r", marker="*", ls="", label="goal")]
    trials = ax.get_legend_handles_labels()[0][:10]
    ax.legend(handles=keys + trials, loc="best", fontsize=7, framealpha=0.8)
    ax.set_title("map frame: map, planned (dashed) and driven (solid, ground truth) paths", fontsize=9)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    written.append(save_figure(fig, out_dir / "paths.png"))
    ok = [r for r in rows if r.get("achieved_x") is not None]  # error rows have no poses
    if scatter and ok:
        fig, ax = plt.subplots(figsize=(5, 5))
        gx, gy, gt = ok[0]["goal_x"], ok[0]["goal_y"], ok[0]["goal_theta"]
        dx = np.array([1000 * (r["achieved_x"] - gx) for r in ok])
        dy = np.array([1000 * (r["achieved_y"] - gy) for r in ok])
        th = np.array([r["achieved_theta"] for r in ok])
        ax.quiver(dx, dy, np.cos(th), np.sin(th), color="tab:blue", scale=12, width=0.006, label="ours")
        from waiter_cli.thesis import table

        t = table("table7_navigation_repeatability")
        tx = [1000 * (float(r["achieved_x"]) - float(r["goal_x"])) for r in t]
        ty = [1000 * (float(r["achieved_y"]) - float(r["goal_y"])) for r in t]
        ax.plot(tx, ty, "o", color="tab:gray", mfc="none", label="thesis (Table 7)")
        ax.plot(0, 0, "r+", ms=14, mew=2, label="goal")
        ax.quiver([0], [0], [np.cos(gt)], [np.sin(gt)], color="red", scale=12, width=0.004)
        lim = max(80.0, float(np.max(np.abs(np.r_[dx, dy, 0]))) * 1.2)
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.set_xlabel("x - goal x (mm)")
        ax.set_ylabel("y - goal y (mm)")
        ax.legend(fontsize=8)
        ax.set_title("achieved poses around the goal", fontsize=9)
        written.append(save_figure(fig, out_dir / "achieved_poses.png"))
    return written
