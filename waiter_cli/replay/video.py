"""Frames of a played-back trial, their text overlays, and the MP4 (H.264, yuv420p).

The views (``top``, ``robot``, ``orbit``) and the playback are ``sim.playback``'s. Frame
``f`` shows the last recorded sample at or before ``f / fps`` seconds, so a clip of a
recording of ``d`` seconds has ``floor(d * fps) + 1`` frames and plays in real time.
The overlay names the trial, the simulated time and the stage; the trial's outcome from
trials.csv (its failure stage and reason, or "pass") is shown over the last 2 s.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

VIEWS = ("top", "robot", "orbit")   # sim.playback.VIEWS (not imported here: it loads pybullet)
OUTCOME_S = 2.0      # the outcome banner is shown over the clip's last seconds


def frame_times(duration: float, fps: float) -> np.ndarray:
    return np.arange(int(math.floor(duration * fps + 1e-6)) + 1) / float(fps)


class Overlay:
    """Text drawn onto a frame (PIL)."""

    def __init__(self, trial: int, row: dict, duration: float):
        from PIL import ImageFont

        self.trial, self.duration = trial, duration
        status = row.get("status", "")
        stage, reason = row.get("failure_stage") or "", row.get("failure_reason") or ""
        self.outcome = f"{status}: {stage}: {reason}" if stage or reason else status
        self.failed = status != "pass"
        try:
            self.font = ImageFont.load_default(size=14)
            self.small = ImageFont.load_default(size=12)
        except TypeError:  # an old Pillow: the fixed bitmap font
            self.font = self.small = ImageFont.load_default()

    def draw(self, rgb: np.ndarray, t: float, stage: str) -> np.ndarray:
        from PIL import Image, ImageDraw

        img = Image.fromarray(rgb)
        d = ImageDraw.Draw(img, "RGBA")
        head = f"trial {self.trial}   t = {t:6.2f} s" + (f"   {stage}" if stage else "")
        d.rectangle([0, 0, img.width, 22], fill=(0, 0, 0, 150))
        d.text((6, 3), head, font=self.font, fill=(255, 255, 255, 255))
        if self.outcome and t >= self.duration - OUTCOME_S - 1e-9:
            lines = _wrap(self.outcome, 70)[:3]
            y0 = img.height - 18 * len(lines) - 6
            d.rectangle([0, y0, img.width, img.height], fill=(150, 0, 0, 180) if self.failed else (0, 110, 0, 170))
            for k, line in enumerate(lines):
                d.text((6, y0 + 3 + 18 * k), line, font=self.small, fill=(255, 255, 255, 255))
        return np.asarray(img)


def _wrap(text: str, width: int) -> list[str]:
    import textwrap

    return textwrap.wrap(text, width) or [""]


def clip_times(duration: float, fps: float, max_seconds: float | None = None) -> np.ndarray:
    """The simulated times of a clip's frames: every ``1 / fps`` s (the clip plays in real time),
    or, when that would run longer than ``max_seconds``, as many frames evenly spread (sped up)."""
    times = frame_times(duration, fps)
    if max_seconds is None or len(times) <= int(round(max_seconds * fps)) + 1:
        return times
    return np.linspace(0.0, duration, int(round(max_seconds * fps)) + 1)


def write_clip(info, out: Path, view: str = "top", fps: float = 20.0, progress=None,
               max_seconds: float | None = None, hold_s: float = 0.0, quality: int = 7) -> int:
    """Render ``info``'s recording (``scene.TrialInfo``) from ``view`` into ``out`` (through a
    ``.part`` file); the frame count. ``max_seconds``: a longer trial is sped up to that length
    (:func:`clip_times`; the overlay's clock shows simulated time); ``hold_s``: the last frame is
    held that long, so the outcome banner can be read. ``progress(done, total)`` after each
    rendered frame."""
    import imageio.v2 as imageio

    from waiter_cli.replay.scene import trial_scene
    from waiter_cli.sim.playback import Playback, ViewCamera

    m = info.motion
    times = clip_times(m.duration, fps, max_seconds)
    samples = np.clip(np.searchsorted(m.t, times + 1e-9, side="right") - 1, 0, len(m.t) - 1)
    held = int(round(hold_s * fps))
    pb = Playback(*trial_scene(info.campaign, info.trial), m)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.stem + ".part" + out.suffix)
    try:
        cam, overlay = ViewCamera(view, pb), Overlay(info.trial, info.row, m.duration)
        writer = imageio.get_writer(tmp, format="FFMPEG", fps=fps, codec="libx264", pixelformat="yuv420p",
                                    macro_block_size=8, quality=quality, ffmpeg_log_level="error")
        try:
            frame = None
            for f, (t, i) in enumerate(zip(times, samples)):
                pb.show(int(i))
                frame = overlay.draw(cam.render(float(t)), float(t), m.stage[i])
                writer.append_data(frame)
                if progress is not None:
                    progress(f + 1, len(times))
            for _ in range(held if frame is not None else 0):
                writer.append_data(frame)
        finally:
            writer.close()
        tmp.replace(out)
    finally:
        pb.close()
        tmp.unlink(missing_ok=True)
    return len(times) + (held if len(times) else 0)
