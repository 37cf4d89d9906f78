"""The campaign driver: schedule pending trials on a crash-tolerant pool, commit each row,
then write the complete results folder (trials.csv, summary.json, tables, plots).

The runner owns the folder: ``run_campaign`` called from Python leaves the same files as
``waiter run campaign``; the CLI only prints. A killed campaign keeps every committed trial; re-running the same command resumes and
skips them. A changed campaign (different fingerprint) is refused unless ``fresh``. SIGINT
and SIGTERM stop a campaign within a second or two, keeping every row (see :mod:`.interrupts`).
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from waiter_cli.config.resolved import Resolved
from waiter_cli.errors import Interrupted, UserError
from waiter_cli.runner.interrupts import Stop, StopOnSignal
from waiter_cli.runner.store import ResultsStore
from waiter_cli.runner.outputs import write_outputs

OUTPUTS = ("trials.db", "trials.db-wal", "trials.db-shm", "trials.csv", "summary.json", "table.md", "table.tex",
           "tables.json", "provenance.json", "campaign.yaml", "plots", "artifacts", "worker.log")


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
                 on_row: Callable[[dict], None] | None = None, backend: str = "local",
                 backend_options: dict | None = None) -> RunInfo:
    """Run the pending trials of ``resolved`` on ``backend`` (see :mod:`.backends`), commit
    each row as it finishes, then write the results folder.

    The first SIGINT or SIGTERM stops the backend (running trials are terminated), keeps
    every committed row, writes the folder for the rows so far and raises
    :class:`~waiter_cli.errors.Interrupted`; running the same campaign again resumes."""
    from waiter_cli.campaigns.registry import get_kind
    from waiter_cli.runner.backends import make_backend

    out_dir = campaign_dir(out_root, resolved)
    kind = get_kind(resolved.campaign.kind)
    total = resolved.campaign.trials
    options = {"workers": workers, "log_path": str(out_dir / "worker.log"),
               "fresh_process": kind.fresh_process, **(backend_options or {})}
    runner = make_backend(backend, **options)  # a bad backend or scheduler is refused before anything is written
    try:
        prepare(out_dir, resolved, fresh)
        with StopOnSignal() as stop:
            with ResultsStore(out_dir / "trials.db") as store:
                done = store.done()
                pending = [i for i in range(total) if i not in done]
                if on_start:
                    finished = [r["status"] for r in store.rows() if r["trial"] < total]
                    on_start(total, {s: finished.count(s) for s in ("pass", "fail", "error")})
                if pending:
                    _run_pending(runner, resolved, pending, out_dir, store, on_row, stop)
                rows = [r for r in store.rows() if r["trial"] < total]
            summary = write_outputs(out_dir, resolved.as_dict(), rows, total)  # after an interrupt too
    finally:
        runner.close()
    if stop.stopped:
        raise Interrupted(stop.signum, len(rows), total)
    return RunInfo(out_dir, total, total - len(pending), rows, summary)


def _run_pending(runner, resolved: Resolved, pending: list[int], out_dir: Path, store: ResultsStore,
                 on_row: Callable[[dict], None] | None, stop: StopOnSignal) -> None:
    """Commit each finished trial until the backend is done or a signal stops it. Signals
    raise only while armed (waiting for the backend); a commit is held, never cut."""
    finished = runner.run(resolved, pending)
    try:
        try:
            stop.arm()
            for i, row, artifacts in finished:
                with stop.held():
                    if i < resolved.campaign.keep_artifacts:
                        save_artifacts(out_dir, i, artifacts)
                    store.add(row)
                if on_row:
                    on_row(row)
        finally:
            stop.disarm()
    except Stop:
        pass  # the caller sees stop.signum
    finally:
        getattr(finished, "close", lambda: None)()  # a generator: run its cleanup now
        runner.close()  # stops whatever still runs (terminates it after an interrupt or an error)
