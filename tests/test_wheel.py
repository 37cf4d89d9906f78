"""A non-editable install carries everything a trial reads.

Builds the wheel from a copy of the source tree (the symlinks under ``waiter_cli/_data/``
kept as links, as git checks them out), installs it with ``--no-deps`` into a fresh venv that
sees the running interpreter's numpy, pybullet, ... (a ``.pth`` file naming its site-packages,
which works inside a venv too, unlike ``--system-site-packages``) but not its editable install
of waiter, and runs ``waiter list`` and a 2-trial perception campaign from an empty folder.
"""

from __future__ import annotations

import csv
import os
import shutil
import site
import subprocess
import sys
import zipfile
from pathlib import Path

import yaml

from waiter_cli.paths import REPO_ROOT

SOURCES = ("pyproject.toml", "README.md", "waiter_cli", "campaigns", "scenarios", "robot_models", "suites")
DATA = ("campaigns", "scenarios", "scenarios/worlds", "scenarios/maps", "robot_models", "suites")


def shipped() -> list[str]:
    """Every data file of the repository, as the wheel must hold it."""
    files = [f"waiter_cli/_data/{d}/{p.name}" for d in DATA for p in sorted((REPO_ROOT / d).glob("*"))
             if p.is_file() and (p.suffix in (".yaml", ".urdf", ".pgm") or p.parent.name == "maps")]
    files += [f"waiter_cli/thesis/{p.name}" for p in sorted((REPO_ROOT / "waiter_cli/thesis").glob("*.csv"))]
    assert "waiter_cli/_data/scenarios/maps/cafe.json" in files  # the map's registration (map frame -> world)
    assert "waiter_cli/_data/scenarios/maps/cafe.pgm" in files and "waiter_cli/_data/robot_models/phoebe.urdf" in files
    return files


def sh(*cmd, cwd, timeout=120):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    res = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert res.returncode == 0, f"{cmd}: exit {res.returncode}\n{res.stdout[-3000:]}\n{res.stderr[-3000:]}"
    return res.stdout


def build_wheel(tmp_path: Path) -> Path:
    src = tmp_path / "src"
    src.mkdir()
    for name in SOURCES:
        p = REPO_ROOT / name
        if p.is_dir():
            shutil.copytree(p, src / name, symlinks=True, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        elif p.is_file():
            shutil.copy2(p, src / name)
    assert (src / "waiter_cli/_data/campaigns").is_symlink()  # the repo's layout, not a copy
    dist = tmp_path / "dist"
    sh(sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", dist, src, cwd=tmp_path)
    (wheel,) = dist.glob("waiter-*.whl")
    return wheel


def see_running_packages(py: Path) -> None:
    """Make the venv of ``py`` import what the running interpreter's site-packages hold: a
    ``.pth`` naming those folders (sorted first, so the copied ``.pth`` files below find their
    modules), and copies of their ``.pth`` files (e.g. cmeel's, which puts pinocchio on the
    path) except the editable install of waiter, which must not shadow the wheel."""
    inner = Path(sh(py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])", cwd=py.parent).strip())
    outer = [d for d in site.getsitepackages() + ([site.getusersitepackages()] if site.ENABLE_USER_SITE else [])
             if Path(d).is_dir() and Path(d).resolve() != inner.resolve()]
    (inner / "00-running-site-packages.pth").write_text("".join(f"{d}\n" for d in outer))
    for d in outer:
        for pth in sorted(Path(d).glob("*.pth")):
            text = pth.read_text(errors="replace")
            if pth.name.startswith("__editable__") or str(REPO_ROOT) in text or pth.name == "easy-install.pth":
                continue
            if not (inner / pth.name).exists():
                shutil.copy2(pth, inner / pth.name)


def test_wheel_installs_and_runs_a_campaign_from_an_empty_folder(tmp_path):
    wheel = build_wheel(tmp_path)
    names = set(zipfile.ZipFile(wheel).namelist())
    missing = [n for n in shipped() if n not in names]
    assert not missing, f"not in the wheel: {missing}"

    venv = tmp_path / "venv"
    sh(sys.executable, "-m", "venv", "--without-pip", venv, cwd=tmp_path)
    py = venv / "bin" / "python"
    see_running_packages(py)
    sh(sys.executable, "-m", "pip", "--python", py, "install", "-q", "--no-deps", "--no-index", "--ignore-installed",
       wheel, cwd=tmp_path)

    empty = tmp_path / "empty"
    empty.mkdir()
    where = sh(py, "-c", "import waiter_cli, waiter_cli.paths as p; print(waiter_cli.__file__); "
               "print(p.shipped_root()); print(p.robot_models_dir())", cwd=empty).split()
    for path in where:  # not the editable install of this environment (its finder is in site-packages)
        assert Path(path).resolve().is_relative_to(venv.resolve()), where

    listed = sh(venv / "bin" / "waiter", "list", cwd=empty)
    assert "perception, perception_randomised, perception_tray2" in listed
    worlds = next(line for line in listed.splitlines() if line.startswith("worlds:"))
    assert "cafe" in worlds.split(":", 1)[1].replace(",", " ").split() and "trays:     tray1, tray2" in listed
    suites = sorted(p.stem for p in (REPO_ROOT / "suites").glob("*.yaml"))
    assert not suites or "suites:    " + ", ".join(suites) in listed

    sh(venv / "bin" / "waiter", "run", "campaign", "perception", "--trials", "2", "--out", "results", cwd=empty)
    out = empty / "results" / "perception"
    rows = list(csv.DictReader(open(out / "trials.csv")))
    assert [(r["trial"], r["status"]) for r in rows] == [("0", "pass"), ("1", "pass")]
    inputs = yaml.safe_load((out / "campaign.yaml").read_text())["inputs"]
    assert inputs and "missing" not in inputs.values(), inputs
    assert "thesis mean" in (out / "table.md").read_text()  # the thesis CSVs are in the wheel
    assert sorted(p.name for p in empty.iterdir()) == ["results"]
