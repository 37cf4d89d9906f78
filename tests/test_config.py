"""Config resolution: extends chains, and scenarios that kinds load per configuration."""

from __future__ import annotations

from waiter_cli.campaigns.loading import load_campaign

CAMPAIGN = """\
name: m
kind: manipulation
scenario: cafe_manipulation
trials: 2
params:
  configurations:
    - {name: Tray1, scenario: s1.yaml, trials: 2}
"""


def test_configuration_scenarios_are_resolved_and_fingerprinted(write_yaml):
    s1 = write_yaml("s1.yaml", "name: s1\nextends: cafe_manipulation\ntray: {jitter: {xy: 0.01}}\n")
    f = write_yaml("m.yaml", CAMPAIGN)
    r1 = load_campaign(str(f))
    scen, world = r1.scenario_for("s1.yaml")
    assert scen.name == "s1" and scen.tray.jitter.xy == 0.01 and world.name == "cafe"
    assert "scenarios" in r1.as_dict()
    s1.write_text(s1.read_text().replace("xy: 0.01", "xy: 0.02"))
    r2 = load_campaign(str(f))
    assert r2.fingerprint() != r1.fingerprint()


def test_extends_merges_mappings(write_yaml):
    write_yaml("base.yaml", "name: base\nworld: cafe\ntray: {model: tray1, pose: {x: 2.0, y: 5.9}}\n")
    write_yaml("child.yaml", "name: child\nextends: base.yaml\ntray: {model: tray2}\n")
    f = write_yaml("c.yaml", "name: c\nkind: selftest\nscenario: child.yaml\ntrials: 1\n")
    r = load_campaign(str(f))
    assert r.scenario.name == "child"
    assert r.scenario.tray.model == "tray2" and r.scenario.tray.pose.y == 5.9
