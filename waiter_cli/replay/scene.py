"""The scene of one trial of a results folder, rebuilt for playback (no physics).

The folder's ``campaign.yaml`` is the resolved campaign (``Resolved.as_dict``): its scenario
and world, the configurations' scenarios (``scenarios``, keyed by ``scenario_key``) and the
kind's parameters. Trial ``N``'s configuration is ``configuration_for`` (as the kinds do);
a workspace study's placement is drawn again from the trial's ``workspace`` stream. The
world is then built as a trial builds it (``build_world``, no settling); the recording's
poses and joint angles are set per frame (:meth:`Playback.show`), nothing is stepped.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from waiter_cli.errors import UserError


@dataclass
class TrialInfo:
    folder: Path
    trial: int
    campaign: dict            # campaign.yaml, parsed
    row: dict                 # the trial's row of trials.csv (strings)
    motion: object            # sim.recorder.Motion

    @property
    def kind(self) -> str:
        return str(self.campaign.get("campaign", {}).get("kind", ""))


def load_trial(folder: Path, trial: int) -> TrialInfo:
    """The folder's resolved campaign, the trial's row and its recording; a UserError if any is missing."""
    import yaml

    from waiter_cli.report.clips import recording
    from waiter_cli.sim.recorder import has_motion, load_motion

    folder = Path(folder)
    spec = folder / "campaign.yaml"
    if not folder.is_dir():
        raise UserError(f"{folder}: no such results folder")
    if not spec.is_file():
        raise UserError(f"{folder}: not a campaign's results folder (no campaign.yaml)")
    campaign = yaml.safe_load(spec.read_text()) or {}
    rows = {}
    csv_path = folder / "trials.csv"
    if csv_path.is_file():
        with open(csv_path, newline="") as f:
            rows = {int(r["trial"]): r for r in csv.DictReader(f)}
    if trial not in rows:
        have = f"trials {min(rows)}..{max(rows)}" if rows else "no trials"
        raise UserError(f"--trial {trial}: not in {csv_path} ({have})")
    npz = recording(folder, trial)
    keep = campaign.get("campaign", {}).get("keep_artifacts", "?")
    hint = f"recordings are kept for the trials below keep_artifacts = {keep} and for every trial that did not pass"
    if not npz.is_file():
        raise UserError(f"{npz}: trial {trial} has no recording ({hint})")
    with np.load(npz, allow_pickle=False) as data:
        if not has_motion(data):
            raise UserError(f"{npz}: trial {trial} has no recording (its artifacts were saved without one); "
                            f"run the campaign again with --fresh to record it")
        motion = load_motion(data)
    return TrialInfo(folder, trial, campaign, rows[trial], motion)


def trial_scene(campaign: dict, trial: int):
    """(Scenario, World) trial ``trial`` ran in, from the resolved campaign (see the module docstring)."""
    from waiter_cli.campaigns.base import TrialContext
    from waiter_cli.campaigns.configurations import Configuration, configuration_for
    from waiter_cli.config.resolved import scenario_key
    from waiter_cli.config.scenario import Scenario
    from waiter_cli.config.world import World

    scen, world = Scenario.model_validate(campaign["scenario"]), World.model_validate(campaign["world"])
    params = campaign.get("params") or {}
    confs = params.get("configurations")
    if not confs:
        return scen, world
    conf, index = configuration_for([Configuration(name=c["name"], scenario=c["scenario"], trials=c["trials"])
                                     for c in confs], trial)
    found = (campaign.get("scenarios") or {}).get(scenario_key(conf.scenario))
    if found is not None:
        scen, world = Scenario.model_validate(found["scenario"]), World.model_validate(found["world"])
    if params.get("workspace"):  # the workspace study: this trial's table height, placement and start
        from waiter_cli.campaigns.manipulation.workspace import WorkspaceSampling, sample_setup

        ctx = TrialContext(trial, int(campaign["campaign"]["seed"]), None)
        scen, world, _ = sample_setup(WorkspaceSampling.model_validate(params["workspace"]), scen, world,
                                      index, ctx.rng("workspace"))
    return scen, world
