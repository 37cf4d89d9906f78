"""The layout keeps its promises: layers and no cycles (import-linter), PyBullet only in
sim/, small files, and every registered kind and profile builds its parameters."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import yaml

from waiter_cli.campaigns.loading import load_campaign
from waiter_cli.campaigns.registry import get_kind, kind_names
from waiter_cli.errors import UserError

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "waiter_cli"
MAX_LINES = 400


def _graph(external: bool = False):
    import grimp

    return grimp.build_graph("waiter_cli", include_external_packages=external, cache_dir=None)


def test_the_import_linter_contracts_are_kept(capsys):
    from importlinter.cli import lint_imports

    cwd = os.getcwd()
    os.chdir(ROOT)  # the contracts live in pyproject.toml
    try:
        code = lint_imports(config_filename=str(ROOT / "pyproject.toml"), no_cache=True)
    finally:
        os.chdir(cwd)
    out = capsys.readouterr().out
    assert code == 0, out[-3000:]


def test_only_the_sim_package_imports_pybullet():
    g = _graph(external=True)
    users = sorted(m for m in g.find_modules_that_directly_import("pybullet")
                   if not m.startswith("waiter_cli.sim"))
    assert users == []


def test_no_module_is_longer_than_the_limit():
    long = {str(p.relative_to(ROOT)): n for p in PACKAGE.rglob("*.py")
            if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert long == {}


def test_config_is_a_leaf_that_imports_no_other_waiter_layer():
    g = _graph()
    base = {"waiter_cli.errors", "waiter_cli.paths", "waiter_cli.version"}
    outside = set()
    for m in g.find_descendants("waiter_cli.config"):
        outside |= {i for i in g.find_modules_directly_imported_by(m)
                    if not i.startswith("waiter_cli.config") and i not in base}
    assert outside == set()


# ---------------------------------------------------------------- every kind and profile
NAV_CONFIGURATION = {"name": "Goal between tables", "scenario": "nav_between_tables",
                     "goal": {"x": 2.0, "y": 3.0, "yaw": 0.0}}
SCENARIO_OF = {"navigation": "nav_cafe", "navigation_scenarios": "nav_cafe", "navigation_guests": "nav_cafe"}
PARAMS_OF = {"navigation_scenarios": {"configurations": [NAV_CONFIGURATION]},
             "navigation_guests": {"configurations": [NAV_CONFIGURATION]}}


def _campaign_file(tmp_path: Path, kind: str, profile: str) -> Path:
    data = {"name": f"contract-{kind}", "kind": kind, "scenario": SCENARIO_OF.get(kind, "cafe"), "trials": 2,
            "seed": 1, "profile": profile, "params": PARAMS_OF.get(kind, {})}
    path = tmp_path / f"{kind}-{profile}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


KIND_PROFILES = [(k, prof) for k in kind_names() for prof in get_kind(k).profiles]


@pytest.mark.parametrize("kind,profile", KIND_PROFILES, ids=[f"{k}-{p}" for k, p in KIND_PROFILES])
def test_every_kind_and_profile_resolves_to_a_recorded_fingerprinted_campaign(tmp_path, kind, profile):
    resolved = load_campaign(str(_campaign_file(tmp_path, kind, profile)))
    assert resolved.campaign.profile == profile
    assert isinstance(resolved.params, get_kind(kind).params_model or type(resolved.params))
    d = resolved.as_dict()
    assert yaml.safe_load(yaml.safe_dump(d)) == d  # campaign.yaml holds it whole
    assert d["inputs"]["robot_models/phoebe.urdf"] not in ("", "missing")
    again = load_campaign(str(_campaign_file(tmp_path, kind, profile)))
    assert again.fingerprint() == resolved.fingerprint()


def test_an_unknown_profile_is_refused_naming_the_known_ones(tmp_path):
    path = _campaign_file(tmp_path, "perception", "fancy")
    with pytest.raises(UserError, match=r"unknown profile 'fancy' .*known: thesis, ideal, default"):
        load_campaign(str(path))


# ---------------------------------------------------------------- the fingerprint's inputs
def test_the_resolved_campaign_records_the_tray_entry_and_the_model_files(tmp_path):
    d = load_campaign("perception").as_dict()
    assert d["trays"]["tray1"]["handle_style"] == "tab"
    assert d["trays"]["tray1"]["handles"]["plus_x"] == [0.272, 0.0, 0.055]
    assert {"robot_models/phoebe.urdf", "robot_models/tray1.urdf"} <= set(d["inputs"])


def test_a_changed_map_file_refuses_to_resume_old_results(tmp_path):
    from waiter_cli.navigation.mapio import map_image_path
    from waiter_cli.runner.driver import campaign_dir, prepare

    shipped = ROOT / "scenarios" / "maps" / "cafe.yaml"
    (tmp_path / "maps").mkdir()
    yml = tmp_path / "maps" / "cafe.yaml"
    yml.write_text(shipped.read_text())
    img = tmp_path / "maps" / map_image_path(shipped).name
    img.write_bytes(map_image_path(shipped).read_bytes())
    campaign = {"name": "nav-map", "kind": "navigation", "scenario": "nav_cafe", "trials": 1,
                "params": {"map": str(yml)}}
    cfile = tmp_path / "nav.yaml"
    cfile.write_text(yaml.safe_dump(campaign))
    before = load_campaign(str(cfile))
    out = campaign_dir(tmp_path / "results", before)
    prepare(out, before, fresh=False)
    prepare(out, load_campaign(str(cfile)), fresh=False)  # unchanged: resumes
    data = bytearray(img.read_bytes())
    data[-1] = (data[-1] + 1) % 256  # one cell of the map image changed
    img.write_bytes(bytes(data))
    after = load_campaign(str(cfile))
    assert after.inputs != before.inputs
    assert after.fingerprint() != before.fingerprint()
    with pytest.raises(UserError, match="different version of campaign"):
        prepare(out, after, fresh=False)
