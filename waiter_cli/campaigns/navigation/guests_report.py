"""The ``navigation_guests`` report: outcomes and social-navigation metrics per configuration,
every trial, and a plot of the robot's and the guests' true tracks for one trial per
configuration (``plots/guest_tracks.png``)."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np

from waiter_cli.report.table import Block, Table, num

OUTCOMES = ("pass", "collision", "timeout", "refused", "fail")


def _f(rows, key) -> np.ndarray:
    vals = [r.get(key) for r in rows]
    out = np.array([v for v in vals if v is not None and v != ""], dtype=float)
    return out[np.isfinite(out)]


def _med(a):
    return float(np.median(a)) if len(a) else None


def guests_summary(rows: list[dict]) -> dict:
    """Per configuration: trials, outcome counts, pass rate, contacts with guests, median closest
    approach, mean intrusion time, mean stops, median time and path length."""
    out: dict = {}
    for name in dict.fromkeys(r.get("configuration", "?") for r in rows):
        rs = [r for r in rows if r.get("configuration", "?") == name]
        c = {"trials": len(rs), "guests": int(_f(rs, "guests").max()) if len(_f(rs, "guests")) else 0}
        c.update({o: sum(r.get("outcome") == o for r in rs) for o in OUTCOMES})
        c["pass_rate"] = round(sum(r["status"] == "pass" for r in rs) / len(rs), 3)
        c["guest_contacts"] = int(_f(rs, "guest_contacts").sum())
        c["min_guest_distance_m_median"] = _med(_f(rs, "min_guest_distance_m"))
        c["min_guest_distance_m_min"] = float(_f(rs, "min_guest_distance_m").min()) if len(
            _f(rs, "min_guest_distance_m")) else None
        c["intrusion_s_mean"] = float(_f(rs, "intrusion_s").mean()) if len(_f(rs, "intrusion_s")) else None
        c["stops_mean"] = float(_f(rs, "stops").mean()) if len(_f(rs, "stops")) else None
        c["nav_time_s_median"] = _med(_f(rs, "nav_time_s"))
        c["path_length_m_median"] = _med(_f(rs, "path_length_m"))
        out[name] = c
    return out


def guests_configurations(rows: list[dict], resolved: dict) -> Table:
    profile = resolved.get("campaign", {}).get("profile", "")
    body = [[name, c["guests"], c["trials"], *(c[o] for o in OUTCOMES), c["pass_rate"], c["guest_contacts"],
             num(c["min_guest_distance_m_median"]), num(c["min_guest_distance_m_min"]), num(c["intrusion_s_mean"]),
             num(c["stops_mean"]), num(c["nav_time_s_median"]), num(c["path_length_m_median"])]
            for name, c in guests_summary(rows).items()]
    head = ["configuration", "guests", "trials", *OUTCOMES, "pass rate", "guest contacts", "min dist median (m)",
            "min dist min (m)", "intrusion (s)", "stops", "time median (s)", "path median (m)"]
    return Table(head, body, f"Driving among guests (profile {profile}):", ["l"] + ["r"] * (len(head) - 1),
                 ["outcome as BARN: pass, collision (any contact), timeout (not reached in time, or gave up "
                  "blocked), refused (the global planner refused the goal; expected for 'goal too close to the "
                  "wall'), fail (other, e.g. localisation lost). min dist: closest approach of a guest's cylinder "
                  "to the robot's footprint (ground truth); intrusion: time with a guest within 0.45 m of it; "
                  "stops: the robot at rest >= 0.5 s on its way."],
                 digits=[None] * 8 + [2, None, 3, 3, 1, 1, 1, 2])


def guests_terminal(rows: list[dict], resolved: dict) -> Table:
    """The per-configuration table, narrow enough for a terminal."""
    body = [[name, c["trials"], c["pass"], c["collision"], c["timeout"], c["refused"], c["fail"], c["guest_contacts"],
             num(c["min_guest_distance_m_median"]), num(c["intrusion_s_mean"]), num(c["stops_mean"])]
            for name, c in guests_summary(rows).items()]
    return Table(["configuration", "n", "pass", "coll", "t/o", "ref", "fail", "contacts", "min d", "intr s", "stops"],
                 body, "Driving among guests (min d: median closest approach, m; intr s: mean time within 0.45 m):",
                 ["l"] + ["r"] * 10, digits=[None] * 8 + [2, 1, 1])


def guests_tables(rows: list[dict], resolved: dict) -> list[Block]:
    cols = ["trial", "configuration", "guests", "outcome", "status", "guest_contacts", "min_guest_distance_m",
            "intrusion_s", "stops", "waits", "nav_time_s", "path_length_m", "failure_stage", "failure_reason"]
    body = [[r.get(c, "") if c in ("trial", "configuration", "outcome", "status", "failure_stage", "failure_reason")
             else num(r.get(c)) for c in cols] for r in rows]
    trials = Table(cols, body, "Every trial:", ["r", "l"] + ["r"] * 11 + ["l"],
                   digits=[None] * 6 + [3, 1, None, None, 1, 2, None, None], fold=True)
    return [guests_configurations(rows, resolved), trials]


def _furniture(resolved: dict) -> list[np.ndarray]:
    """The walls and table tops of the campaign's world in the map frame (empty if unknown)."""
    try:
        from waiter_cli.campaigns.navigation.maps import load_nav_map
        from waiter_cli.config.outlines import top_outline
        from waiter_cli.config.resolve import load_world
        from waiter_cli.config.world import Table as WorldTable

        world = load_world(resolved["world"]["name"]) if "world" in resolved else load_world("cafe")
        frame = load_nav_map(resolved.get("params", {}).get("map", ""), world).frame
        (x0, x1), (y0, y1) = world.interior.x, world.interior.y
        out = [frame.points_to_map(np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]]))]
        out += [frame.points_to_map(top_outline(world, o.name).boundary()) for o in world.objects
                if isinstance(o, WorldTable)]
        return out
    except Exception:  # a plot without furniture rather than none
        return []


