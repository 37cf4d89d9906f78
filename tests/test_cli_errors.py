"""Every user mistake: exit code 2, one clear line naming file/field/expectation, nothing written."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from waiter_cli.cli import app

GOOD = """\
name: st
kind: selftest
scenario: {world: cafe, tray: null}
trials: 3
seed: 1
"""


def invoke(*args):
    return CliRunner().invoke(app, list(args))


def check_error(res, *needles):
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1, res.output
    assert lines[0].startswith("error: ")
    assert "Traceback" not in res.output
    for n in needles:
        assert n in lines[0], (n, lines[0])


@pytest.mark.parametrize("text, needles", [
    (GOOD.replace("trials: 3", "trials: 0"), ["c.yaml:4", "trials", ">= 1"]),
    (GOOD.replace("trials: 3", "trials: -5"), ["trials", ">= 1"]),
    (GOOD.replace("trials: 3", "trials: ten"), ["c.yaml:4", "trials", "integer"]),
    (GOOD + "colour: blue\n", ["c.yaml:6", "colour", "unknown key"]),
    (GOOD.replace("kind: selftest", "kind: juggling"), ["c.yaml:2", "kind", "juggling", "selftest"]),
    (GOOD.replace("world: cafe", "world: moon"), ["moon", "world"]),
    (GOOD.replace("tray: null", "tray: {model: tray9}"), ["tray.model", "tray9"]),
    (GOOD.replace("{world: cafe, tray: null}", "no_such_scenario"), ["no_such_scenario", "scenario"]),
    (GOOD.replace("seed: 1", "seed: 1\n  bad: [1, 2"), ["c.yaml:6", "YAML syntax error"]),
    ("name: st\nkind: selftest\ntrials: 2\nparams: {sleep_s: -1}\n", ["c.yaml:4", "params.sleep_s", ">= 0"]),
    ("name: st\nkind: selftest\n", ["c.yaml", "trials", "missing"]),
])
def test_bad_campaign_file(tmp_path, write_yaml, text, needles):
    f = write_yaml("c.yaml", text)
    out = tmp_path / "out"
    res = invoke("run", "campaign", str(f), "--out", str(out))
    check_error(res, *needles)
    assert not out.exists()


def test_missing_file(tmp_path):
    res = invoke("run", "campaign", str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "out"))
    check_error(res, "nope.yaml", "no such campaign")
    assert not (tmp_path / "out").exists()


def test_out_is_a_file(tmp_path, write_yaml):
    f = write_yaml("c.yaml", GOOD)
    blocker = tmp_path / "results"
    blocker.write_text("x")
    res = invoke("run", "campaign", str(f), "--out", str(blocker))
    check_error(res, "--out", "is a file")
    assert blocker.read_text() == "x"


def test_trials_override_must_be_positive(tmp_path, write_yaml):
    f = write_yaml("c.yaml", GOOD)
    res = invoke("run", "campaign", str(f), "--out", str(tmp_path / "o"), "--trials", "0")
    check_error(res, "--trials", ">= 1")


def test_unknown_profile(tmp_path, write_yaml):
    f = write_yaml("c.yaml", GOOD)
    res = invoke("run", "campaign", str(f), "--out", str(tmp_path / "o"), "--profile", "turbo")
    check_error(res, "--profile", "turbo")


def test_scenario_errors_name_the_scenario_file(tmp_path, write_yaml):
    write_yaml("s.yaml", "name: s\nworld: cafe\ntray: null\nrobot:\n  start: {x: 1, y: two}\n")
    f = write_yaml("c.yaml", GOOD.replace("{world: cafe, tray: null}", "s.yaml"))
    res = invoke("run", "campaign", str(f), "--out", str(tmp_path / "o"))
    check_error(res, "s.yaml:5", "robot.start.y", "number")


def test_world_file_errors(tmp_path, write_yaml):
    w = write_yaml("w.yaml", "name: w\ninterior: {x: [0, 1], y: [2, 1]}\n")
    res = invoke("validate", str(w))
    check_error(res, "w.yaml", "interior", "min < max")


def test_validate_accepts_shipped_files():
    from waiter_cli.paths import REPO_ROOT

    files = sorted(str(p) for p in (REPO_ROOT / "campaigns").glob("*.yaml"))
    files += sorted(str(p) for p in (REPO_ROOT / "scenarios").glob("**/*.yaml"))
    res = invoke("validate", *files)
    assert res.exit_code == 0, res.output
    assert res.output.count("ok: ") == len(files)


def test_help_lists_the_workflow():
    res = invoke("--help")
    assert res.exit_code == 0
    for cmd in ("run", "map", "report", "validate", "list", "show"):
        assert cmd in res.output


def test_a_navigation_campaign_naming_a_missing_map_is_bad_input(tmp_path):
    f = tmp_path / "nav.yaml"
    f.write_text("name: nm\nkind: navigation\nscenario: nav_cafe\ntrials: 1\nparams:\n  map: nowhere/map.yaml\n")
    check_error(invoke("validate", str(f)), str(f), "params: map: no such map file 'nowhere/map.yaml'")


# ------------------------------------------------- usage errors, through the real command line
def waiter(*args, cwd=None):
    """The installed CLI in a subprocess (CliRunner would bypass ``main()``'s error handling)."""
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "waiter_cli", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=120)


