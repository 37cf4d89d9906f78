"""Running a sweep: every variant's trials through one backend, each variant judged on its
own expectations, then ``sweep.json`` and the comparison at the sweep's root.

The sweep's folder ``<out>/<name>/`` holds one campaign folder per variant (named as
:mod:`waiter_cli.config.sweep` says), ``sweep.json`` (the axes, the variants with their
values, folders, fingerprints, counts and exit codes, the kind's key metrics; written before
any trial runs and again at the end), ``worker.log`` (the workers' C-level output, shared by
the variants since one pool runs them all), and ``comparison.md`` with ``plots/pass_rate.png``
and ``plots/metrics.png`` (:mod:`waiter_cli.report.sweeps`). The exit code is the worst of
the variants' (:func:`waiter_cli.runner.expectations.worst`, as for suites).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path

from waiter_cli.config.sweep import LoadedSweep
from waiter_cli.errors import UserError
from waiter_cli.runner.expectations import worst
from waiter_cli.runner.suite import CampaignOutcome, conclude

ROOT_OUTPUTS = ("sweep.json", "worker.log", "comparison.md", "plots")


def sweep_dir(out_root: Path, loaded: LoadedSweep) -> Path:
    from waiter_cli.runner.driver import campaign_dir

    return campaign_dir(out_root, loaded.variants[0]).parent


def sweep_doc(loaded: LoadedSweep, outcomes: list[CampaignOutcome] | None = None) -> dict:
    """What ``sweep.json`` holds (counts and exit codes once ``outcomes`` are known)."""
    from waiter_cli.campaigns.registry import get_kind

    entries = []
    for k, r in enumerate(loaded.variants):
        e = {"name": r.variant["variant"], "folder": r.variant["variant"], "values": r.variant["values"],
             "fingerprint": r.fingerprint(), "trials": r.campaign.trials}
        if outcomes is not None:
            s = outcomes[k].info.summary
            e.update({key: s.get(key) for key in ("pass", "fail", "error")})
            e.update({"expectations": [c.as_dict() for c in outcomes[k].checks], "exit_code": outcomes[k].code})
        entries.append(e)
    doc = {"sweep": loaded.name, "kind": loaded.kind, "file": str(loaded.path), **loaded.spec.as_dict(),
           "metrics": list(get_kind(loaded.kind).key_metrics), "variants": entries}
    if outcomes is not None:
        doc["exit_code"] = sweep_code(outcomes)
    return doc


def write_sweep_json(root: Path, doc: dict) -> Path:
    root.mkdir(parents=True, exist_ok=True)
    path = root / "sweep.json"
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(doc, indent=2, default=str) + "\n")
    tmp.replace(path)
    return path


def check_root(root: Path, loaded: LoadedSweep) -> None:
    """A sweep's folder must not be a single campaign's results folder."""
    if (root / "trials.db").exists() or (root / "campaign.yaml").exists():
        raise UserError(f"{root}: holds the results of campaign {loaded.name!r} run without its sweep; "
                        f"choose another --out (or move them) for the sweep's variants")


def run_sweep(loaded: LoadedSweep, out_root: Path, workers: int | None = None, fresh: bool = False,
              on_start: Callable | None = None, on_row: Callable | None = None, backend: str = "local",
              backend_options: dict | None = None) -> tuple[list[CampaignOutcome], Path, list]:
    """Run (or resume) every variant of ``loaded`` through one backend (the driver's
    ``run_many``), judge each on its expectations, write ``sweep.json`` and the comparison;
    returns the outcomes (in variant order), the sweep's folder and the comparison table (for a
    terminal). An interrupt
    (``Interrupted``) propagates after every variant's folder is written."""
    from waiter_cli.runner.driver import check_folder, remove_outputs, run_many

    root = sweep_dir(out_root, loaded)
    check_root(root, loaded)
    for r in loaded.variants:  # a changed variant is refused before anything is written
        check_folder(root / r.variant["variant"], r, fresh)
    if fresh:
        remove_outputs(root, ROOT_OUTPUTS)
    write_sweep_json(root, sweep_doc(loaded))
    t0 = time.perf_counter()
    infos = run_many(loaded.variants, out_root, workers=workers, fresh=fresh, on_start=on_start, on_row=on_row,
                     backend=backend, backend_options=backend_options, log_path=root / "worker.log")
    wall = time.perf_counter() - t0
    outcomes = []
    for r, info in zip(loaded.variants, infos):
        checks, code = conclude(r, info)
        outcomes.append(CampaignOutcome(r, info, checks, code, wall_s=wall))
    write_sweep_json(root, sweep_doc(loaded, outcomes))
    from waiter_cli.report.sweeps import write_comparison

    return outcomes, root, write_comparison(root)


def sweep_code(outcomes: list[CampaignOutcome]) -> int:
    return worst([o.code for o in outcomes])
