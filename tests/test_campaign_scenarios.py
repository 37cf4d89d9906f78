"""A campaign without ``configurations`` runs its own scenario (issue 24), and the world objects
a campaign names (a tray's table, integration's place table) are checked when it is loaded."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from waiter_cli.campaigns.configurations import EVERY_TRIAL
from waiter_cli.campaigns.loading import load_campaign
from waiter_cli.errors import UserError

WAITER = str(Path(sys.executable).with_name("waiter"))

# a tray on the office world's desk, the robot in front of it (the office world is shipped,
# but no scenario of it has a tray)
OFFICE_TRAY = """\
name: office_tray
extends: office
tray: {model: tray1, table: desk, pose: {x: 1.2, y: 5.65, yaw: 0.0}}
robot: {start: {x: 1.2, y: 5.0, yaw: 1.5707963}}
"""


def integration(table: str = "table_a", scenario: str = "office_tray.yaml") -> str:
    return (f"name: office_run\nkind: integration\nscenario: {scenario}\ntrials: 2\nseed: 3\n"
            f"params:\n  place: {{table: {table}}}\n")


def waiter(*args, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([WAITER, *map(str, args)], cwd=cwd, capture_output=True, text=True, timeout=120)


def test_waiter_list_shows_the_office_world_and_its_scenarios(tmp_path):
    res = waiter("list", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    lines = dict(line.split(":", 1) for line in res.stdout.splitlines() if ":" in line)
    assert "office" in lines["worlds"].replace(",", " ").split()
    assert "office" in lines["scenarios"].replace(",", " ").split()


def test_an_integration_campaign_on_another_world_runs_its_own_scenario(write_yaml):
    write_yaml("office_tray.yaml", OFFICE_TRAY)
    r = load_campaign(str(write_yaml("c.yaml", integration())))
    (conf,) = r.params.configurations
    assert (conf.name, conf.scenario, conf.trials) == ("office_tray", "office_tray.yaml", EVERY_TRIAL)
    scen, world = r.scenario_for(conf.scenario)
    assert scen.name == "office_tray" and world.name == "office" and scen.tray.table == "desk"
    assert set(r.params.pipelines) == {"office_tray"}
    assert r.world.name == "office"


def test_manipulation_keeps_its_default_list_only_on_its_default_scenario(write_yaml):
    base = "kind: manipulation\ntrials: 2\n"
    for text in (base, base + "scenario: cafe_manipulation\n", base + "scenario: cafe_manipulation.yaml\n"):
        r = load_campaign(str(write_yaml("m.yaml", "name: m\n" + text)))
        assert [(c.name, c.scenario, c.trials) for c in r.params.configurations] == [
            ("Tray1", "cafe_manipulation", 30), ("Tray2", "cafe_manipulation_tray2", 30)], text
    r = load_campaign(str(write_yaml("m.yaml", "name: m\n" + base + "scenario: cafe_manipulation_tray2\n")))
    assert [(c.name, c.scenario) for c in r.params.configurations] == [("cafe_manipulation_tray2",
                                                                         "cafe_manipulation_tray2")]
    assert r.scenario_for("cafe_manipulation_tray2")[0].tray.model == "tray2"
    inline = "scenario: {extends: cafe_manipulation, name: shifted, tray: {pose: {x: 2.02, y: 5.95, yaw: 0}}}\n"
    r = load_campaign(str(write_yaml("m.yaml", "name: m\n" + base + inline)))
    (conf,) = r.params.configurations
    assert conf.name == "shifted" and r.scenario_for(conf.scenario)[0].tray.pose.x == 2.02


@pytest.mark.parametrize("name", ["integration", "manipulation", "manipulation_workspace", "sweep_planners"])
def test_shipped_campaigns_resolve_to_the_configurations_they_list(name):
    import yaml

    from waiter_cli.campaigns.loading import load_sweep
    from waiter_cli.config.resolve import find_file

    data = yaml.safe_load(find_file(name, "campaigns", "campaign").read_text())
    listed = [(c["name"], c["scenario"], c["trials"]) for c in data["params"]["configurations"]]
    for r in load_sweep(name).variants if "sweep" in data else [load_campaign(name)]:
        assert [(c.name, c.scenario, c.trials) for c in r.params.configurations] == listed


def test_an_unknown_place_table_is_a_one_line_validation_error(tmp_path):
    (tmp_path / "office_tray.yaml").write_text(OFFICE_TRAY)
    f = tmp_path / "c.yaml"
    f.write_text(integration(table="serving_table"))
    for args in (("validate", f), ("run", "campaign", f, "--out", tmp_path / "out", "--trials", "1")):
        res = waiter(*args, cwd=tmp_path)
        assert res.returncode == 2, (res.stdout, res.stderr)
        assert res.stderr.strip() == (f"error: {f}:7: params.place.table: no table 'serving_table' in world "
                                      "'office' of configuration 'office_tray' (its tables: table_a)")
    assert not (tmp_path / "out").exists()
    with pytest.raises(UserError, match="params.place.table: no table 'serving_table'"):
        load_campaign(str(f))


def test_an_unknown_tray_table_names_the_world_s_tables(tmp_path):
    (tmp_path / "office_tray.yaml").write_text(OFFICE_TRAY.replace("table: desk", "table: sofa"))
    f = tmp_path / "c.yaml"
    f.write_text(integration())
    res = waiter("validate", f, cwd=tmp_path)
    assert res.returncode == 2
    assert res.stderr.strip() == ("error: office_tray.yaml:3: tray.table: world 'office' has no "
                                  "object 'sofa' (its tables: table_a)")


def test_a_scenario_without_a_tray_is_refused_for_a_pick(write_yaml):
    f = write_yaml("m.yaml", "name: m\nkind: manipulation\nscenario: office\ntrials: 1\n")
    with pytest.raises(UserError) as exc:
        load_campaign(str(f))
    assert str(exc.value) == f"{f}:3: scenario: scenario 'office' has no tray (a manipulation trial picks one up)"


def test_navigation_kinds_drive_on_the_campaign_s_scenario_or_ask_for_cases(write_yaml):
    r = load_campaign(str(write_yaml("n.yaml", "name: n\nkind: navigation\nscenario: office\ntrials: 1\n")))
    assert (r.scenario.name, r.world.name) == ("office", "office")
    f = write_yaml("ns.yaml", "name: ns\nkind: navigation_scenarios\nscenario: office\ntrials: 1\n"
                              "params:\n  runs_per_configuration: 2\n")
    with pytest.raises(UserError) as exc:
        load_campaign(str(f))
    assert str(exc.value) == (f"{f}:5: params.configurations: required: the cases to drive, each with a name, "
                              "a scenario and a goal (the campaign's scenario has no goal)")
