"""Where waiter finds its data folders (campaigns, scenarios, robot models).

A folder of that name in the current directory wins, so users can keep their own
campaigns beside their results; otherwise the folders shipped with the repository are used.
"""

from __future__ import annotations

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]


def data_dirs(name: str) -> list[Path]:
    """Candidate folders called ``name`` in search order (cwd first, then the repo)."""
    found: list[Path] = []
    for root in (Path.cwd(), REPO_ROOT):
        d = (root / name).resolve()
        if d.is_dir() and d not in found:
            found.append(d)
    return found


def robot_models_dir() -> Path:
    return REPO_ROOT / "robot_models"
