"""Where waiter finds its data folders (campaigns, scenarios, robot models, suites).

A folder of that name in the current directory wins, so users can keep their own
campaigns beside their results; otherwise the folders shipped with waiter are used: the
package data ``waiter_cli/_data/`` (symlinks to the top-level folders in the repository,
copied files in an installed wheel), found with :mod:`importlib.resources`.
"""

from __future__ import annotations

import functools
from importlib import resources
from pathlib import Path

# The source checkout (meaningful in an editable install only: tests and benchmarks use it
# to reach repository files). Nothing at run time reads from it; see shipped_root().
REPO_ROOT = Path(__file__).resolve().parents[1]


@functools.lru_cache(maxsize=1)
def shipped_root() -> Path:
    """The folder holding waiter's shipped ``campaigns/``, ``scenarios/``, ``robot_models/``
    and ``suites/``: ``waiter_cli/_data`` of the installed package."""
    return Path(str(resources.files("waiter_cli._data")))


def data_dirs(name: str) -> list[Path]:
    """Candidate folders called ``name`` in search order (cwd first, then the shipped data)."""
    found: list[Path] = []
    for root in (Path.cwd(), shipped_root()):
        d = (root / name).resolve()
        if d.is_dir() and d not in found:
            found.append(d)
    return found


def named_files(ref: str, folders: tuple[str, ...]) -> list[Path]:
    """The files a bare name (``perception``, ``perception.yaml``) stands for: the first
    NAME.yaml / NAME.yml of each folder in ``folders`` (searched as :func:`data_dirs`);
    empty for a path with a folder in it."""
    if len(Path(ref).parts) != 1:
        return []
    stem = Path(ref).stem if Path(ref).suffix in (".yaml", ".yml") else ref
    found: list[Path] = []
    for folder in folders:
        hit = next((d / f"{stem}{ext}" for d in data_dirs(folder) for ext in (".yaml", ".yml")
                    if is_file(d / f"{stem}{ext}")), None)
        if hit is not None:
            found.append(hit)
    return found


def robot_models_dir() -> Path:
    """The shipped robot and tray models (URDFs, ``trays.yaml``)."""
    return (shipped_root() / "robot_models").resolve()


# label -> local copy of a file the driver read (a kind's ``input_files``, e.g. the map),
# set in the trial processes of backends whose workers may run on other machines (dask)
_shipped_inputs: dict[str, Path] | None = None


def use_shipped_inputs(files: dict[str, Path] | None) -> None:
    """Make trials read the driver's copies of their input files (None: look them up here)."""
    global _shipped_inputs
    _shipped_inputs = None if files is None else dict(files)


def shipped_inputs() -> dict[str, Path] | None:
    """The driver's input files shipped with the campaign (label -> local path), or None when
    trials run where the campaign was loaded and look their files up themselves."""
    return _shipped_inputs


def is_file(p: Path) -> bool:
    """``p.is_file()``, False for a path the file system cannot even look up (e.g. too long)."""
    try:
        return Path(p).is_file()
    except (OSError, ValueError):  # ValueError: an embedded NUL byte
        return False
