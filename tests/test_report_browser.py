"""report.html in a real browser (issue 30): headless Chromium loads the page written by
``waiter report`` over a real one-trial campaign, and a small script (added to a copy of the page
beside it, so its relative paths resolve) reports once every image has decoded and every
<video> has its metadata (the H.264 clip's size and duration)."""

from __future__ import annotations

import re
import shutil
import subprocess

import pytest
import yaml

from waiter_cli.api import run_campaign

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="no chromium on PATH (.ci/run installs Debian's chromium)")

CHECK = """<script>
function check() {
  var imgs = Array.from(document.images), vids = Array.from(document.querySelectorAll('video'));
  var overview = document.querySelector('img[alt="overview: pass rates"]');
  var ok = overview && vids.length > 0 && imgs.every(i => i.complete && i.naturalWidth > 0)
           && vids.every(v => v.readyState >= 1);
  document.title = (ok ? 'LOADED' : 'WAITING') + ' images=' + imgs.filter(i => i.naturalWidth > 0).length + '/'
    + imgs.length + ' overview=' + (overview ? overview.naturalWidth : -1) + ' videos='
    + vids.map(v => v.readyState + ':' + v.videoWidth + 'x' + v.videoHeight + ':' + v.duration.toFixed(1)
                    + ':' + (v.error ? v.error.code : 0)).join(',');
  if (!ok) setTimeout(check, 100);
}
window.addEventListener('load', check);
</script>"""


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    root = tmp_path_factory.mktemp("browser")
    spec = root.parent / "lookaway1.yaml"  # the camera looks away: the trial fails, and is recorded
    spec.write_text(yaml.safe_dump({"name": "lookaway", "kind": "perception", "scenario": "cafe_thesis",
                                    "trials": 1, "seed": 2026, "params": {"ptu": {"pan": 1.4, "tilt": -0.7}}}))
    run_campaign(spec, root)
    from waiter_cli.replay.report import report

    report(root)
    check = root / "report_check.html"
    check.write_text((root / "report.html").read_text().replace("</body>", CHECK + "</body>"))
    return check


def test_chromium_loads_the_overview_figure_and_the_clip(page, tmp_path):
    r = subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                        "--disable-component-update", "--disable-sync", "--no-first-run", "--mute-audio",
                        f"--user-data-dir={tmp_path / 'profile'}", "--virtual-time-budget=10000", "--dump-dom",
                        page.as_uri()], capture_output=True, text=True, timeout=90)
    title = re.search(r"<title>([^<]*)</title>", r.stdout)
    assert title, f"no page dumped (exit {r.returncode}): {r.stderr[-1500:]}"
    assert title.group(1).startswith("LOADED"), title.group(1)
    images, overview, videos = re.fullmatch(r"LOADED images=(\S+) overview=(\d+) videos=(\S+)", title.group(1)).groups()
    assert int(overview) > 300                                   # the overview figure decoded
    for v in videos.split(","):                                  # every clip: metadata loaded, no error
        state, size, duration, error = v.split(":")
        assert int(state) >= 1 and size == "480x360" and float(duration) > 0.5 and error == "0", v
