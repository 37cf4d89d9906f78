"""Negative control (issue 15, c): the navigation error is earned from the map. The same short
drive on the shipped map shifted 0.10 m in x ends about 0.10 m off in the world frame; on
the map as made it ends within a few mm."""

from __future__ import annotations

import csv
import re
from pathlib import Path

from helpers import run

DRIVE = """\
name: nav_shift
kind: navigation
scenario: nav_cafe
trials: 1
seed: 11
params:
  goal: {{x: 0.9, y: 2.7, yaw: 1.0}}
  map: {map}
"""


def _shifted_map(folder: Path, dx: float) -> Path:
    src = Path(__file__).resolve().parents[1] / "scenarios" / "maps"
    text = (src / "cafe.yaml").read_text()
    m = re.search(r"origin: \[([-\d.]+), ([-\d.]+), ([-\d.]+)\]", text)
    ox = float(m.group(1)) + dx
    out = folder / "cafe_shifted.yaml"
    out.write_text(text.replace(m.group(0), f"origin: [{ox}, {m.group(2)}, {m.group(3)}]")
                   .replace("image: cafe.pgm", f"image: {src / 'cafe.pgm'}"))
    return out


def _error_mm(tmp_path, name, map_path) -> float:
    f = tmp_path / f"{name}.yaml"
    f.write_text(DRIVE.format(map=map_path))
    res = run(f, "--out", tmp_path / name, "--workers", 1)
    assert res.exit_code in (0, 1), res.output
    row = next(csv.DictReader(open(tmp_path / name / "nav_shift" / "trials.csv")))
    assert row["collisions"] == "0", row
    return float(row["pos_error_mm"])


def test_a_map_shifted_by_10_cm_shifts_the_world_frame_error_by_10_cm(tmp_path):
    made = _error_mm(tmp_path, "made", Path(__file__).resolve().parents[1] / "scenarios" / "maps" / "cafe.yaml")
    shifted = _error_mm(tmp_path, "shifted", _shifted_map(tmp_path, 0.10))
    assert made < 20.0, made
    assert 70.0 < shifted - made < 130.0, (made, shifted)
