"""The ``waiter`` command line: parse, call, print; user mistakes exit 2 with one line."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from waiter_cli.cli_errors import err as _err
from waiter_cli.cli_errors import guarded, print_version

app = typer.Typer(help="Rebuild the robotic-waiter thesis test campaigns in PyBullet, and do them better.",
                  no_args_is_help=True, pretty_exceptions_enable=False, add_completion=False)
run_app = typer.Typer(help="Run a campaign, or one trial of it.", no_args_is_help=True)
app.add_typer(run_app, name="run")


@app.callback()
def _options(version: bool = typer.Option(False, "--version", callback=print_version, is_eager=True,
                                          help="print waiter's version and exit")):
    pass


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
    expect: list[str] = typer.Option([], "--expect", help="one more expectation, e.g. \"pass_rate >= 0.9\" "
                                     "(repeatable; added to the file's expect:)"),
    junit: Optional[Path] = typer.Option(None, "--junit", help="write a JUnit XML report here (for CI)"),
    backend: str = typer.Option("local", "--backend", help="where trials run: local (a process pool here) or "
                                "dask (a LocalCluster of --workers workers, or --scheduler's cluster)"),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="with --backend dask: a running Dask "
                                            "scheduler, tcp://HOST:PORT (default: env DASK_SCHEDULER_ADDRESS, "
                                            "else start a LocalCluster)"),
    dashboard: bool = typer.Option(False, "--dashboard", help="with --backend dask: serve the LocalCluster's "
                                   "dashboard (needs bokeh)"),
):
    """Run every trial of a campaign (resuming a previous run), then write its table and plots.
    A campaign with a sweep: runs every variant (all through one pool), then compares them.

    Exit code (a sweep: the worst of its variants'): 0 all trials finished and every expectation met, 1 an expectation not met,
    2 bad input, 3 a trial ended in error (and every expectation met), 130/143 interrupted."""
    from rich.console import Console

    from waiter_cli.campaigns.loading import load_campaign, load_sweep
    from waiter_cli.runner.driver import campaign_dir, run_campaign
    from waiter_cli.runner.progress import RunProgress
    from waiter_cli.runner.suite import conclude

    options = {"scheduler": scheduler, "dashboard": dashboard}
    sweep = load_sweep(file, trials=trials, seed=seed, profile=profile, expect=expect)
    for line in getattr(sweep, "warnings", ()):  # e.g. a coupled parameter swept alone
        typer.echo(line, err=True)
    if sweep is not None:
        return _run_sweep(sweep, out, workers, fresh, junit, backend, options)
    resolved = load_campaign(file, trials=trials, seed=seed, profile=profile, expect=expect)
    campaign_dir(out, resolved)  # validates --out before any work
    _check_junit_path(junit)
    with RunProgress() as bars:
        on_start, on_row = bars.campaign(resolved.campaign.name)
        info = run_campaign(resolved, out, workers=workers, fresh=fresh, on_start=on_start, on_row=on_row,
                            backend=backend, backend_options=options)
    checks, code = conclude(resolved, info)
    summary = info.summary
    out_console = Console()
    from waiter_cli.campaigns.registry import get_kind
    from waiter_cli.report.render import to_terminal

    for block in to_terminal(get_kind(resolved.campaign.kind).terminal_table(info.rows, resolved.as_dict())):
        out_console.print(block, end="\n\n")
    out_console.print(f"{summary['pass']} pass, {summary['fail']} fail, {summary['error']} error "
                      f"of {info.total} trials ({info.skipped} resumed)")
    _print_checks(out_console, checks)
    out_console.print(f"results: {info.out_dir}/ (trials.csv, summary.json, table.md, table.tex, tables.json, "
                      "plots/)")
    if junit is not None:
        from waiter_cli.runner.junit import campaign_report, write_junit

        out_console.print(f"junit: {write_junit(junit, [campaign_report(resolved.as_dict(), info.rows, checks)])}")
    _exit_with(code, summary)


def _run_sweep(loaded, out: Path, workers, fresh: bool, junit: Optional[Path], backend: str, options: dict):
    from rich.console import Console

    from waiter_cli.report.render import to_terminal
    from waiter_cli.runner.progress import RunProgress
    from waiter_cli.runner.sweep import run_sweep, sweep_code, sweep_dir

    sweep_dir(out, loaded)  # validates --out before any work
    _check_junit_path(junit)
    n = len(loaded.variants)
    with RunProgress(f"sweep {loaded.name}: {n} variants", loaded.total_trials) as bars:
        on_start, on_row = bars.variants([r.variant["variant"] for r in loaded.variants])
        outcomes, root, table = run_sweep(loaded, out, workers=workers, fresh=fresh, on_start=on_start,
                                          on_row=on_row, backend=backend, backend_options=options)
    console = Console()
    for block in to_terminal(table):
        console.print(block, end="\n\n")
    console.print(f"sweep {loaded.name}: {n} variants", markup=False, highlight=False)
    _print_outcomes(console, outcomes, label=lambda o: o.resolved.variant["variant"], wall=False)
    console.print(f"results: {root}/ (a folder per variant, sweep.json, comparison.md, plots/)", markup=False,
                  highlight=False)
    _finish(console, outcomes, junit, sweep_code(outcomes), "the sweep's variants",
            lambda o: o.resolved.variant["variant"])


def _finish(console, outcomes, junit: Optional[Path], code: int, what: str, label) -> None:
    """The end of a suite or sweep: the JUnit file, then exit with the worst code, naming who."""
    from waiter_cli.runner.suite import junit_reports

    if junit is not None:
        from waiter_cli.runner.junit import write_junit

        console.print(f"junit: {write_junit(junit, junit_reports(outcomes))}", markup=False, highlight=False)
    if code:
        typer.echo(f"exit {code}: the worst of {what} (" + ", ".join(
            f"{label(o)} {o.code}" for o in outcomes if o.code) + ")", err=True)
        raise typer.Exit(code)


def _print_outcomes(console, outcomes, label=lambda o: o.name, wall: bool = True) -> None:
    """One line per campaign of a suite or variant of a sweep, then the expectations of each."""
    width = max(len(label(o)) for o in outcomes)
    for o in outcomes:
        if o.info is None:
            console.print(f"  {label(o):{width}s}  could not run: {o.problem}", style="bold red", markup=False,
                          highlight=False, soft_wrap=True)
            continue
        s = o.info.summary
        met = f"expectations {sum(c.met for c in o.checks)}/{len(o.checks)} met" if o.checks else "no expectations"
        took = f"; {o.wall_s:.1f} s" if wall else ""  # a sweep's variants run at once: their resumed trials
        resumed = f" ({o.info.skipped} resumed)" if not wall and o.info.skipped else ""
        console.print(f"  {label(o):{width}s}  {s['pass']} pass, {s['fail']} fail, {s['error']} error of "
                      f"{o.info.total}{resumed}; {met}{took}; exit {o.code}",
                      markup=False, highlight=False, soft_wrap=True)
    for o in outcomes:
        if o.checks:
            console.print(f"{label(o)}:", markup=False, highlight=False)
            _print_checks(console, o.checks)


def _check_junit_path(junit: Optional[Path]) -> None:
    if junit is not None and junit.is_dir():
        _err(f"--junit {junit}: is a folder, expected a file path for the JUnit XML")


def _print_checks(console, checks) -> None:
    from waiter_cli.runner.expectations import lines

    for i, line in enumerate(lines(checks)):
        style = None if i == 0 else ("green" if checks[i - 1].met else "bold red")
        console.print(line, style=style, markup=False, highlight=False, soft_wrap=True)


def _exit_with(code: int, summary: dict) -> None:
    """Exit with ``code``, saying why on stderr when it is not 0."""
    from waiter_cli.runner.expectations import explain

    if code:
        typer.echo(explain(code, summary), err=True)
        raise typer.Exit(code)


@run_app.command("suite")
@guarded
def run_suite_cmd(
    file: str = typer.Argument(..., help="suite YAML: a path, or a name in suites/ (e.g. thesis, smoke)"),
    out: Path = typer.Option(Path("results"), "--out", "-o", help="results root; each campaign writes OUT/<name>/"),
    workers: Optional[int] = typer.Option(None, "--workers", "-w", min=1, help="worker processes [default: CPUs]"),
    junit: Optional[Path] = typer.Option(None, "--junit", help="write a JUnit XML report here (for CI)"),
    trials: Optional[int] = typer.Option(None, "--trials", "-n", help="override every campaign's trials"),
    fresh: bool = typer.Option(False, "--fresh", help="discard earlier results of the suite's campaigns"),
):
    """Run a suite's campaigns into one results root, then write OUT/report.md and report.html.

    Exit code: the worst of its campaigns' (2 > 1 > 3 > 0; see run campaign)."""
    from rich.console import Console

    from waiter_cli.runner.progress import RunProgress
    from waiter_cli.runner.suite import load_suite, run_suite, suite_code

    loaded = load_suite(file, trials=trials)
    _check_junit_path(junit)
    n = len(loaded.campaigns)
    with RunProgress(f"suite {loaded.suite.name}", loaded.total_trials) as bars:
        outcomes, _ = run_suite(loaded, out, workers=workers, fresh=fresh, junit=junit, report=False,
                                on_campaign=lambda i, r: bars.campaign(r.campaign.name, f"{i + 1}/{n}"))
    from waiter_cli.replay.report import report as write_report  # the report with its clips (rendered here)

    report = write_report(out) if any(o.info is not None for o in outcomes) else None
    console = Console()
    console.print(f"suite {loaded.suite.name}: {n} campaigns", markup=False, highlight=False)
    _print_outcomes(console, outcomes)
    if report is not None:
        console.print(f"report: {report}", markup=False, highlight=False)
    _finish(console, outcomes, junit, suite_code(outcomes), "the suite's campaigns", lambda o: o.name)


@run_app.command("trial")
@guarded
def run_trial_cmd(
    file: str = typer.Argument(..., help="campaign YAML: a path or a name in campaigns/"),
    trial: int = typer.Option(..., "--trial", "-t", min=0, help="trial index (from 0)"),
    seed: Optional[int] = typer.Option(None, "--seed", help="override the campaign seed"),
    profile: Optional[str] = typer.Option(None, "--profile", help="the kind's parameter profile"),
    variant: Optional[str] = typer.Option(None, "--variant", help="for a sweep: the variant, by its folder "
                                          "name (e.g. name=PRMstar,time_limit=1)"),
    gui: bool = typer.Option(False, "--gui", help="open the PyBullet GUI (needs a display)"),
):
    """Re-run one trial exactly (same seed as in the campaign) and print its row."""
    import json
    import os

    from waiter_cli.campaigns.loading import load_campaign
    from waiter_cli.runner.worker import quiet_fds, run_one

    resolved = load_campaign(file, seed=seed, profile=profile, variant=variant)
    if gui and not os.environ.get("DISPLAY"):
        _err("--gui: no display here (DISPLAY is not set)")
    with quiet_fds(not gui):
        row, _ = run_one(resolved, trial, gui=gui)
    typer.echo(json.dumps(row, indent=2))


@app.command("map")
@guarded
def map_cmd(world: str = typer.Argument(..., help="world name or file (e.g. cafe)"),
            out: Path = typer.Option(Path("results/maps"), "--out", "-o", help="folder for WORLD.pgm/.yaml/.png/.json"),
            seed: int = typer.Option(0, "--seed", help="seed of the LiDAR and odometry noise"),
            scenario: Optional[str] = typer.Option(None, "--scenario", help="scenario whose robot start, sensors "
                                                   "and physics to use (default: the scenario named like the "
                                                   "world, else the first one on it)"),
            budget: float = typer.Option(900.0, "--budget", help="simulated seconds the exploration may take")):
    """Explore WORLD from a scenario's start with frontier exploration and build an occupancy map in
    the start pose's frame (ROS map_server files), then score it against the world file. Exit 1 if
    reachable space was left unexplored."""
    import json

    import numpy as np
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from waiter_cli.config.resolve import load_scenario, load_world
    from waiter_cli.runner.worker import quiet_fds

    w = load_world(world)
    if not budget > 0:
        _err(f"--budget: expected a number > 0, got {budget}")
    scen = None
    if scenario is not None:
        scen, scen_world = load_scenario(scenario, Path.cwd() / "x")
        if scen_world.name != w.name:
            _err(f"--scenario {scenario}: world {scen_world.name!r}, expected {w.name!r}")
    if out.exists() and not out.is_dir():
        _err(f"--out {out}: exists and is not a folder")
    from waiter_cli.navigation.explore import ExploreParams
    from waiter_cli.navigation.mapio import save_map
    from waiter_cli.navigation.mapping import build_map, default_scenario, plot_map

    name = scenario or default_scenario(w)
    console = Console(stderr=True)
    progress = Progress(TextColumn("[bold]exploring " + w.name), BarColumn(), TextColumn("{task.fields[what]}"),
                        TimeElapsedColumn(), console=console)
    with progress:
        task = progress.add_task("map", total=1.0, what="")

        def show(frac, area, txt):
            progress.update(task, completed=min(1.0, frac), what=f"explored {area:.1f} m2, {txt}")

        with quiet_fds():
            res = build_map(w, scen, ExploreParams(budget_s=budget), seed=seed, progress=show, scenario_name=name)
    out.mkdir(parents=True, exist_ok=True)
    pgm, yml = save_map(res.grid, out / w.name)
    png, js = out / f"{w.name}.png", out / f"{w.name}.json"
    plot_map(res, png)
    summary = res.summary()
    js.write_text(json.dumps(summary, indent=2) + "\n")
    pts = out / f"{w.name}.points.npy"  # the surface points (map frame): the navigator's fine ICP reference
    np.save(pts, np.asarray(res.explored.points, dtype=np.float32).reshape(-1, 2))
    e, f1, reg = res.explored, summary["f1"], summary["registration"]
    typer.echo(f"map {w.name} from scenario {name} (start {res.start[0]:.2f}, {res.start[1]:.2f}, "
               f"{res.start[2]:.3f}): {res.grid.width} x {res.grid.height} cells at {res.grid.resolution} m in the "
               f"start pose's frame, {e.explored_m2:.1f} m2 explored, {e.sim_s:.0f} s simulated, {res.wall_s:.0f} s "
               f"wall, {len(e.goals)} frontier goals; {e.stop_reason}")
    typer.echo(f"registration map->world: best ({reg['best']['x']:.4f}, {reg['best']['y']:.4f}, "
               f"{reg['best']['yaw']:.5f}), from the true start ({reg['from_start']['x']:.4f}, "
               f"{reg['from_start']['y']:.4f}, {reg['from_start']['yaw']:.5f}), difference "
               f"{reg['difference']['translation_mm']:.1f} mm / {reg['difference']['yaw_deg']:.3f} deg")
    for which in ("best", "from_start"):
        f = f1[which]
        typer.echo(f"occupied cells vs ground truth ({which} registration, 1-cell tolerance): precision "
                   f"{f['precision']:.3f} recall {f['recall']:.3f} F1 {f['f1']:.3f}; visible-only F1 {f['f1_visible']:.3f}")
    te = summary["trajectory_error"]
    typer.echo(f"coverage of reachable free space {100 * res.coverage:.1f} % of {summary['coverage']['reachable_free_m2']:.1f}"
               f" m2; trajectory error (from the true start) RMS {te['from_start'].get('rms_mm', 0):.1f} mm, max "
               f"{te['from_start'].get('max_mm', 0):.1f} mm (odometry alone: final {te['odometry_only'].get('final_mm', 0):.0f} mm)"
               f"; collisions {e.collisions}")
    for f in summary["exploration"]["unreachable_frontiers"]:
        typer.echo(f"unreachable frontier at world ({f['world_x']:.2f}, {f['world_y']:.2f}) / map ({f['x']:.2f}, "
                   f"{f['y']:.2f}), {f['size_m']:.2f} m long")
    typer.echo(f"wrote {pgm}, {yml}, {png}, {js}, {pts}")
    if not res.complete:
        left = summary["exploration"]["reachable_frontiers_left"]
        typer.echo(f"incomplete: {len(left)} reachable frontier(s) left, coverage {100 * res.coverage:.1f} % of the "
                   f"reachable free space (< 98 %)" if left else
                   f"incomplete: coverage {100 * res.coverage:.1f} % of the reachable free space (< 98 %)", err=True)
        raise typer.Exit(1)


@app.command("validate")
@guarded
def validate_cmd(files: list[str] = typer.Argument(..., help="campaign, suite, scenario, world or map YAML "
                                                  "files, or names in campaigns/, suites/, scenarios/, scenarios/worlds/")):
    """Check YAML files (campaigns, suites, scenarios, worlds, maps) without running anything. A name
    stands for every campaign, suite, scenario and world of that name."""
    from waiter_cli.campaigns.loading import validate_any
    from waiter_cli.config.loader import read_yaml
    from waiter_cli.paths import is_file, named_files

    folders, paths = ("campaigns", "suites", "scenarios", "scenarios/worlds"), []
    for ref in files:  # every name resolves before anything is checked
        paths += [Path(ref)] if is_file(Path(ref)) else named_files(ref, folders) or \
            _err(f"{ref}: no such file" + ("" if len(Path(ref).parts) > 1 else ", nor a name in " +
                                           ", ".join(f"{d}/" for d in folders)))
    for f in paths:
        data, _ = read_yaml(f)
        if "campaigns" in data and "kind" not in data:  # a suite: every campaign loads with its overrides
            from waiter_cli.runner.suite import load_suite

            what = f"suite of {len(load_suite(str(f)).campaigns)} campaigns"
        else:
            what = validate_any(f)
        typer.echo(f"ok: {f} ({what})")


@app.command("list")
def list_cmd():
    """List the campaigns, scenarios, worlds, trays and robots waiter can find."""
    from waiter_cli.campaigns.registry import kind_names
    from waiter_cli.config.resolve import ROBOTS, available
    from waiter_cli.config.trays import tray_catalogue

    typer.echo("campaigns: " + ", ".join(available("campaigns")))
    typer.echo("suites:    " + ", ".join(available("suites")))
    typer.echo("kinds:     " + ", ".join(kind_names()))
    typer.echo("scenarios: " + ", ".join(available("scenarios")))
    typer.echo("worlds:    " + ", ".join(available("scenarios/worlds")))
    typer.echo("trays:     " + ", ".join(sorted(tray_catalogue())))
    typer.echo("robots:    " + ", ".join(ROBOTS))


@app.command("show")
@guarded
def show_cmd(scenario: str = typer.Argument(..., help="scenario name or file (e.g. cafe)"),
             out: Optional[Path] = typer.Option(None, "--out", "-o", help="PNG to write "
                                                "[default: results/show/<scenario>.png]")):
    """Render the world and the robot (top view and the robot camera's view) to a PNG."""
    from waiter_cli.config.resolve import load_scenario
    from waiter_cli.runner.worker import quiet_fds
    from waiter_cli.sim.render import render_scene

    scen, world = load_scenario(scenario, Path.cwd() / "x")
    out = Path("results", "show", f"{scen.name}.png") if out is None else out
    if out.exists() and out.is_dir() or any(p.exists() and not p.is_dir() for p in out.parents):
        _err(f"--out {out}: is a folder or inside a file, expected a PNG file path")
    out.parent.mkdir(parents=True, exist_ok=True)
    with quiet_fds():
        render_scene(scen, world, out)
    typer.echo(f"wrote {out}")


from waiter_cli.replay.cli import replay_cmd, report_cmd  # noqa: E402  (the commands that render clips)
app.command("report")(report_cmd)
app.command("replay")(replay_cmd)


def main():
    from waiter_cli.cli_errors import run

    run(app)


if __name__ == "__main__":
    main()
