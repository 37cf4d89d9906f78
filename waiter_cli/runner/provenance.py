"""provenance.json: what produced a results folder (waiter version and git commit, the key
packages, Python, the machine, the date, the seeds and the wall time), read by ``waiter report``.

Written by :func:`write_outputs` each time the folder is (re)written. The run's elapsed time is
measured from ``campaign.yaml``, which the driver writes as a run (or a resumed run) starts.
"""

from __future__ import annotations

import json
import math
import os
import platform
import subprocess
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

from waiter_cli.version import __version__

# the packages a result depends on: (shown name, distribution names to try)
PACKAGES = (("numpy", ("numpy",)), ("pybullet", ("pybullet",)), ("open3d", ("open3d", "open3d-cpu")),
            ("pin", ("pin",)), ("ompl", ("ompl",)), ("pydantic", ("pydantic",)), ("scipy", ("scipy",)))
FIELDS = ("waiter_version", "git_commit", "packages", "python", "platform", "cpu_count", "date", "seed",
          "trial_seeds", "trials", "wall_s_trials", "elapsed_s")
GIT_TIMEOUT_S = 3.0


def git_commit(path: Path | None = None) -> str | None:
    """``git rev-parse HEAD`` of the checkout holding ``path`` (default: the waiter package),
    or None when it is not in a git checkout, git is missing or too slow."""
    where = Path(path) if path is not None else Path(__file__).resolve().parents[1]
    try:
        out = subprocess.run(["git", "-C", str(where), "rev-parse", "HEAD"], capture_output=True, text=True,
                             timeout=GIT_TIMEOUT_S, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    sha = out.stdout.strip()
    return sha if out.returncode == 0 and len(sha) >= 7 else None


def package_versions() -> dict[str, str | None]:
    """Installed versions from the package metadata (nothing is imported); None if absent."""
    from importlib.metadata import PackageNotFoundError, version

    out: dict[str, str | None] = {}
    for name, dists in PACKAGES:
        out[name] = None
        for d in dists:
            try:
                out[name] = version(d)
                break
            except PackageNotFoundError:
                continue
    return out


def _wall(rows: list[dict]) -> float:
    total = 0.0
    for r in rows:
        try:
            v = float(r.get("wall_s"))
        except (TypeError, ValueError):
            continue
        total += v if math.isfinite(v) else 0.0
    return round(total, 3)


def provenance(out_dir: Path, resolved_dict: dict, rows: list[dict]) -> dict:
    """The provenance record of a results folder (every key of ``FIELDS``)."""
    started = Path(out_dir) / "campaign.yaml"
    elapsed = round(time.time() - started.stat().st_mtime, 3) if started.exists() else None
    seeds = sorted({int(r["seed"]) for r in rows if isinstance(r.get("seed"), (int, float))})
    return {"waiter_version": __version__, "git_commit": git_commit(), "packages": package_versions(),
            "python": f"{platform.python_implementation()} {platform.python_version()}",
            "platform": platform.platform(), "cpu_count": os.cpu_count(),
            "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "seed": resolved_dict.get("campaign", {}).get("seed"), "trial_seeds": seeds, "trials": len(rows),
            "wall_s_trials": _wall(rows), "elapsed_s": elapsed, "argv": list(sys.argv)}


def write_provenance(out_dir: Path, resolved_dict: dict, rows: list[dict]) -> dict:
    """Write ``out_dir/provenance.json``; returns the record."""
    rec = provenance(out_dir, resolved_dict, rows)
    (Path(out_dir) / "provenance.json").write_text(json.dumps(rec, indent=2) + "\n")
    return rec
