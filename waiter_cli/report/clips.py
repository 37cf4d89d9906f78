"""The report's clips of recorded trials: which trials, where their MP4s are cached, and the blocks.

Per campaign: every failed (or erred) trial with a recording, up to ``CAP``, then one passing
trial per configuration. A trial is recorded when its ``artifacts/trial_NNNN.npz`` (a kept trial)
or ``artifacts/motion_NNNN.npz`` (a later one that did not pass) holds ``motion_t``
(``sim.recorder``); one without a recording is not clipped. The clip is cached as
``artifacts/trial_NNNN.mp4`` (the file ``waiter replay`` writes by default) and re-used while it
is newer than the recording. Rendering lives in a higher layer (``waiter_cli.replay``): the
caller passes ``render(folder, trial, out)``; without it only clips that exist are shown.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

from waiter_cli.report.folders import Campaign
from waiter_cli.report.table import Block, Paragraph, Video

CAP = 5  # failed trials clipped per campaign
Render = Callable[[Path, int, Path], None]


def recording(folder: Path, trial: int) -> Path:
    """Where trial ``trial``'s recording is: in a kept trial's ``artifacts/trial_NNNN.npz``, else
    (a later trial that did not pass) ``artifacts/motion_NNNN.npz``, which holds it alone."""
    kept = Path(folder) / "artifacts" / f"trial_{trial:04d}.npz"
    return kept if kept.exists() else kept.with_name(f"motion_{trial:04d}.npz")


def clip_path(folder: Path, trial: int) -> Path:
    return Path(folder) / "artifacts" / f"trial_{trial:04d}.mp4"


def recorded(folder: Path, trial: int) -> bool:
    """Whether the trial's artifacts hold a motion recording (reads only the npz's index)."""
    import zipfile

    npz = recording(folder, trial)
    try:
        with zipfile.ZipFile(npz) as z:
            return "motion_t.npy" in z.namelist()
    except (OSError, zipfile.BadZipFile):
        return False


def fresh(folder: Path, trial: int) -> bool:
    """The cached clip exists and is not older than the recording."""
    mp4, npz = clip_path(folder, trial), recording(folder, trial)
    return mp4.is_file() and mp4.stat().st_size > 0 and (not npz.exists() or mp4.stat().st_mtime >= npz.stat().st_mtime)


def _trial(r: dict) -> int | None:
    try:
        return int(r.get("trial", ""))
    except ValueError:
        return None


def chosen(c: Campaign, cap: int = CAP) -> list[tuple[int, str]]:
    """(trial, why) to clip: failed trials with a recording (at most ``cap``), then the first
    recorded passing trial of each configuration ("" for a kind without configurations)."""
    out: list[tuple[int, str]] = []
    passing: dict[str, int] = {}
    for r in c.rows:
        t = _trial(r)
        if t is None or not recorded(c.path, t):
            continue
        if r.get("status") != "pass":
            if sum(1 for _, why in out if why != "pass") < cap:
                stage, reason = r.get("failure_stage") or "", r.get("failure_reason") or ""
                out.append((t, f"{r.get('status')}: {stage}: {reason}" if stage or reason else str(r.get("status"))))
        else:
            passing.setdefault(r.get("configuration") or "", t)
    return out + [(t, "pass") for t in passing.values()]


def todo(campaigns: list[Campaign], cap: int = CAP) -> list[tuple[Campaign, int]]:
    """The clips still to render (chosen, without a fresh cached MP4)."""
    return [(c, t) for c in campaigns for t, _ in chosen(c, cap) if not fresh(c.path, t)]


def clip_blocks(c: Campaign, render: Render | None = None, cap: int = CAP) -> list[Block]:
    """A paragraph and one ``Video`` per chosen trial whose clip exists (rendered first with
    ``render`` when missing or stale); nothing when no trial of the folder is recorded."""
    rows = {_trial(r): r for r in c.rows}
    videos: list[Block] = []
    picks = chosen(c, cap)
    for t, why in picks:
        if render is not None and not fresh(c.path, t):
            render(c.path, t, clip_path(c.path, t))
        if not clip_path(c.path, t).is_file():
            continue
        conf = (rows.get(t) or {}).get("configuration")
        src = (c.rel / "artifacts" / clip_path(c.path, t).name).as_posix()
        videos.append(Video(src, f"Trial {t}{f' ({conf})' if conf else ''}, {why}."))
    missing = len(picks) - len(videos)
    later = [Paragraph(f"{missing} recorded trial{'s have' if missing != 1 else ' has'} no clip yet "
                       f"(`waiter report` renders the missing clips unless `--no-clips`; it warns of any it "
                       f"cannot).")] if missing else []
    if not videos:
        return later
    return [Paragraph(f"Clips of recorded trials (replayed from `artifacts/`, the failed ones up to {cap}, "
                      f"then one passing trial per configuration):"), *videos, *later]
