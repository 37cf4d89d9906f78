"""Suites: a list of campaigns run one after the other into one results root, each judged
on its expectations, then one report over them all.

Every campaign of a suite is loaded (and its overrides applied) before any trial runs, so a
mistake anywhere in the suite is exit 2 with nothing run. A campaign that cannot run later
(e.g. ``--out`` holds results of another version of it) is reported, counts as exit 2 for
the suite, and the others still run. The suite's exit code is the worst of its campaigns'
(:func:`waiter_cli.runner.expectations.worst`).

An interrupt (SIGINT/SIGTERM) stops the suite after the running campaign has written its
folder; suite.json (``interrupted``, exit code 130/143) and, if asked, the JUnit file are
then written with every finished trial (the interrupted campaign's too, the campaigns not
reached as ``interrupted`` entries) before the interrupt propagates.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from waiter_cli.config.resolved import Resolved
from waiter_cli.config.resolve import find_file
from waiter_cli.config.suite import Suite, load_suite_file
from waiter_cli.errors import Interrupted, UserError
from waiter_cli.runner.expectations import BAD_INPUT, Check, exit_code, judge, record, worst


@dataclass
class CampaignOutcome:
    """One campaign of a run: its results (None if it could not run), checks, exit code."""

    resolved: Resolved
    info: object | None = None  # driver.RunInfo
    checks: list[Check] = field(default_factory=list)
    code: int = 0
    problem: str = ""  # why it could not run
    wall_s: float = 0.0

    @property
    def name(self) -> str:
        return self.resolved.campaign.name


@dataclass
class LoadedSuite:
    path: Path
    suite: Suite
    campaigns: list[Resolved]

    @property
    def total_trials(self) -> int:
        return sum(r.campaign.trials for r in self.campaigns)


def conclude(resolved: Resolved, info) -> tuple[list[Check], int]:
    """Judge a finished campaign's expectations on its summary, record both in summary.json,
    and return the checks and the campaign's exit code."""
    checks = judge(resolved.campaign.expect, info.summary)
    code = exit_code(info.summary, checks)
    record(info.out_dir, info.summary, checks, code)
    return checks, code


def load_suite(ref: str, trials: int | None = None) -> LoadedSuite:
    """A suite file (a path, or a name in suites/) with every campaign loaded and its
    overrides applied; ``trials`` (from --trials) overrides every campaign's trials."""
    from waiter_cli.campaigns.loading import load_campaign

    if trials is not None and trials < 1:
        raise UserError(f"--trials: expected an integer >= 1, got {trials}")
    path = find_file(ref, "suites", "suite")
    suite, lines = load_suite_file(path)
    loaded: list[Resolved] = []
    seen: dict[str, int] = {}
    for i, e in enumerate(suite.campaigns):
        where = f"{path}:{lines.get(('campaigns', i), '')}: campaigns[{i}]"
        try:
            cpath = find_file(e.campaign, "campaigns", "campaign", path.parent)
            r = load_campaign(str(cpath), trials=trials or e.trials, profile=e.profile)
        except UserError as exc:
            msg = str(exc)
            if msg.startswith("--profile:") and e.profile is not None:
                msg = "profile:" + msg[len("--profile:"):]
            raise UserError(f"{where} ({e.campaign}): {msg}") from None
        if e.expect is not None:
            r.campaign = r.campaign.model_copy(update={"expect": list(e.expect)})
        name = r.campaign.name
        if name in seen:
            raise UserError(f"{where}: campaign {name!r} is already campaigns[{seen[name]}] (both would write "
                            f"<out>/{name}/); give one another profile or drop it")
        seen[name] = i
        loaded.append(r)
    return LoadedSuite(path, suite, loaded)


