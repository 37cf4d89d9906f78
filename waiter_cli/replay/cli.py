"""The commands that render recorded trials (registered by ``waiter_cli.cli``): ``waiter replay
FOLDER --trial N`` (a trial as an MP4) and ``waiter report DIR`` (the report, with clips)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from waiter_cli.cli_errors import guarded


@guarded
def report_cmd(folder: Path = typer.Argument(Path("results"), help="folder holding campaign result folders"),
               no_clips: bool = typer.Option(False, "--no-clips", help="render no new clips (cached ones are shown)")):
    """Collect every campaign under FOLDER into FOLDER/report.md and report.html, with clips of recorded trials."""
    from waiter_cli.replay.report import report

    path = report(folder, clips=not no_clips)
    typer.echo(f"report: {path}")


@guarded
def replay_cmd(
    folder: Path = typer.Argument(..., help="a campaign's results folder (holding campaign.yaml and trials.csv)"),
    trial: int = typer.Option(..., "--trial", "-t", min=0, help="trial index (from 0)"),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="the MP4 to write "
                                       "(default FOLDER/artifacts/trial_NNNN.mp4)"),
    view: str = typer.Option("top", "--view", help="top (the whole room from above), robot (its camera), "
                             "orbit (circling the robot)"),
    fps: float = typer.Option(20.0, "--fps", help="frames per second of the clip (it plays in real time)"),
):
    """Play a recorded trial back (no physics) and write it as an MP4: trial, time, stage, outcome."""
    _replay(folder, trial, out, view, fps)


def _replay(folder: Path, trial: int, out: Optional[Path], view: str, fps: float) -> None:
    import os
    import time

    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from waiter_cli.errors import UserError
    from waiter_cli.replay.scene import load_trial
    from waiter_cli.replay.video import VIEWS, write_clip
    from waiter_cli.runner.worker import quiet_fds

    if view not in VIEWS:
        raise UserError(f"--view {view}: expected one of {', '.join(VIEWS)}")
    if not 1 <= fps <= 120:
        raise UserError(f"--fps {fps:g}: expected a number in [1, 120]")
    with quiet_fds():  # importing pybullet prints its build time
        info = load_trial(folder, trial)
    out = Path(out) if out is not None else Path(folder) / "artifacts" / f"trial_{trial:04d}.mp4"
    if out.is_dir():
        raise UserError(f"--out {out}: is a folder, expected an .mp4 file path")
    if out.suffix.lower() != ".mp4":
        raise UserError(f"--out {out}: expected a file name ending in .mp4")
    # the bar draws on a copy of stderr: quiet_fds silences fd 2 itself (PyBullet's prints)
    console = Console(file=os.fdopen(os.dup(2), "w"), stderr=True)
    t0 = time.perf_counter()
    with Progress(TextColumn(f"trial {trial} ({view})"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                  console=console, transient=True) as bar:
        task = bar.add_task("frames", total=None)
        with quiet_fds():
            n = write_clip(info, out, view, fps, lambda done, total: bar.update(task, completed=done, total=total))
    wall = time.perf_counter() - t0
    typer.echo(f"{n} frames, {info.motion.duration:.2f} s of trial at {fps:g} fps, rendered in {wall:.1f} s")
    typer.echo(f"wrote {out}")
