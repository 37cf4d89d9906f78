"""The ``waiter`` command line: parse, call, print; user mistakes exit 2 with one line."""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Optional

import typer

app = typer.Typer(help="Rebuild the robotic-waiter thesis test campaigns in PyBullet, and do them better.",
                  no_args_is_help=True, pretty_exceptions_enable=False, add_completion=False)
run_app = typer.Typer(help="Run a campaign, or one trial of it.", no_args_is_help=True)
app.add_typer(run_app, name="run")


def _err(msg: str, code: int = 2):
    typer.echo(f"error: {msg}", err=True)
    raise typer.Exit(code)


def guarded(fn):
    """Turn UserError into one line on stderr and exit code 2."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        from waiter_cli.errors import UserError

        try:
            return fn(*args, **kwargs)
        except UserError as exc:
            _err(str(exc), exc.exit_code)

    return wrapper


@run_app.command("campaign")
@guarded
def run_campaign_cmd(
    file: str = typer.Argument(..., help="campaign YAML: a path, or a name in campaigns/ (e.g. perception)"),
    out: Path = typer.Option(Path("results"), "--out", "-o", help="results root; the campaign writes OUT/<name>/"),
    trials: Optional[int] = typer.Option(None, "--trials", "-n", help="override the number of trials"),
    seed: Optional[int] = typer.Option(None, "--seed", help="override the campaign seed"),
    workers: Optional[int] = typer.Option(None, "--workers", "-w", min=1, help="worker processes [default: CPUs]"),
    profile: Optional[str] = typer.Option(None, "--profile", help="the kind's parameter profile (e.g. thesis)"),
    fresh: bool = typer.Option(False, "--fresh", help="discard earlier results of this campaign"),
):
    """Run every trial of a campaign (resuming a previous run), then write its table and plots."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, \
        TimeRemainingColumn

    from waiter_cli.campaigns.loading import load_campaign
    from waiter_cli.runner.driver import campaign_dir, run_campaign

    resolved = load_campaign(file, trials=trials, seed=seed, profile=profile)
    campaign_dir(out, resolved)  # validates --out before any work
    console = Console(stderr=True)
    counts = {"pass": 0, "fail": 0, "error": 0}
    progress = Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                        TextColumn("[green]{task.fields[p]} pass [yellow]{task.fields[f]} fail "
                                   "[red]{task.fields[e]} error"), TimeElapsedColumn(), TimeRemainingColumn(),
                        console=console)
    task = None

    def on_start(total: int, done: dict[str, int]):
        nonlocal task
        skipped = sum(done.values())
        if skipped:
            console.print(f"resuming: {skipped} of {total} trials already done")
        counts.update(done)
        task = progress.add_task(resolved.campaign.name, total=total, completed=skipped, p=counts["pass"],
                                 f=counts["fail"], e=counts["error"])

    def on_row(row: dict):
        counts[row["status"]] += 1
        progress.update(task, advance=1, p=counts["pass"], f=counts["fail"], e=counts["error"])

    with progress:
        info = run_campaign(resolved, out, workers=workers, fresh=fresh, on_start=on_start, on_row=on_row)
    summary = info.summary
    out_console = Console()
    from waiter_cli.campaigns.registry import get_kind
    from waiter_cli.report.render import to_terminal

    for block in to_terminal(get_kind(resolved.campaign.kind).terminal_table(info.rows, resolved.as_dict())):
        out_console.print(block, end="\n\n")
    out_console.print(f"{summary['pass']} pass, {summary['fail']} fail, {summary['error']} error "
                      f"of {info.total} trials ({info.skipped} resumed)")
    out_console.print(f"results: {info.out_dir}/ (trials.csv, summary.json, table.md, table.tex, tables.json, "
                      "plots/)")


@run_app.command("trial")
@guarded
def run_trial_cmd(
    file: str = typer.Argument(..., help="campaign YAML: a path or a name in campaigns/"),
    trial: int = typer.Option(..., "--trial", "-t", min=0, help="trial index (from 0)"),
    seed: Optional[int] = typer.Option(None, "--seed", help="override the campaign seed"),
    profile: Optional[str] = typer.Option(None, "--profile", help="the kind's parameter profile"),
    gui: bool = typer.Option(False, "--gui", help="open the PyBullet GUI (needs a display)"),
):
    """Re-run one trial exactly (same seed as in the campaign) and print its row."""
    import json
    import os

    from waiter_cli.campaigns.loading import load_campaign
    from waiter_cli.runner.worker import quiet_fds, run_one

    resolved = load_campaign(file, seed=seed, profile=profile)
    if gui and not os.environ.get("DISPLAY"):
        _err("--gui: no display here (DISPLAY is not set)")
    with quiet_fds(not gui):
        row, _ = run_one(resolved, trial, gui=gui)
    typer.echo(json.dumps(row, indent=2))


