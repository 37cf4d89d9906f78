"""Recording a trial's motion (sim/recorder.py) and ``waiter replay`` (waiter_cli/replay/).

One real perception trial through the real runner; the replays run the real command in a
subprocess and are read back with imageio."""

from __future__ import annotations

import shutil
import subprocess
import sys

import numpy as np
import pytest

from waiter_cli.api import run_campaign


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("replay")
    res = run_campaign("perception", out, trials=1)
    return res.folder if hasattr(res, "folder") else out / "perception"


def _waiter(*args):
    return subprocess.run([sys.executable, "-m", "waiter_cli", *map(str, args)], capture_output=True, text=True,
                          timeout=120)


def test_kept_trial_saves_its_recording(folder):
    with np.load(folder / "artifacts" / "trial_0000.npz", allow_pickle=False) as a:
        assert "cloud" in a.files                      # the kind's own artifacts are still there
        t, pos, q = a["motion_t"], a["motion_pos"], a["motion_q"]
        bodies, stages = list(a["motion_bodies"]), list(a["motion_stages"][a["motion_stage"]])
    assert t[0] == 0.0 and np.allclose(np.diff(t), 0.05, atol=1e-6)     # 20 Hz of simulated time
    assert t[-1] > 0.5
    assert {"robot", "tray", "floor"} <= set(bodies)
    assert pos.shape == (len(t), len(bodies), 3) and q.shape[0] == len(t)
    assert np.ptp(q, axis=0).max() > 0.3               # the PTU tilts to look at the tray: joints recorded
    assert stages[0] == "" and stages[-1] == "perceive"
    tray = bodies.index("tray")
    assert abs(pos[-1, tray, 2] - pos[0, tray, 2]) < 0.01   # the tray stays on its table


def test_rows_identical_with_recording_on_and_off(folder):
    from waiter_cli.campaigns.loading import load_campaign
    from waiter_cli.runner.worker import quiet_fds, run_one

    resolved = load_campaign("perception", trials=1)
    with quiet_fds():
        on, arts_on = run_one(resolved, 0, record=True)
        off, arts_off = run_one(resolved, 0, record=False)
    assert "motion_t" in arts_on and not any(k.startswith("motion_") for k in arts_off)
    timing = {k for k in on if k.endswith("_s")}       # wall-clock timings differ run to run
    assert on.keys() == off.keys() and len(on) - len(timing) > 20
    for k in on.keys() - timing:
        assert repr(on[k]) == repr(off[k]), k
    assert on["left_err_3d_mm"] == off["left_err_3d_mm"]


def test_replay_writes_an_mp4_of_the_whole_trial(folder):
    import imageio.v2 as imageio
    import imageio_ffmpeg

    r = _waiter("replay", folder, "--trial", 0)
    clip = folder / "artifacts" / "trial_0000.mp4"
    assert r.returncode == 0, r.stderr
    assert f"wrote {clip}" in r.stdout
    with np.load(folder / "artifacts" / "trial_0000.npz", allow_pickle=False) as a:
        duration = float(a["motion_t"][-1])
    reader = imageio.get_reader(clip)
    try:
        assert abs(reader.count_frames() - duration * 20) <= 1
        assert reader.get_meta_data()["fps"] == 20 and reader.get_meta_data()["size"] == (480, 360)
        first, last = reader.get_data(0), reader.get_data(reader.count_frames() - 1)
    finally:
        reader.close()
    assert first.std() > 10                                               # a picture of the room
    assert np.abs(first[:22].astype(int) - last[:22]).mean() > 0.5           # the overlay's clock runs
    probe = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-i", str(clip)],
                           capture_output=True, text=True)
    assert "h264" in probe.stderr and "yuv420p" in probe.stderr


def test_replay_robot_view_at_another_rate(folder, tmp_path):
    import imageio.v2 as imageio

    out = tmp_path / "robot.mp4"
    r = _waiter("replay", folder, "--trial", 0, "--view", "robot", "--fps", 10, "--out", out)
    assert r.returncode == 0, r.stderr
    with np.load(folder / "artifacts" / "trial_0000.npz", allow_pickle=False) as a:
        duration = float(a["motion_t"][-1])
    reader = imageio.get_reader(out)
    try:
        n = reader.count_frames()
        assert abs(n - duration * 10) <= 1
        first, last = reader.get_data(0)[30:-40].astype(int), reader.get_data(n - 1)[30:-40]
    finally:
        reader.close()
    assert np.abs(first - last).mean() > 10   # the camera tilted down to the tray


def test_replay_one_line_errors(folder, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(folder, copy, ignore=shutil.ignore_patterns("*.mp4"))
    npz = copy / "artifacts" / "trial_0000.npz"
    with np.load(npz, allow_pickle=False) as a:
        kept = {k: a[k] for k in a.files if not k.startswith("motion_")}
    np.savez_compressed(npz, **kept)                   # the artifacts of a trial saved without a recording
    cases = [((copy, "--trial", 0), "trial 0 has no recording"),
             ((tmp_path / "nope", "--trial", 0), "no such results folder"),
             ((folder, "--trial", 7), "--trial 7: not in"),
             ((folder, "--trial", 0, "--view", "side"), "--view side: expected one of top, robot, orbit")]
    for args, text in cases:
        r = _waiter("replay", *args)
        assert r.returncode == 2, (args, r.stderr)
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: ") and text in lines[0], r.stderr
    npz.unlink()
    r = _waiter("replay", copy, "--trial", 0)
    assert r.returncode == 2 and "trial 0 has no recording" in r.stderr
