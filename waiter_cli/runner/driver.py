"""The campaign driver: schedule pending trials on a crash-tolerant pool, commit each row,
then write the complete results folder (trials.csv, summary.json, tables, plots).

The runner owns the folder: ``run_campaign`` called from Python leaves the same files as
``waiter run campaign``; the CLI only prints. A killed campaign keeps every committed trial; re-running the same command resumes and
skips them. A changed campaign (different fingerprint) is refused unless ``fresh``. SIGINT
and SIGTERM stop a campaign within a second or two, keeping every row (see :mod:`.interrupts`).
``run_many`` runs several campaigns (a sweep's variants) through one backend.

One run per folder: each campaign folder is locked (:mod:`.folderlock`) for the whole run,
so a second run into it is refused in one line naming the holder's pid. A damaged
trials.db is rebuilt from the folder's trials.csv when campaign.yaml shows it is the same
campaign (else refused in one line). The outputs (trials.csv, summary.json, tables, plots)
cover every finished trial in trials.db: ``--trials N`` says how many must exist, a
smaller N never drops finished rows (summary.json then says ``requested: N``). A runner
failure (``RunnerError``: the pool cannot start workers) is never stored as a trial's row.
"""

from __future__ import annotations

import contextlib
import os
import shutil
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from waiter_cli.config.resolved import Resolved
from waiter_cli.errors import Interrupted, UserError
from waiter_cli.runner.folderlock import FolderLock
from waiter_cli.runner.interrupts import Stop, StopOnSignal
from waiter_cli.runner.store import ResultsStore, damage
from waiter_cli.runner.outputs import write_outputs

OUTPUTS = ("trials.db", "trials.db-wal", "trials.db-shm", "trials.csv", "summary.json", "table.md", "table.tex",
           "tables.json", "provenance.json", "campaign.yaml", "plots", "artifacts", "worker.log",
           "trials.db.damaged", "trials.db.damaged-wal", "trials.db.damaged-shm")


@dataclass
class RunInfo:
    out_dir: Path
    total: int
    skipped: int
    rows: list[dict]
    summary: dict = field(default_factory=dict)


def campaign_dir(out_root: Path, resolved: Resolved) -> Path:
    """``out_root/<name>``; a sweep's variant is named ``<sweep>/<variant>``, so its folder is
    ``out_root/<sweep>/<variant>``."""
    out_root = Path(out_root)
    if out_root.exists() and not out_root.is_dir():
        raise UserError(f"--out {out_root}: is a file, expected a folder for results")
    return out_root / resolved.campaign.name


def check_folder(out_dir: Path, resolved: Resolved, fresh: bool) -> str | None:
    """Refuse ``out_dir`` when it holds results of another version of the campaign (unless
    ``fresh``), or a sweep (``sweep.json``) where a single campaign would write. A damaged
    trials.db passes only if :func:`repair` can rebuild it (else one line saying what to do).
    Returns what is wrong with the trials.db (``store.damage``), None when it reads."""
    if resolved.variant is None and (out_dir / "sweep.json").exists():
        raise UserError(f"{out_dir}: holds the variants of a sweep called {resolved.campaign.name!r}; "
                        f"choose another --out for campaign {resolved.campaign.name!r}")
    db_path = out_dir / "trials.db"
    if db_path.exists() and not fresh:
        problem = damage(db_path)
        if problem is not None:
            _repairable(out_dir, resolved, problem)
            return problem
        with ResultsStore(db_path) as store:
            old = store.get_meta("fingerprint")
        if old is not None and old != resolved.fingerprint():
            raise UserError(f"{out_dir}: holds results of a different version of campaign "
                            f"{resolved.campaign.name!r} (the campaign, scenario or parameters changed); "
                            f"re-run with --fresh to discard them, or choose another --out")
    return None


def folder_fingerprint(out_dir: Path) -> str | None:
    """The fingerprint of the campaign in ``out_dir/campaign.yaml`` (``config.resolved.fingerprint_of``),
    or None if there is no readable campaign.yaml."""
    from waiter_cli.config.resolved import fingerprint_of

    try:
        return fingerprint_of(yaml.safe_load((out_dir / "campaign.yaml").read_text()))
    except (OSError, yaml.YAMLError, AttributeError, KeyError, TypeError):
        return None