@app.command("map")
@guarded
def map_cmd(world: str = typer.Argument(..., help="world name or file (e.g. cafe)"),
            out: Path = typer.Option(Path("results/maps"), "--out", "-o", help="folder for WORLD.pgm/.yaml/.png"),
            seed: int = typer.Option(0, "--seed", help="seed of the LiDAR and odometry noise"),
            scenario: Optional[str] = typer.Option(None, "--scenario", help="scenario whose sensors/physics "
                                                   "to use (default: the world with default sensors)")):
    """Explore WORLD with the robot and build an occupancy map (ROS map_server files)."""
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from waiter_cli.config.resolve import load_scenario, load_world
    from waiter_cli.runner.worker import quiet_fds

    w = load_world(world)
    scen = None
    if scenario is not None:
        scen, _ = load_scenario(scenario, Path.cwd() / "x")
    if out.exists() and not out.is_dir():
        _err(f"--out {out}: exists and is not a folder")
    from waiter_cli.navigation.mapio import save_map
    from waiter_cli.navigation.mapping import build_map, plot_map

    console = Console(stderr=True)
    progress = Progress(TextColumn("[bold]mapping " + w.name), BarColumn(), TextColumn("{task.fields[what]}"),
                        TimeElapsedColumn(), console=console)
    with progress:
        task = progress.add_task("map", total=1.0, what="")
        with quiet_fds():
            res = build_map(w, scen, seed=seed,
                            progress=lambda f, txt: progress.update(task, completed=f, what=txt))
    out.mkdir(parents=True, exist_ok=True)
    pgm, yml = save_map(res.grid, out / w.name)
    png = out / f"{w.name}.png"
    plot_map(res, png)
    f, fo = res.f1, res.f1_observed
    typer.echo(f"map {w.name}: {res.grid.width} x {res.grid.height} cells at {res.grid.resolution} m, "
               f"{res.sim_s:.0f} s simulated, {res.reached}/{len(res.waypoints)} coverage waypoints reached")
    typer.echo(f"occupied cells vs ground truth (1-cell tolerance): precision {f.precision:.3f} recall "
               f"{f.recall:.3f} F1 {f.f1:.3f}; observed-only recall {fo.recall:.3f} F1 {fo.f1:.3f}")
    typer.echo(f"trajectory error (estimate vs ground truth): final {1000 * res.final_error_m:.1f} mm / "
               f"{res.final_yaw_error:.4f} rad, RMS {1000 * res.rms_error_m:.1f} mm, max {1000 * res.max_error_m:.1f} mm"
               f" (odometry alone: final {1000 * res.odom_final_error_m:.0f} mm)")
    typer.echo(f"wrote {pgm}, {yml}, {png}")


@app.command("report")
@guarded
def report_cmd(folder: Path = typer.Argument(Path("results"), help="folder holding campaign result folders")):
    """Collect every campaign under FOLDER into FOLDER/report.md."""
    from waiter_cli.report.markdown import write_report

    path = write_report(folder)
    typer.echo(f"report: {path}")


@app.command("validate")
@guarded
def validate_cmd(files: list[Path] = typer.Argument(..., help="campaign, scenario or world YAML files")):
    """Check YAML files (campaigns, scenarios, worlds) without running anything."""
    from waiter_cli.campaigns.loading import validate_any

    for f in files:
        what = validate_any(f)
        typer.echo(f"ok: {f} ({what})")


@app.command("list")
def list_cmd():
    """List the campaigns, scenarios, worlds, trays and robots waiter can find."""
    from waiter_cli.campaigns.registry import kind_names
    from waiter_cli.config.resolve import ROBOTS, available
    from waiter_cli.config.trays import tray_catalogue

    typer.echo("campaigns: " + ", ".join(available("campaigns")))
    typer.echo("kinds:     " + ", ".join(kind_names()))
    typer.echo("scenarios: " + ", ".join(available("scenarios")))
    typer.echo("worlds:    " + ", ".join(available("scenarios/worlds")))
    typer.echo("trays:     " + ", ".join(sorted(tray_catalogue())))
    typer.echo("robots:    " + ", ".join(ROBOTS))


@app.command("show")
@guarded
def show_cmd(scenario: str = typer.Argument(..., help="scenario name or file (e.g. cafe)"),
             out: Path = typer.Option(Path("scene.png"), "--out", "-o", help="PNG to write")):
    """Render the world and the robot (top view and the robot camera's view) to a PNG."""
    from waiter_cli.config.resolve import load_scenario
    from waiter_cli.runner.worker import quiet_fds
    from waiter_cli.sim.render import render_scene

    scen, world = load_scenario(scenario, Path.cwd() / "x")
    if out.exists() and out.is_dir():
        _err(f"--out {out}: is a folder, expected a PNG file path")
    with quiet_fds():
        render_scene(scen, world, out)
    typer.echo(f"wrote {out}")


def main():
    app()


if __name__ == "__main__":
    main()