def check_usage_error(res, command, *needles):
    assert res.returncode == 2, (res.stdout, res.stderr)
    lines = res.stderr.splitlines()
    assert len(lines) == 1, res.stderr
    assert lines[0].startswith(f"error: {command}: "), lines[0]
    assert "Traceback" not in res.stderr and "Usage:" not in res.stderr
    for n in needles:
        assert n in lines[0], (n, lines[0])


@pytest.mark.parametrize("args, command, needles", [
    (["run", "campaign", "perception", "--trails", "3"], "waiter run campaign", ["--trails", "--trials"]),
    (["run", "campaign", "perception", "--trials", "abc"], "waiter run campaign", ["--trials", "integer"]),
    (["run", "campaign", "perception", "--workers", "0"], "waiter run campaign", ["--workers", "1"]),
    (["run", "campaign"], "waiter run campaign", ["missing argument", "file"]),
    (["run", "suite", "smoke", "--fresh", "yes"], "waiter run suite", ["yes"]),
    (["run", "trial", "perception"], "waiter run trial", ["--trial"]),
    (["map", "cafe", "--budget", "soon"], "waiter map", ["--budget", "number"]),
    (["show"], "waiter show", ["missing argument"]),
    (["validate"], "waiter validate", ["missing argument"]),
    (["frobnicate"], "waiter", ["frobnicate"]),
    (["--verbose"], "waiter", ["--verbose"]),
])
def test_usage_errors_are_one_line(tmp_path, args, command, needles):
    check_usage_error(waiter(*args, cwd=tmp_path), command, *needles)
    assert list(tmp_path.iterdir()) == []


def test_a_bad_backend_is_one_line_without_a_blank_line_before_it(tmp_path):
    res = waiter("run", "campaign", "perception", "--backend", "foo", "--trials", "1", cwd=tmp_path)
    assert res.returncode == 2 and res.stderr == "error: --backend: unknown backend 'foo' (known: dask, local)\n"


def test_help_and_no_arguments_show_help_and_exit_0():
    for args in ([], ["--help"], ["run"], ["run", "--help"], ["run", "campaign", "--help"]):
        res = waiter(*args)
        assert res.returncode == 0, (args, res.stderr)
        assert "Usage:" in res.stdout and res.stderr == "", args


def test_version():
    from waiter_cli.version import __version__

    res = waiter("--version")
    assert res.returncode == 0 and res.stdout == f"waiter {__version__}\n"


def test_validate_looks_names_up_like_run(tmp_path):
    from waiter_cli.paths import REPO_ROOT

    res = waiter("validate", "perception", "smoke", "cafe", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert res.stdout.splitlines() == [
        f"ok: {REPO_ROOT / 'campaigns/perception.yaml'} (campaign)",
        f"ok: {REPO_ROOT / 'suites/smoke.yaml'} (suite of 5 campaigns)",
        f"ok: {REPO_ROOT / 'scenarios/cafe.yaml'} (scenario)",
        f"ok: {REPO_ROOT / 'scenarios/worlds/cafe.yaml'} (world)"]
    (tmp_path / "campaigns").mkdir()  # a folder in the current directory wins
    (tmp_path / "campaigns" / "perception.yaml").write_text(GOOD)
    res = waiter("validate", "perception.yaml", cwd=tmp_path)
    assert res.returncode == 0 and res.stdout == f"ok: {tmp_path / 'campaigns/perception.yaml'} (campaign)\n"


def test_validate_an_unknown_name_is_one_line(tmp_path):
    res = waiter("validate", "perception", "atlantis", cwd=tmp_path)
    assert res.returncode == 2 and res.stdout == ""  # names resolve before anything is checked
    assert res.stderr == ("error: atlantis: no such file, nor a name in campaigns/, suites/, scenarios/, "
                          "scenarios/worlds/\n")
    res = waiter("validate", str(tmp_path / "no" / "such.yaml"))
    assert res.returncode == 2 and res.stderr == f"error: {tmp_path / 'no' / 'such.yaml'}: no such file\n"
