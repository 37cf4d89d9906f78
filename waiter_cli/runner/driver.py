"""The campaign driver: schedule pending trials on a crash-tolerant pool, commit each row,
then write the complete results folder (trials.csv, summary.json, tables, plots).

The runner owns the folder: ``run_campaign`` called from Python leaves the same files as
``waiter run campaign``; the CLI only prints. A killed campaign keeps every committed trial; re-running the same command resumes and
skips them. A changed campaign (different fingerprint) is refused unless ``fresh``.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Callable
from concurrent.futures import TimeoutError as FutureTimeout
from concurrent.futures import as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from waiter_cli.config.resolved import Resolved
from waiter_cli.errors import UserError
from waiter_cli.runner.store import ResultsStore
from waiter_cli.runner.outputs import write_outputs
from waiter_cli.runner.worker import error_row, init_worker, run_one

OUTPUTS = ("trials.db", "trials.db-wal", "trials.db-shm", "trials.csv", "summary.json", "table.md", "table.tex",
           "tables.json", "campaign.yaml", "plots", "artifacts", "worker.log")


@dataclass
class RunInfo:
    out_dir: Path
    total: int
    skipped: int
    rows: list[dict]
    summary: dict = field(default_factory=dict)


def campaign_dir(out_root: Path, resolved: Resolved) -> Path:
    out_root = Path(out_root)
    if out_root.exists() and not out_root.is_dir():
        raise UserError(f"--out {out_root}: is a file, expected a folder for results")
    return out_root / resolved.campaign.name


def prepare(out_dir: Path, resolved: Resolved, fresh: bool) -> None:
    fp = resolved.fingerprint()
    db_path = out_dir / "trials.db"
    if db_path.exists() and not fresh:
        with ResultsStore(db_path) as store:
            old = store.get_meta("fingerprint")
        if old is not None and old != fp:
            raise UserError(f"{out_dir}: holds results of a different version of campaign "
                            f"{resolved.campaign.name!r} (the campaign, scenario or parameters changed); "
                            f"re-run with --fresh to discard them, or choose another --out")
    if fresh:
        for name in OUTPUTS:
            p = out_dir / name
            if p.is_dir():
                shutil.rmtree(p)
            elif p.exists():
                p.unlink()
    out_dir.mkdir(parents=True, exist_ok=True)
    with ResultsStore(db_path) as store:
        store.set_meta("fingerprint", fp)
    (out_dir / "campaign.yaml").write_text(yaml.safe_dump(resolved.as_dict(), sort_keys=False))


def save_artifacts(out_dir: Path, trial: int, artifacts: dict) -> None:
    if not artifacts:
        return
    d = out_dir / "artifacts"
    d.mkdir(exist_ok=True)
    tmp = d / f"trial_{trial:04d}.tmp.npz"
    np.savez_compressed(tmp, **artifacts)
    os.replace(tmp, d / f"trial_{trial:04d}.npz")


def run_campaign(resolved: Resolved, out_root: Path, workers: int | None = None, fresh: bool = False,
                 on_start: Callable[[int, dict[str, int]], None] | None = None,
                 on_row: Callable[[dict], None] | None = None) -> RunInfo:
    from pebble import ProcessExpired, ProcessPool

    from waiter_cli.campaigns.registry import get_kind

    out_dir = campaign_dir(out_root, resolved)
    prepare(out_dir, resolved, fresh)
    kind = get_kind(resolved.campaign.kind)
    total = resolved.campaign.trials
    store = ResultsStore(out_dir / "trials.db")
    try:
        done = store.done()
        pending = [i for i in range(total) if i not in done]
        if on_start:
            finished = [r["status"] for r in store.rows() if r["trial"] < total]
            on_start(total, {s: finished.count(s) for s in ("pass", "fail", "error")})
        if pending:
            n = max(1, min(workers or os.cpu_count() or 1, len(pending)))
            import multiprocessing

            ctx = multiprocessing.get_context("spawn")
            timeout = resolved.campaign.trial_timeout_s
            with ProcessPool(max_workers=n, max_tasks=1 if kind.fresh_process else 0, context=ctx,
                             initializer=init_worker, initargs=(str(out_dir / "worker.log"),)) as pool:
                futures = {pool.schedule(run_one, args=(resolved, i), timeout=timeout): i for i in pending}
                for fut in as_completed(futures):
                    i = futures[fut]
                    artifacts = {}
                    try:
                        row, artifacts = fut.result()
                    except FutureTimeout:
                        row = error_row(i, resolved.campaign.seed, "timeout", f"trial exceeded {timeout:g} s")
                    except ProcessExpired as exc:
                        row = error_row(i, resolved.campaign.seed, "worker",
                                        f"worker process died (exit code {exc.exitcode})")
                    except Exception as exc:  # e.g. an unpicklable result
                        row = error_row(i, resolved.campaign.seed, "worker", f"{type(exc).__name__}: {exc}")
                    if i < resolved.campaign.keep_artifacts:
                        save_artifacts(out_dir, i, artifacts)
                    store.add(row)
                    if on_row:
                        on_row(row)
        rows = [r for r in store.rows() if r["trial"] < total]
    finally:
        store.close()
    summary = write_outputs(out_dir, resolved.as_dict(), rows, total)
    return RunInfo(out_dir, total, total - len(pending), rows, summary)
