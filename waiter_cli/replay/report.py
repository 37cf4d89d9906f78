"""``waiter report DIR [--no-clips]``: the report with clips of recorded trials.

The report layer (:mod:`waiter_cli.report`) chooses the trials and embeds the clips; rendering
needs the replay layer above it, so it is passed down from here: :func:`render_clip` plays a
recording back (``waiter_cli.replay``) as a short MP4, at most ``MAX_SECONDS`` long (a longer
trial is sped up; the overlay's clock shows simulated time), its last frame held for
``HOLD_S`` so the outcome banner can be read.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

FPS = 10.0
MAX_SECONDS = 20.0
HOLD_S = 1.5
# the view per kind: the arms' work is seen circling the robot, driving from above the room
VIEWS = {"perception": "orbit", "manipulation": "orbit"}
DEFAULT_VIEW = "top"


def render_clip(folder: Path, trial: int, out: Path, view: str | None = None, fps: float = FPS,
                max_seconds: float = MAX_SECONDS, progress: Callable[[int, int], None] | None = None) -> int:
    """Write trial ``trial`` of results folder ``folder`` as a short H.264 MP4 ``out`` from ``view``
    (None: the kind's, ``VIEWS``); the frames written (``video.write_clip``)."""
    from waiter_cli.runner.worker import quiet_fds

    with quiet_fds():  # pybullet prints on import and connect
        from waiter_cli.replay.scene import load_trial
        from waiter_cli.replay.video import write_clip

        info = load_trial(folder, trial)
        return write_clip(info, out, view or VIEWS.get(info.kind, DEFAULT_VIEW), fps, progress,
                          max_seconds=max_seconds, hold_s=HOLD_S, quality=6)


def report(folder: Path, clips: bool = True) -> Path:
    """Write FOLDER's report; with ``clips``, render the missing clips first (a progress bar on stderr)."""
    import os

    from waiter_cli.report.clips import todo
    from waiter_cli.report.folders import find_campaigns
    from waiter_cli.report.markdown import write_report

    if not clips or not Path(folder).is_dir():
        return write_report(folder)
    campaigns = find_campaigns(Path(folder))
    pending = todo(campaigns)
    if not pending:
        return write_report(folder, render=lambda *a: None, campaigns=campaigns)
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    console = Console(file=os.fdopen(os.dup(2), "w", buffering=1), stderr=True)  # quiet_fds silences fd 2 itself
    with Progress(TextColumn("clips {task.fields[now]}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  console=console, transient=True) as bar:
        task = bar.add_task("clips", total=len(pending), now="")
        done = [0]

        def render(path: Path, trial: int, out: Path) -> None:
            bar.update(task, now=f"{path.name} trial {trial}")
            try:
                render_clip(path, trial, out)
            except Exception as exc:  # one clip that cannot be replayed does not stop the report
                first = (str(exc).strip().splitlines() or [""])[0]
                console.print(f"warning: {path}: trial {trial}: no clip ({type(exc).__name__}: {first})",
                              markup=False, highlight=False, soft_wrap=True)
            done[0] += 1
            bar.update(task, completed=done[0])

        return write_report(folder, render=render, campaigns=campaigns)