def _repairable(out_dir: Path, resolved: Resolved, problem: str) -> None:
    """A damaged trials.db can be rebuilt from trials.csv only when that reads and the folder's
    campaign.yaml is this campaign (same fingerprint); else a UserError saying what to do."""
    from waiter_cli.runner.store import csv_rows

    db = out_dir / "trials.db"
    if folder_fingerprint(out_dir) != resolved.fingerprint():
        raise UserError(f"{db}: damaged ({problem}), and {out_dir / 'campaign.yaml'} is missing or of another "
                        "version of the campaign, so trials.csv cannot replace it; re-run with --fresh or "
                        "choose another --out")
    try:
        csv_rows(out_dir / "trials.csv")
    except (OSError, ValueError, KeyError) as exc:
        raise UserError(f"{db}: damaged ({problem}), and {out_dir / 'trials.csv'} cannot replace it "
                        f"({type(exc).__name__}: {exc}); re-run with --fresh or choose another --out") from None


def repair(out_dir: Path, resolved: Resolved, problem: str | None) -> None:
    """Rebuild a trials.db damaged by ``problem`` (:func:`check_folder` found it and checked it
    repairable) from trials.csv, saying so in one line on stderr; the damaged file is kept as
    trials.db.damaged. Nothing when ``problem`` is None."""
    import sys

    from waiter_cli.runner.store import rebuild_from_csv

    if problem is None:
        return
    db = out_dir / "trials.db"
    n = rebuild_from_csv(db, out_dir / "trials.csv", resolved.fingerprint())
    print(f"warning: {db}: damaged ({problem}); rebuilt from trials.csv ({n} trials), the damaged file kept as "
          f"{db.name}.damaged", file=sys.stderr, flush=True)


def remove_outputs(folder: Path, names) -> None:
    """Delete the named files and folders of an earlier run (``--fresh``)."""
    for name in names:
        p = folder / name
        if p.is_dir():
            shutil.rmtree(p)
        elif p.exists():
            p.unlink()


_UNCHECKED = object()


def prepare(out_dir: Path, resolved: Resolved, fresh: bool, problem=_UNCHECKED) -> None:
    """Make ``out_dir`` ready (its lock held): checked, emptied (``fresh``) or repaired, with
    rows that record a runner failure rather than a trial dropped (they run again).
    ``problem`` is what :func:`check_folder` returned when the caller has already checked."""
    from waiter_cli.runner.worker import is_runner_failure

    if problem is _UNCHECKED:
        problem = check_folder(out_dir, resolved, fresh)
    db_path = out_dir / "trials.db"
    if fresh:
        remove_outputs(out_dir, OUTPUTS)
    out_dir.mkdir(parents=True, exist_ok=True)
    repair(out_dir, resolved, problem)
    with ResultsStore(db_path) as store:
        store.set_meta("fingerprint", resolved.fingerprint())
        store.discard([r["trial"] for r in store.rows() if is_runner_failure(r)])
    (out_dir / "campaign.yaml").write_text(yaml.safe_dump(resolved.as_dict(), sort_keys=False))


def save_artifacts(out_dir: Path, trial: int, artifacts: dict, name: str = "trial") -> None:
    """``artifacts/<name>_NNNN.npz``: ``trial`` for a kept trial's artifacts (what the plots
    read), ``motion`` for the recording alone of a later trial that did not pass."""
    if not artifacts:
        return
    d = out_dir / "artifacts"
    d.mkdir(exist_ok=True)
    tmp = d / f"{name}_{trial:04d}.tmp.npz"
    np.savez_compressed(tmp, **artifacts)
    os.replace(tmp, d / f"{name}_{trial:04d}.npz")


def run_campaign(resolved: Resolved, out_root: Path, workers: int | None = None, fresh: bool = False,
                 on_start: Callable[[int, dict[str, int]], None] | None = None,
                 on_row: Callable[[dict], None] | None = None, backend: str = "local",
                 backend_options: dict | None = None) -> RunInfo:
    """Run the pending trials of ``resolved`` on ``backend`` (see :mod:`.backends`), commit
    each row as it finishes, then write the results folder.

    The first SIGINT or SIGTERM stops the backend (running trials are terminated), keeps
    every committed row, writes the folder for the rows so far and raises
    :class:`~waiter_cli.errors.Interrupted`; running the same campaign again resumes."""
    return run_many([resolved], out_root, workers, fresh,
                    on_start=(lambda _, total, done: on_start(total, done)) if on_start else None,
                    on_row=(lambda _, row: on_row(row)) if on_row else None,
                    backend=backend, backend_options=backend_options)[0]


