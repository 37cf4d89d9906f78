"""The navigation map in its own frame (issue 15 item 3): goals are in the map frame, the
map's registration file says where that frame lies in the world, and a broken one is bad input."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np

from helpers import cli, run
from waiter_cli.navigation.mapframe import MapFrame

MAPS = Path(__file__).resolve().parents[1] / "scenarios" / "maps"


def test_poses_go_onto_the_map_and_back():
    f = MapFrame(frame=(2.0, 5.38, math.pi / 2), content=(2.0, 5.396, math.pi / 2), registered=True)
    world = (0.9, 2.7, 1.0)
    m = f.to_map(world)
    assert np.allclose(f.to_world(m), world)
    assert np.allclose(m, (-2.68, 1.1, 1.0 - math.pi / 2))
    # the map's drawing puts the same map point 16 mm further along the start heading
    assert math.isclose(f.map_error_m(m), 0.016, abs_tol=1e-9)
    assert np.allclose(f.points_to_map([world[:2]])[0], m[:2])


def test_a_map_without_a_registration_is_taken_to_be_in_the_world_frame(tmp_path):
    f = MapFrame.load(tmp_path / "none.json")
    assert not f.registered and f.to_map((1.0, 2.0, 0.5)) == (1.0, 2.0, 0.5)


def test_the_shipped_map_is_in_the_start_poses_frame():
    """`waiter map cafe` starts at scenarios/cafe.yaml's pose (2.0, 5.38, pi/2): that is the
    shipped map's frame, and Table 7's map-frame goal is the thesis's world goal."""
    f = MapFrame.load(MAPS / "cafe.json")
    assert f.registered
    assert np.allclose(f.frame, (2.0, 5.38, math.pi / 2), atol=1e-3)
    gx, gy, gyaw = f.to_world((-0.13, 0.0, 0.0))
    assert math.hypot(gx - 2.0, gy - 5.25) < 1e-3 and abs(gyaw - math.pi / 2) < 1e-3
    # the map's own error: best fit and start frame a few cm apart at most
    assert f.map_error_m((-0.13, 0.0)) < 0.05


def test_a_broken_registration_file_is_bad_input(tmp_path):
    for ext in ("yaml", "pgm"):
        shutil.copy(MAPS / f"cafe.{ext}", tmp_path / f"mine.{ext}")
    (tmp_path / "mine.json").write_text('{"registration": {"best": {"x": 1}}}')
    f = tmp_path / "nav.yaml"
    f.write_text(f"name: nav\nkind: navigation\nscenario: nav_cafe\ntrials: 1\nseed: 1\n"
                 f"params:\n  map: {tmp_path / 'mine.yaml'}\n")
    res = run(f, "--out", tmp_path / "out")
    assert res.exit_code == 2, res.output
    line = res.output.strip().splitlines()[-1]
    assert "mine.json" in line and "registration" in line, res.output
    assert "Traceback" not in res.output
    res = cli("validate", f)
    assert res.exit_code == 2 and "mine.json" in res.output, res.output


def test_the_shipped_map_brings_its_surface_points_and_a_broken_file_is_bad_input(tmp_path):
    from waiter_cli.campaigns.navigation.maps import load_nav_map
    from waiter_cli.config.resolve import load_world

    nav = load_nav_map("", load_world("cafe"))
    assert nav.surface is not None and nav.surface.shape[1] == 2 and len(nav.surface) > 1000
    # the points lie on the map's walls: most within a cell of an occupied cell
    occ = nav.grid.data[tuple(nav.grid.world_to_cell(nav.surface).T)] >= 65
    assert occ.mean() > 0.8
    for ext in ("yaml", "pgm", "json"):
        shutil.copy(MAPS / f"cafe.{ext}", tmp_path / f"mine.{ext}")
    np.save(tmp_path / "mine.points.npy", np.zeros((4, 3)))
    f = tmp_path / "nav.yaml"
    f.write_text(f"name: nav\nkind: navigation\nscenario: nav_cafe\ntrials: 1\nseed: 1\n"
                 f"params:\n  map: {tmp_path / 'mine.yaml'}\n")
    res = run(f, "--out", tmp_path / "out")
    assert res.exit_code == 2 and "mine.points.npy" in res.output.strip().splitlines()[-1], res.output


def test_many_poses_go_onto_the_map_as_one_does():
    f = MapFrame(frame=(2.0, 5.38, math.pi / 2), content=(2.0, 5.396, math.pi / 2), registered=True)
    poses = np.array([(0.9, 2.7, 1.0), (2.0, 5.25, -3.0), (-1.0, 0.0, 3.1)])
    assert np.allclose(f.poses_to_map(poses), [f.to_map(q) for q in poses])
    assert f.poses_to_map(np.zeros((0, 3))).shape == (0, 3)