def guest_plots(rows: list[dict], out_dir: Path, resolved: dict, artifacts_dir: Path) -> list[Path]:
    """The paths plot of the navigation kinds, and the tracks of one trial per configuration."""
    from waiter_cli.campaigns.navigation.report import nav_plots

    written = nav_plots(rows, out_dir, resolved, artifacts_dir, scatter=False)
    tracks = guest_tracks_plot(rows, out_dir, resolved, artifacts_dir)
    return written + ([tracks] if tracks is not None else [])


def guest_tracks_plot(rows: list[dict], out_dir: Path, resolved: dict, artifacts_dir: Path) -> Path | None:
    """``guest_tracks.png``: the robot's and the guests' true tracks of the first kept trial of
    each configuration (artifacts ``guest_tracks``, ``robot_track``; None if there are none)."""
    from waiter_cli.report.figures import pyplot, save_figure

    d = Path(artifacts_dir)
    firsts: dict[str, tuple[dict, object]] = {}
    for r in rows:
        f = d / f"trial_{int(r['trial']):04d}.npz"
        name = r.get("configuration", "?")
        if name in firsts or not f.exists():
            continue
        a = np.load(f)
        if "guest_tracks" in a.files:
            firsts[name] = (r, a)
    if not firsts:
        return None
    plt = pyplot()
    outlines = _furniture(resolved)
    n = len(firsts)
    cols = min(n, 5)
    nrows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(nrows, cols, figsize=(3.6 * cols, 2.0 * nrows + 0.6), squeeze=False)
    cmap = plt.get_cmap("tab10")
    for ax, (name, (r, a)) in zip(axes.ravel(), firsts.items()):
        g, rob = a["guest_tracks"], a["robot_track"]
        for k in range(g.shape[1]):
            ax.plot(g[:, k, 0], g[:, k, 1], color=cmap(k % 10), lw=0.7, alpha=0.8)
            ax.plot(g[-1, k, 0], g[-1, k, 1], "o", color=cmap(k % 10), ms=4)
        if len(rob):
            ax.plot(rob[:, 0], rob[:, 1], color="black", lw=1.6)
            ax.plot(rob[0, 0], rob[0, 1], "ks", ms=4)
        if r.get("goal_x") not in (None, ""):
            ax.plot(r["goal_x"], r["goal_y"], "r*", ms=8)
        ax.set_aspect("equal")
        closest = num(r.get("min_guest_distance_m"))
        ax.set_title(f"{name}\ntrial {r['trial']}: {r.get('outcome') or r.get('status', '')}"
                     + (f", closest {closest:.2f} m" if closest is not None else ""), fontsize=7)
        for outline in outlines:
            ax.plot(*outline.T, color="tab:brown", lw=0.6)
        ax.tick_params(labelsize=6)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    fig.suptitle(textwrap.fill("robot (black) and guests' true tracks, map frame; dots: where the guests were at "
                               "the end", 60 * cols), fontsize=8)  # one panel: on two lines
    return save_figure(fig, Path(out_dir) / "guest_tracks.png")
