"""``waiter report`` shows the trials (issue 30): clips of recorded trials as <video>, the overview's
pass-rate figure, a sentence under each plot, and no empty failure plot. Real perception trials
through the real runner (one failing: the camera looks away; one passing), the real CLI and ffmpeg."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest
import yaml

from waiter_cli.api import run_campaign

LOOK_AWAY = {"name": "lookaway", "kind": "perception", "scenario": "cafe_thesis", "trials": 2, "seed": 2026,
             "keep_artifacts": 1, "params": {"ptu": {"pan": 1.4, "tilt": -0.7}}}  # no tray in view: both fail
# two passing trials, the first kept: the second passes beyond keep_artifacts, so it has no recording
PASSING = {"name": "perception", "kind": "perception", "scenario": "cafe_thesis", "trials": 2, "seed": 2026,
           "keep_artifacts": 1}


def _waiter(*args, timeout=180):
    return subprocess.run([sys.executable, "-m", "waiter_cli", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    root = tmp_path_factory.mktemp("results")
    spec = root.parent / "lookaway.yaml"
    spec.write_text(yaml.safe_dump(LOOK_AWAY))
    run_campaign(spec, root)
    passing = root.parent / "passing.yaml"
    passing.write_text(yaml.safe_dump(PASSING))
    run_campaign(passing, root)
    from waiter_cli.replay.report import report

    report(root)  # what `waiter report` runs; renders the clips
    return root


def test_failed_recorded_trial_gets_a_video_whose_file_exists(root):
    import imageio.v2 as imageio

    page, md = (root / "report.html").read_text(), (root / "report.md").read_text()
    videos = re.findall(r'<video controls muted preload="metadata" src="([^"]+)">', page)
    assert "lookaway/artifacts/trial_0000.mp4" in videos          # the failed, kept trial
    # a failed trial beyond keep_artifacts keeps its recording alone (motion_NNNN.npz), so it is clipped too
    assert (root / "lookaway/artifacts/motion_0001.npz").is_file()
    assert not (root / "lookaway/artifacts/trial_0001.npz").exists()
    assert "lookaway/artifacts/trial_0001.mp4" in videos
    assert "perception/artifacts/trial_0000.mp4" in videos        # one passing trial per configuration
    # the passing trial beyond keep_artifacts is not recorded, so not clipped
    assert not (root / "perception/artifacts/motion_0001.npz").exists()
    assert not any("perception/artifacts/trial_0001" in v for v in videos)
    assert "(lookaway/artifacts/trial_0000.mp4)" in md and "Trial 0, fail: perception:" in md
    for src in videos:
        reader = imageio.get_reader(root / src)
        try:
            assert reader.count_frames() > 10 and reader.get_meta_data()["size"] == (480, 360)
        finally:
            reader.close()


def test_report_reuses_the_clips_and_builds_fast(root):
    clip = root / "lookaway" / "artifacts" / "trial_0000.mp4"
    before = clip.stat().st_mtime_ns
    r = _waiter("report", root)
    assert r.returncode == 0, r.stderr
    assert clip.stat().st_mtime_ns == before      # cached, not rendered again (its speed: benchmarks/report.py)
    clip.unlink()
    r = _waiter("report", root, "--no-clips")
    assert r.returncode == 0 and not clip.exists()     # --no-clips renders nothing new ...
    assert "lookaway/artifacts/trial_0000.mp4" not in (root / "report.html").read_text()
    assert "no clip yet" in (root / "report.md").read_text()   # ... and says so


def test_overview_figure_exists_and_is_referenced(root):
    png = root / "report_overview.png"
    assert png.is_file() and png.stat().st_size > 5000
    md, page = (root / "report.md").read_text(), (root / "report.html").read_text()
    assert "![overview: pass rates](report_overview.png)" in md
    assert re.search(r'<img src="data:image/png;base64,[^"]+" alt="overview: pass rates">', page)
    assert "Wilson 95 % interval" in md


def test_plots_have_captions_in_words(root):
    md = (root / "report.md").read_text()
    assert "![variation](lookaway/plots/variation.png)" in md
    assert "*Fig. 25 redrawn: each handle's computed minus actual position" in md
    page = (root / "report.html").read_text()
    assert "<figcaption>Fig. 25 redrawn" in page and "<figcaption>variation</figcaption>" not in page


def _manipulation_folder(root, name, statuses):
    from waiter_cli.runner.outputs import write_outputs

    d = root / name
    d.mkdir(parents=True)
    rows = [{"trial": i, "seed": 1, "status": s, "failure_stage": "" if s == "pass" else "lift",
             "failure_reason": "" if s == "pass" else "tray slipped", "wall_s": 1.0, "configuration": "Tray1",
             "max_tilt_deg": 1.0, "lift_height_m": 0.05, "plan_s": 0.1, "plan_length_rad": 2.0, "align_s": 0.0}
            for i, s in enumerate(statuses)]
    resolved = {"campaign": {"name": name, "kind": "manipulation", "profile": "default", "seed": 1},
                "scenario": {"name": "cafe_thesis"}, "params": {"configurations": [{"name": "Tray1", "trials": 2}]}}
    (d / "campaign.yaml").write_text(yaml.safe_dump(resolved))
    write_outputs(d, resolved, rows, len(rows))
    return d


def test_no_failures_no_failure_plot_but_a_sentence(tmp_path):
    from waiter_cli.report.captions import NO_FAILURES
    from waiter_cli.report.markdown import write_report

    clean = _manipulation_folder(tmp_path, "clean", ["pass", "pass"])
    failing = _manipulation_folder(tmp_path, "failing", ["pass", "fail"])
    md = write_report(tmp_path).read_text()
    assert not (clean / "plots" / "failures.png").exists()
    assert (failing / "plots" / "failures.png").is_file()
    clean_part, failing_part = md.split("## failing")[0].split("## clean")[1], md.split("## failing")[1]
    assert NO_FAILURES in clean_part and "failures.png" not in clean_part
    assert NO_FAILURES not in failing_part
    assert "*The failed trials per configuration, stacked by the stage that failed.*" in failing_part