def run_suite(loaded: LoadedSuite, out_root: Path, workers: int | None = None, fresh: bool = False,
              on_campaign: Callable[[int, Resolved], tuple[Callable, Callable]] | None = None,
              report: bool = True, junit: Path | None = None) -> tuple[list[CampaignOutcome], Path | None]:
    """Run every campaign of ``loaded`` into ``out_root`` (resuming each), judge it, write
    ``out_root/suite.json`` and (``report``) the report over ``out_root``; returns the
    outcomes and the report's path (None if not written).
    ``on_campaign(i, resolved)`` returns the driver's ``(on_start, on_row)`` for campaign i.
    An interrupt (``waiter_cli.errors.Interrupted``) stops the suite: suite.json and (``junit``,
    the path the CLI writes at the end) the JUnit file are written for the trials so far, then
    it propagates."""
    from waiter_cli.runner.driver import campaign_dir, run_campaign

    out_root = Path(out_root)
    for r in loaded.campaigns:
        campaign_dir(out_root, r)  # validates --out before any work
    outcomes = []
    for i, r in enumerate(loaded.campaigns):
        on_start, on_row = on_campaign(i, r) if on_campaign else (None, None)
        t0 = time.perf_counter()
        try:
            info = run_campaign(r, out_root, workers=workers, fresh=fresh, on_start=on_start, on_row=on_row)
        except UserError as exc:
            outcomes.append(CampaignOutcome(r, code=BAD_INPUT, problem=str(exc), wall_s=time.perf_counter() - t0))
            continue
        except Interrupted as exc:
            _interrupted(loaded, out_root, outcomes, i, exc, time.perf_counter() - t0, junit)
            raise
        checks, code = conclude(r, info)
        outcomes.append(CampaignOutcome(r, info, checks, code, wall_s=time.perf_counter() - t0))
    write_suite_json(out_root, loaded, outcomes)
    path = None
    if report and any(o.info is not None for o in outcomes):
        from waiter_cli.report.markdown import write_report

        path = write_report(out_root)
    return outcomes, path


def _interrupted(loaded: LoadedSuite, out_root: Path, outcomes: list[CampaignOutcome], i: int, exc: Interrupted,
                 wall_s: float, junit: Path | None) -> None:
    """Campaign ``i`` was interrupted: record it (its rows so far) and the campaigns not reached,
    then write suite.json and the JUnit file."""
    info = exc.infos[0] if exc.infos else None
    outcomes.append(CampaignOutcome(loaded.campaigns[i], info, code=exc.exit_code, problem=str(exc), wall_s=wall_s))
    for r in loaded.campaigns[i + 1:]:
        outcomes.append(CampaignOutcome(r, code=exc.exit_code, problem="not run: the suite was interrupted"))
    write_suite_json(out_root, loaded, outcomes, interrupted=exc.exit_code)
    if junit is not None:
        from waiter_cli.runner.junit import write_junit

        write_junit(junit, junit_reports(outcomes))


def suite_code(outcomes: list[CampaignOutcome]) -> int:
    return worst([o.code for o in outcomes])


def write_suite_json(out_root: Path, loaded: LoadedSuite, outcomes: list[CampaignOutcome],
                     interrupted: int | None = None) -> Path:
    """``out_root/suite.json``: per campaign its folder, counts, wall time, checks and exit code;
    ``interrupted``: the suite was stopped by a signal, this is its exit code (130/143)."""
    entries = []
    for o in outcomes:
        s = o.info.summary if o.info is not None else {}
        entries.append({"campaign": o.name, "kind": o.resolved.campaign.kind, "folder": o.name,
                        "trials": o.resolved.campaign.trials, **{k: s.get(k) for k in ("pass", "fail", "error")},
                        "wall_s": round(o.wall_s, 3), "expectations": [c.as_dict() for c in o.checks],
                        "exit_code": o.code, **({"problem": o.problem} if o.problem else {})})
    doc = {"suite": loaded.suite.name, "file": str(loaded.path),
           "exit_code": interrupted if interrupted is not None else suite_code(outcomes), "campaigns": entries}
    if interrupted is not None:
        doc["interrupted"] = True
    out_root.mkdir(parents=True, exist_ok=True)
    path = out_root / "suite.json"
    path.write_text(json.dumps(doc, indent=2, default=str) + "\n")
    return path


def junit_reports(outcomes: list[CampaignOutcome]) -> list:
    """The JUnit testsuites of ``outcomes`` (see :mod:`waiter_cli.runner.junit`)."""
    from waiter_cli.runner.junit import CampaignReport, campaign_report

    reps = []
    for o in outcomes:
        kind = "interrupted" if o.code > 128 else "bad input"
        if o.info is not None:
            rep = campaign_report(o.resolved.as_dict(), o.info.rows, o.checks)
            rep.problem, rep.problem_type = o.problem, kind
            reps.append(rep)
        else:
            reps.append(CampaignReport(o.name, [], [], problem=o.problem, problem_type=kind))
    return reps
