"""Parameter sweeps: the product and zip expansion and its names, bad sweep input as one line
naming the file and line, a selftest sweep through one pool (one folder and fingerprint per
variant, the rows of the same campaigns run alone), resume, Ctrl-C mid-sweep, the dask
backend, and the report's comparison."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import numpy as np
import pytest
import yaml

from helpers import cli, rows_without_timing as rows, selftest_yaml

from waiter_cli.config.sweep import parse_sweep, value_text

SWEEP_AXIS = "sweep:\n  params.fail_above: [0.3, 0.6, 0.9]\n"


def sweep_yaml(trials: int, log: Path, sleep: float) -> str:
    return selftest_yaml(trials, f"{{log_file: '{log}', sleep_s: {sleep}}}", extra=SWEEP_AXIS)
VARIANTS = ["fail_above=0.3", "fail_above=0.6", "fail_above=0.9"]


def executions(log: Path) -> list[tuple[str, int, int]]:
    """(campaign name, trial, worker pid) of every trial run (the selftest log_file)."""
    out = []
    for line in log.read_text().splitlines() if log.exists() else []:
        _, trial, pid, name = line.split()
        out.append((name, int(trial), int(pid)))
    return out


# ---------------------------------------------------------------- expansion and names
def test_the_product_and_zip_give_every_variant_in_order_with_readable_names():
    spec = parse_sweep({"params.planner.name": ["RRTConnect", "PRMstar", "BITstar"],
                        "params.planner.time_limit": [1.0, 3.0], "profile": ["default", "thesis"]}, "c.yaml", {})
    names = [p.name for p in spec.points()]
    assert len(names) == 12 == len(set(names)) and spec.size() == 12
    assert names[:3] == ["name=RRTConnect,time_limit=1,profile=default", "name=RRTConnect,time_limit=1,profile=thesis",
                         "name=RRTConnect,time_limit=3,profile=default"]
    assert names[-1] == "name=BITstar,time_limit=3,profile=thesis"

    spec = parse_sweep({"params.a.x": [1, 2, 3], "seed": [5, 6], "params.b.x": [0.5, 0.25, 1e-05],
                        "zip": ["params.a.x", "params.b.x"]}, "c.yaml", {})
    points = spec.points()
    assert [p.name for p in points] == ["a.x=1,seed=5,b.x=0.5", "a.x=1,seed=6,b.x=0.5", "a.x=2,seed=5,b.x=0.25",
                                        "a.x=2,seed=6,b.x=0.25", "a.x=3,seed=5,b.x=1e-05", "a.x=3,seed=6,b.x=1e-05"]
    assert {(p.values["params.a.x"], p.values["params.b.x"]) for p in points} == {(1, 0.5), (2, 0.25), (3, 1e-05)}

    spec = parse_sweep({"params.a": [1, 2], "params.b": [3, 4], "params.c": [5, 6], "params.d": [7, 8],
                        "zip": [["params.a", "params.b"], ["params.c", "params.d"]]}, "c.yaml", {})
    assert [p.name for p in spec.points()] == ["a=1,b=3,c=5,d=7", "a=1,b=3,c=6,d=8", "a=2,b=4,c=5,d=7",
                                               "a=2,b=4,c=6,d=8"]
    assert [value_text(v) for v in (True, None, "a b/c", [1, 2.5], {"name": "cafe_x"}, 2.0, -0.0)] == \
        ["true", "null", "a_b_c", "1+2.5", "cafe_x", "2", "-0"]
    assert value_text({"k": 1}).startswith("h") and len(value_text({"k": 1})) == 9


# ---------------------------------------------------------------- bad input
BASE = """\
name: st
kind: selftest
scenario: {world: cafe, tray: null}
trials: 2
sweep:
"""
BAD = {
    "unknown key": ("  params.fail_abve: [1, 2]\n", 6, "params.fail_abve: unknown key"),
    "empty list": ("  params.fail_above: []\n", 6, "sweep: params.fail_above: expected a non-empty list of values"),
    "not a list": ("  params.fail_above: 0.5\n", 6, "sweep: params.fail_above: expected a list of values, got float"),
    "zip lengths": ("  params.fail_above: [0.1, 0.2]\n  params.sleep_s: [0]\n"
                    "  zip: [params.fail_above, params.sleep_s]\n", 8,
                    "sweep: zip: keys that vary together need as many values each, got params.fail_above 2, "
                    "params.sleep_s 1"),
    "zip key not swept": ("  params.fail_above: [0.1, 0.2]\n  zip: [params.fail_above, seed]\n", 7,
                          "sweep: zip: seed is not a key of this sweep"),
    "trials": ("  trials: [1, 2]\n", 6, "sweep: trials: cannot be swept (sweepable: params"),
    "name": ("  name: [a, b]\n", 6, "sweep: name: cannot be swept"),
    "kind": ("  kind: [selftest]\n", 6, "sweep: kind: cannot be swept"),
    "no such field": ("  parms.fail_above: [1]\n", 6, "sweep: parms.fail_above: no campaign field 'parms'"),
    "bad value": ("  params.fail_above:\n    - 0.5\n    - abc\n", 8,
                  "params.fail_above: expected a valid number, unable to parse string as a number, got 'abc'"),
    "bad scenario value": ("  scenario.sensors.camera.noise.scale: [1, -2]\n", 6,
                           "scenario.sensors.camera.noise.scale: expected a number >= 0.0, got -2"),
    "bad profile": ("  profile: [default, nope]\n", 6, "profile: unknown profile 'nope' for kind selftest"),
    "twice": ("  seed: [1, 1]\n", 6, "sweep: seed: value 1 is listed twice"),
    "not a mapping": ("  - params.fail_above\n", 5, "sweep: expected a mapping of dotted keys to lists of values"),
}


@pytest.mark.parametrize("case", list(BAD), ids=list(BAD))
def test_bad_sweep_input_is_one_line_naming_the_file_and_line(write_yaml, tmp_path, case):
    text, line, message = BAD[case]
    f = write_yaml("c.yaml", BASE + text)
    for args in (["validate", f], ["run", "campaign", f, "--out", tmp_path / "r"]):
        res = cli(*args)
        errors = res.stderr.strip().splitlines()
        assert res.exit_code == 2 and len(errors) == 1, (args, res.output)
        assert errors[0].startswith(f"error: {f}:{line}: ") and message in errors[0], errors[0]
    assert not (tmp_path / "r").exists()  # nothing written


def test_a_misspelt_planner_key_names_the_sweep_line(write_yaml):
    f = write_yaml("m.yaml", "name: m\nkind: manipulation\nscenario: cafe_manipulation\ntrials: 1\n"
                             "sweep:\n  params.planer.name: [RRTConnect, PRMstar]\n")
    res = cli("validate", f)
    assert res.exit_code == 2 and res.stderr.strip() == f"error: {f}:6: params.planer: unknown key", res.output
    res = cli("run", "campaign", f, "--profile", "thesis")
    assert res.exit_code == 2 and "params.planer: unknown key" in res.stderr


# ---------------------------------------------------------------- a selftest sweep, run
@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    """The selftest sweep (3 variants x 4 trials) run with 2 workers: first 2 trials per
    variant, then all 4 (a resume); yields (its file, --out, the log after each run)."""
    d = tmp_path_factory.mktemp("sweep")
    log = d / "log.txt"
    f = d / "st.yaml"
    f.write_text(sweep_yaml(4, log, 0.05))
    logs = []
    for extra in (["--trials", "2"], []):
        res = cli("run", "campaign", f, "--out", d / "out", "--workers", "2", *extra)
        assert res.exit_code == 0, res.output
        logs.append(executions(log))
    return f, d / "out", logs, res


def test_a_sweep_runs_every_variant_through_one_pool_into_its_own_folder(swept, tmp_path):
    f, out, logs, res = swept
    root = out / "st"
    doc = json.loads((root / "sweep.json").read_text())
    assert [v["folder"] for v in doc["variants"]] == VARIANTS and doc["exit_code"] == 0
    assert doc["axes"] == [{"key": "params.fail_above", "name": "fail_above", "values": [0.3, 0.6, 0.9]}]
    fingerprints = set()
    for v in doc["variants"]:
        resolved = yaml.safe_load((root / v["folder"] / "campaign.yaml").read_text())
        assert resolved["params"]["fail_above"] == v["values"]["params.fail_above"]
        assert resolved["sweep"] == {"sweep": "st", "variant": v["folder"], "values": v["values"]}
        assert (v["trials"], v["pass"] + v["fail"] + v["error"]) == (4, 4)
        fingerprints.add(v["fingerprint"])
    assert len(fingerprints) == 3
    assert sorted(p.name for p in root.iterdir() if p.is_dir() and p.name != "plots") == VARIANTS
    # one pool: the first run's 6 trials (3 variants) on at most its 2 worker processes
    assert len(logs[0]) == 6 and len({pid for _, _, pid in logs[0]}) <= 2
    assert "3 variants" in res.output and "fail_above=0.9" in res.output and "pass [95 % CI, %]" in res.output

    # the same rows as each variant run alone as a campaign (non-timing columns)
    for v in VARIANTS:
        single = tmp_path / f"{v}.yaml"
        single.write_text(selftest_yaml(4, f"{{log_file: '{tmp_path / 'single.log'}', sleep_s: 0.05, "
                                        f"fail_above: {v.split('=')[1]}}}", name="single"))
        assert cli("run", "campaign", single, "--out", tmp_path / v, "--workers", "2").exit_code == 0
        assert rows(root / v / "trials.csv") == rows(tmp_path / v / "single" / "trials.csv")
    statuses = [[r["status"] for r in rows(root / v / "trials.csv")] for v in VARIANTS]
    assert statuses[0] != statuses[2]  # the swept value changed what trials do

    # one trial of one variant, again: its row (the variant named with its pairs in any order)
    res = cli("run", "trial", f, "--trial", "3", "--variant", "fail_above=0.6")
    row = json.loads(res.stdout)
    assert res.exit_code == 0 and {k: str(v) for k, v in row.items() if not k.endswith("_s")} == \
        rows(root / "fail_above=0.6" / "trials.csv")[3]
    res = cli("run", "trial", f, "--trial", "0")
    assert res.exit_code == 2 and "a sweep of 3 variants" in res.stderr and "--variant" in res.stderr
    # a single campaign is refused where a sweep of its name is, before anything runs
    plain = tmp_path / "plain.yaml"
    plain.write_text(f.read_text().split("sweep:")[0])
    res = cli("run", "campaign", plain, "--out", out)
    assert res.exit_code == 2 and "holds the variants of a sweep" in res.stderr


def test_a_resumed_sweep_runs_only_the_missing_trials_of_every_variant(swept):
    f, out, logs, _ = swept
    first, second = logs
    assert sorted((n, t) for n, t, _ in first) == [(f"st/{v}", t) for v in VARIANTS for t in (0, 1)]
    assert sorted((n, t) for n, t, _ in second[len(first):]) == [(f"st/{v}", t) for v in VARIANTS for t in (2, 3)]
    before = executions(f.parent / "log.txt")
    res = cli("run", "campaign", f, "--out", out, "--workers", "2")
    assert res.exit_code == 0 and "resuming: 12 of 12 trials already done (3 of 3 variants complete)" in res.stderr
    assert executions(f.parent / "log.txt") == before  # nothing ran again


def test_the_python_api_runs_a_sweep_and_reads_every_variant_back(swept):
    from waiter_cli import run_sweep

    f, out, _, _ = swept
    before = executions(f.parent / "log.txt")
    res = run_sweep(f, out, workers=2)  # everything done already: resumed, nothing runs
    assert list(res) == VARIANTS and executions(f.parent / "log.txt") == before
    assert [len(r.rows) for r in res.values()] == [4, 4, 4] and {r.exit_code for r in res.values()} == {0}
    assert res["fail_above=0.9"].campaign["params"]["fail_above"] == 0.9


def test_the_sweep_report_compares_the_variants(swept):
    _, out, _, _ = swept
    root = out / "st"
    assert "fail_above=0.6" in (root / "comparison.md").read_text()  # written by the run
    res = cli("report", root)
    assert res.exit_code == 0, res.output
    md = (root / "report.md").read_text()
    sweeps = md.split("\n# Sweeps\n")[1]
    assert "| variant | fail_above | trials | pass [95 % CI] | error | median draw_a | median draw_b |" in sweeps
    assert "| [fail_above=0.9](fail_above=0.9/) | 0.9 | 4 |" in sweeps
    for png in ("pass_rate.png", "metrics.png"):
        assert (root / "plots" / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"](plots/{png})" in sweeps
    assert "### st/fail_above=0.3" in sweeps  # each variant's own section follows
    assert "No thesis table was run." in md.split("\n# Sweeps\n")[0]  # variants are not the thesis's campaigns


def test_expectations_are_judged_per_variant_and_the_sweep_exits_with_the_worst(swept):
    f, out, _, _ = swept
    res = cli("run", "campaign", f, "--out", out, "--expect", "pass_rate >= 0.75")  # all done: judged only
    passed = [sum(r["status"] == "pass" for r in rows(out / "st" / v / "trials.csv")) / 4 for v in VARIANTS]
    codes = [1 if p < 0.75 else 0 for p in passed]
    assert set(codes) == {0, 1} and res.exit_code == 1, (passed, res.output)
    assert "exit 1: the worst of the sweep's variants" in res.stderr
    for v, code in zip(VARIANTS, codes):
        summary = json.loads((out / "st" / v / "summary.json").read_text())
        assert summary["exit_code"] == code and summary["expectations"][0]["met"] == (code == 0)
    doc = json.loads((out / "st" / "sweep.json").read_text())
    assert [e["exit_code"] for e in doc["variants"]] == codes and doc["exit_code"] == 1


def test_the_dask_backend_runs_a_sweep_with_the_same_rows(swept, tmp_path):
    f, out, _, _ = swept
    res = cli("run", "campaign", f, "--out", tmp_path, "--backend", "dask", "--workers", "2")
    assert res.exit_code == 0, res.output
    for v in VARIANTS:
        assert rows(tmp_path / "st" / v / "trials.csv") == rows(out / "st" / v / "trials.csv")


# ---------------------------------------------------------------- Ctrl-C mid-sweep
@pytest.mark.skipif(not Path("/proc/self/environ").exists(), reason="needs /proc")
def test_ctrl_c_mid_sweep_keeps_every_variants_rows_and_resumes(tmp_path):
    from test_interrupt import MESSAGE, _no_process_left, _rows

    log = tmp_path / "log.txt"
    f = tmp_path / "st.yaml"
    f.write_text(sweep_yaml(3, log, 0.8))
    dbs = [tmp_path / "out" / "st" / v / "trials.db" for v in VARIANTS]
    cmd = [sys.executable, "-m", "waiter_cli.cli", "run", "campaign", str(f), "--out", str(tmp_path / "out"),
           "--workers", "2"]
    mark = uuid.uuid4().hex
    with open(tmp_path / "stderr.txt", "w") as err:
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err, env={**os.environ, "WAITER_TEST_MARK": mark},
                                start_new_session=True)
        try:
            deadline = time.time() + 90
            while sum(len(_rows(db)) for db in dbs) < 4 and time.time() < deadline and proc.poll() is None:
                time.sleep(0.05)
            os.killpg(proc.pid, signal.SIGINT)  # as Ctrl-C: the whole group
            t0 = time.time()
            code = proc.wait(timeout=10)
            took = time.time() - t0
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
    stderr = (tmp_path / "stderr.txt").read_text()
    assert code == 130 and took < 3.0, (code, took, stderr)
    saved = [[r["trial"] for r in _rows(db)] for db in dbs]
    assert sum(map(len, saved)) >= 4 and sum(map(len, saved)) < 9 and saved[0] == [0, 1, 2] and saved[1], saved
    msg = MESSAGE.search(stderr)
    assert msg and (int(msg.group(1)), int(msg.group(2))) == (sum(map(len, saved)), 9), stderr
    assert "Traceback" not in stderr and _no_process_left(mark) == []
    for v, kept in zip(VARIANTS, saved):  # every variant's folder shows its rows so far
        assert [int(r["trial"]) for r in rows(tmp_path / "out" / "st" / v / "trials.csv")] == kept

    before = len(executions(log))
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    again = sorted((n, t) for n, t, _ in executions(log)[before:])
    assert again == sorted((f"st/{v}", t) for v, kept in zip(VARIANTS, saved) for t in range(3) if t not in kept)


# ---------------------------------------------------------------- the depth-noise scale
def test_the_depth_noise_scale_multiplies_sigma_and_leaves_unscaled_scenarios_as_they_were():
    from waiter_cli.campaigns.loading import load_campaign
    from waiter_cli.config.scenario import DepthNoise
    from waiter_cli.sim.camera import apply_depth_noise

    assert "scale" not in DepthNoise().model_dump() and DepthNoise(scale=2).model_dump()["scale"] == 2
    z = np.linspace(0.5, 3.0, 200)
    d1, d2 = (apply_depth_noise(z, DepthNoise(scale=s), np.random.default_rng(3)) - z for s in (1.0, 2.0))
    assert np.allclose(d2, 2 * d1) and not np.allclose(d1, 0)
    plain = load_campaign("perception")
    one = load_campaign("sweep_depth_noise", variant="profile=default,scale=1")
    four = load_campaign("sweep_depth_noise", variant="scale=4,profile=thesis")
    assert one.scenario.sensors == plain.scenario.sensors and one.params == plain.params
    assert four.scenario.sensors.camera.noise.scale == 4 and four.campaign.profile == "thesis"
    assert four.campaign.name == "sweep_depth_noise/profile=thesis,scale=4"


def _waiter(*args, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(Path(sys.executable).with_name("waiter")), *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=120)


def test_sweeping_the_top_speed_alone_warns_naming_its_coupled_companions(tmp_path):
    from waiter_cli.campaigns.navigation.params import PROFILES

    res = _waiter("validate", "sweep_nav_speed", cwd=tmp_path)
    assert res.returncode == 0 and "ok:" in res.stdout, res.stderr
    (line,) = res.stderr.strip().splitlines()
    assert line.startswith("warning: ")
    from waiter_cli.paths import REPO_ROOT

    lines = (REPO_ROOT / "campaigns/sweep_nav_speed.yaml").read_text().splitlines()
    at = next(i for i, t in enumerate(lines, 1) if t.strip().startswith("params.nav.max_vel_x:"))  # the sweep entry
    assert f"sweep_nav_speed.yaml:{at}: sweep: params.nav.max_vel_x varies without" in line
    assert all(k in line for k in PROFILES["fast"] if k != "max_vel_x")
    assert line.endswith("zip them with it, or sweep profile")
    # waiter run campaign says it before anything runs (here --out is a file: exit 2, nothing run)
    (tmp_path / "afile").write_text("")
    res = _waiter("run", "campaign", "sweep_nav_speed", "--out", tmp_path / "afile", cwd=tmp_path)
    assert res.returncode == 2
    assert res.stderr.splitlines()[0] == line


def test_a_sweep_that_zips_the_whole_group_or_sweeps_the_profile_is_not_warned(tmp_path):
    from waiter_cli.campaigns.loading import load_sweep
    from waiter_cli.campaigns.navigation.params import PROFILES
    from waiter_cli.navigation.navparams import NavParams

    safe = NavParams().model_dump()
    head = "name: sp\nkind: navigation\nscenario: nav_cafe\ntrials: 1\nsweep:\n"
    keys = [f"params.nav.{k}" for k in PROFILES["fast"]]
    whole = head + "".join(f"  {k}: [{safe[k.split('.')[-1]]}, {PROFILES['fast'][k.split('.')[-1]]}]\n" for k in keys)
    (tmp_path / "zipped.yaml").write_text(whole + f"  zip: [{', '.join(keys)}]\n")
    (tmp_path / "profile.yaml").write_text(head + "  profile: [safe, fast]\n")
    for name in ("zipped.yaml", "profile.yaml"):
        res = _waiter("validate", name, cwd=tmp_path)
        assert res.returncode == 0 and res.stderr == "", (name, res.stderr)
    loaded = load_sweep(str(tmp_path / "zipped.yaml"))
    assert loaded.warnings == [] and loaded.variants[1].params.nav.pf_beams == 180
    # two of the group zipped, the rest left at the safe profile's: the rest are named
    two = head + "  params.nav.max_vel_x: [0.35, 1.85]\n  params.nav.max_rot: [1.0, 2.5]\n" \
                 "  zip: [params.nav.max_vel_x, params.nav.max_rot]\n"
    (tmp_path / "two.yaml").write_text(two)
    (warning,) = load_sweep(str(tmp_path / "two.yaml")).warnings
    assert "params.nav.max_vel_x, params.nav.max_rot vary without" in warning
    assert "acc_x" in warning and "max_rot," not in warning.split("companions")[1]