def run_many(campaigns: list[Resolved], out_root: Path, workers: int | None = None, fresh: bool = False,
             on_start: Callable[[int, int, dict[str, int]], None] | None = None,
             on_row: Callable[[int, dict], None] | None = None, backend: str = "local",
             backend_options: dict | None = None, log_path: Path | None = None) -> list[RunInfo]:
    """Run several campaigns (a sweep's variants) through ONE backend: every folder is
    checked before anything is written, then the pending (campaign, trial) jobs of all of
    them are submitted at once (campaign by campaign), so the workers stay busy across
    campaign boundaries; each row is committed to its campaign's store as it finishes, and
    every folder is written at the end (after an interrupt too). ``on_start(k, total, done)``
    and ``on_row(k, row)`` name the campaign by its index; ``log_path`` (default: the first
    campaign's ``worker.log``) gets the workers' C-level output. Interrupts as
    :func:`run_campaign` (the Interrupted counts every campaign's rows)."""
    from waiter_cli.campaigns.registry import get_kind
    from waiter_cli.runner.backends import make_backend

    dirs = [campaign_dir(out_root, r) for r in campaigns]
    fresh_process = any(get_kind(r.campaign.kind).fresh_process for r in campaigns)
    options = {"workers": workers, "log_path": str(log_path or dirs[0] / "worker.log"),
               "fresh_process": fresh_process, **(backend_options or {})}
    runner = make_backend(backend, **options)  # a bad backend or scheduler is refused before anything is written
    totals = [r.campaign.trials for r in campaigns]
    try:
        with contextlib.ExitStack() as locks:
            for d in dirs:  # one run per folder: a second one is refused (exit 2) naming the holder
                locks.enter_context(FolderLock(d))
            problems = [check_folder(d, r, fresh) for d, r in zip(dirs, campaigns)]  # every folder before any is written
            for d, r, problem in zip(dirs, campaigns, problems):
                prepare(d, r, fresh, problem)
            with StopOnSignal() as stop:
                with contextlib.ExitStack() as stack:
                    stores = [stack.enter_context(ResultsStore(d / "trials.db")) for d in dirs]
                    jobs, skipped = [], []
                    for k, (store, total) in enumerate(zip(stores, totals)):
                        done = store.done()
                        pending = [i for i in range(total) if i not in done]
                        skipped.append(total - len(pending))
                        if on_start:
                            finished = [r["status"] for r in store.rows() if r["trial"] < total]
                            on_start(k, total, {s: finished.count(s) for s in ("pass", "fail", "error")})
                        jobs += [(k, i) for i in pending]
                    if jobs:
                        _run_pending(runner, campaigns, jobs, dirs, stores, on_row, stop)
                    rows = [store.rows() for store in stores]  # every finished trial, also beyond --trials
                covered = [len(set(range(total)) | {r["trial"] for r in rs}) for total, rs in zip(totals, rows)]
                infos = [RunInfo(d, n, skip, rs, write_outputs(d, r.as_dict(), rs, n, requested=total))
                         for d, r, n, total, skip, rs in zip(dirs, campaigns, covered, totals, skipped, rows)]
    finally:
        runner.close()
    if stop.stopped:
        raise Interrupted(stop.signum, sum(len(rs) for rs in rows), sum(covered), infos)
    return infos


def _run_pending(runner, campaigns: list[Resolved], jobs: list[tuple[int, int]], dirs: list[Path],
                 stores: list[ResultsStore], on_row: Callable[[int, dict], None] | None, stop: StopOnSignal) -> None:
    """Commit each finished job until the backend is done or a signal stops it. Signals
    raise only while armed (waiting for the backend); a commit is held, never cut."""
    finished = runner.run_jobs([(campaigns[k], i) for k, i in jobs])
    try:
        try:
            stop.arm()
            for j, row, artifacts in finished:
                k, i = jobs[j]
                with stop.held():
                    if i < campaigns[k].campaign.keep_artifacts:
                        save_artifacts(dirs[k], i, artifacts)
                    else:  # a trial that did not pass keeps its motion recording (for waiter replay)
                        save_artifacts(dirs[k], i, {n: a for n, a in artifacts.items() if n.startswith("motion_")},
                                       name="motion")
                    stores[k].add(row)
                if on_row:
                    on_row(k, row)
        finally:
            stop.disarm()
    except Stop:
        pass  # the caller sees stop.signum
    finally:
        getattr(finished, "close", lambda: None)()  # a generator: run its cleanup now
        runner.close()  # stops whatever still runs (terminates it after an interrupt or an error)
