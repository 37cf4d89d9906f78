"""Navigation cores on small synthetic grids: grids, map files, costmaps, global planner,
mapping and scan matching (DWA and the particle filter: test_nav_motion.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from waiter_cli.navigation.costmap import (INSCRIBED, LETHAL, NO_INFO, PHOEBE_FOOTPRINT, Costmap,
                                           circumscribed_radius, inscribed_radius)
from waiter_cli.navigation.grid import (LogOddsMap, OccupancyGrid, cast_rays, occupied_f1,
                                        rasterise_world)
from waiter_cli.navigation.mapio import load_map, read_pgm, save_map
from waiter_cli.navigation.planner import GOAL_TOO_CLOSE, NO_PATH, START_IN_COLLISION, plan
from waiter_cli.navigation.scanmatch import ScanReference, map_points, match, match_scan_to_map, scan_points

# A 6 x 4 m room with two boxes and a round post (shared with test_nav_motion.py).
ROOM_BOXES = [(3, 0, 6.2, 0.1, 0), (3, 4, 6.2, 0.1, 0), (0, 2, 0.1, 4.1, 0), (6, 2, 0.1, 4.1, 0),
              (1.5, 3.0, 0.8, 0.4, 0.3), (4.5, 1.0, 0.5, 0.5, 0)]
ROOM_CIRCLES = [(4.0, 3.0, 0.2)]
ROOM_BOUNDS = (-0.3, -0.3, 6.3, 4.3)


def room(res=0.05) -> OccupancyGrid:
    return rasterise_world(ROOM_BOXES, ROOM_CIRCLES, ROOM_BOUNDS, res)


def circle_poses(n):
    """Poses on a 0.9 m circle around the room centre, heading along it (all free)."""
    a = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([3 + 0.9 * np.sin(a), 2 - 0.9 * np.cos(a), a])


# ---- grid ------------------------------------------------------------------------------
def test_world_cell_conversion_ros_convention():
    g = OccupancyGrid(np.zeros((4, 6), np.int8), 0.5, (-1.0, 2.0, 0.0))
    rc = g.world_to_cell([[-1.0, 2.0], [-0.01, 2.49], [0.3, 3.6], [10.0, 0.0]])
    assert rc.tolist() == [[0, 0], [0, 1], [3, 2], [-4, 22]]  # row grows with y
    assert np.allclose(g.cell_to_world([[0, 0], [3, 2]]), [[-0.75, 2.25], [0.25, 3.75]])
    pts = np.random.default_rng(0).uniform([-1, 2], [2, 4], (100, 2))
    back = g.world_to_cell(g.cell_to_world(g.world_to_cell(pts)))
    assert (back == g.world_to_cell(pts)).all()


def test_rasterise_box_and_circle():
    g = rasterise_world([(1.0, 1.0, 0.5, 0.2, 0.0)], [(2.0, 1.0, 0.1)], (0, 0, 3, 2), 0.05)
    assert g.data.shape == (40, 60)
    occ = g.data == 100
    assert occ[20, 20] and occ[20, 40]  # centres
    assert not occ[20, 14] and not occ[20, 26] and not occ[16, 20] and not occ[24, 20]  # beyond the edges
    assert 10 * 4 <= occ[:, :30].sum() <= 12 * 6  # 0.5 x 0.2 m box: 10 x 4 cells, touched up to 12 x 6
    # a 4 cm column (thinner than a cell) still shows up
    thin = rasterise_world([(1.0, 1.0, 0.042, 0.042, 0.3)], [], (0, 0, 2, 2), 0.05)
    assert (thin.data == 100).sum() >= 1


def test_cast_rays_known_distances():
    g = room()
    r = cast_rays(g, (3.0, 2.0, 0.0), np.array([0.0, np.pi / 2, np.pi, -np.pi / 2]), 10.0)
    # walls' inner faces: x 5.95 / 0.05, y 3.95 / 0.05 (the post at (4, 3) is off these rays)
    assert np.allclose(r, [2.95, 1.95, 2.95, 1.95], atol=0.05)
    assert cast_rays(g, (3.0, 2.0, 0.0), np.array([0.0]), 1.0)[0] == 1.0  # nothing within 1 m


# ---- map files -------------------------------------------------------------------------
def test_map_round_trip_identical_cells(tmp_path):
    rng = np.random.default_rng(3)
    data = rng.choice(np.array([-1, 0, 100], np.int8), size=(37, 53), p=[0.3, 0.5, 0.2])
    data[-1, 0] = 100  # top-left of the image
    g = OccupancyGrid(data, 0.05, (-5.125, -11.05, 0.0))
    pgm, yml = save_map(g, tmp_path / "maps" / "cafe")
    assert pgm.name == "cafe.pgm" and yml.name == "cafe.yaml"
    text = yml.read_text()
    for line in ("image: cafe.pgm", "resolution: 0.05", "origin: [-5.125, -11.05, 0.0]", "negate: 0",
                 "occupied_thresh: 0.65", "free_thresh: 0.196", "mode: trinary"):
        assert line in text
    assert pgm.read_bytes().startswith(b"P5")
    img = read_pgm(pgm)
    assert img.shape == (37, 53) and set(np.unique(img)) <= {0, 205, 254}
    assert img[0, 0] == 0  # image row 0 = the map's top (largest y)
    assert (img[::-1] == np.where(data == 100, 0, np.where(data == 0, 254, 205))).all()
    back = load_map(yml)
    assert back.data.dtype == np.int8 and (back.data == data).all()
    assert back.resolution == 0.05 and back.origin == (-5.125, -11.05, 0.0)


def test_map_load_ascii_pgm_with_comment(tmp_path):
    (tmp_path / "m.pgm").write_text("P2\n# comment\n3 2\n255\n0 254 205\n254 254 0\n")
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 0.1\norigin: [1.0, 2.0, 0.0]\n"
                                     "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    g = load_map(tmp_path / "m.yaml")
    assert g.data.tolist() == [[0, 0, 100], [100, 0, -1]]


# ---- costmap ---------------------------------------------------------------------------
def test_footprint_radii():
    assert inscribed_radius(PHOEBE_FOOTPRINT) == pytest.approx(0.278)
    assert circumscribed_radius(PHOEBE_FOOTPRINT) == pytest.approx(math.hypot(0.045, 0.46))
    assert inscribed_radius([[1, 1], [-1, 1], [-1, -1], [1, -1]]) == pytest.approx(1.0)


def test_inflation_distances():
    cm = Costmap.empty((41, 41), 0.05, (0.0, 0.0))
    cm.mark_points([[1.025, 1.025]])  # the centre cell (20, 20)
    cm.inflate(inscribed_radius=0.2, inflation_radius=0.5, cost_scaling=5.0)
    c = cm.costs
    assert c[20, 20] == LETHAL
    assert c[20, 23] == INSCRIBED and c[20, 24] == INSCRIBED  # d 0.15, 0.2 (<= inscribed)
    assert c[17, 17] == int(252 * math.exp(-5 * (math.hypot(3, 3) * 0.05 - 0.2)))  # d 0.212
    assert c[20, 25] == int(252 * math.exp(-5 * (0.25 - 0.2)))  # 196
    assert c[23, 24] == int(252 * math.exp(-5 * (0.25 - 0.2)))  # (3, 4) cells: d 0.25
    assert c[20, 26] == int(252 * math.exp(-5 * 0.1)) == 152
    assert c[20, 30] == int(252 * math.exp(-5 * 0.3)) == 56
    assert c[20, 31] == 0 and c[20, 40] == 0 and c[0, 0] == 0
    rr, cc = np.mgrid[:41, :41]
    d = np.hypot(rr - 20, cc - 20) * 0.05
    assert (c[d > 0.5 + 1e-9] == 0).all() and (c[(d > 0) & (d <= 0.2 + 1e-9)] == INSCRIBED).all()
    ring = (d > 0.2 + 1e-9) & (d <= 0.5 + 1e-9)
    assert (c[ring] == (252 * np.exp(-5 * (d[ring] - 0.2))).astype(np.uint8)).all()
    assert (c[ring] >= 1).all() and (c[ring] <= 252).all()


def test_obstacle_layer_mark_clear_cloud_window():
    g = OccupancyGrid(np.zeros((60, 60), np.int8), 0.05, (0.0, 0.0, 0.0))
    g.data[:, 0] = 100
    cm = Costmap.from_grid(g)  # Phoebe's inscribed radius, inflation 0.35, scaling 5
    assert cm.costs[30, 0] == LETHAL and cm.costs[30, 5] == INSCRIBED and cm.costs[30, 8] == 0
    cloud = np.array([[2.0, 1.0, 0.76], [2.0, 2.0, 0.0], [1.0, 2.0, 3.0], [2.6, 1.5, 0.5]])
    assert cm.mark_cloud(cloud, min_z=0.05, max_z=1.2, origin=(1.5, 1.5), max_range=1.0) == 1  # the table top
    cm.inflate()
    assert cm.cost_at([[2.0, 1.0]])[0] == LETHAL and cm.cost_at([[2.0, 2.0]])[0] < LETHAL
    # a LiDAR scan from (1.5, 1.0) that sees through (2.0, 1.0): the mark is cleared, the wall is kept
    cm.update_from_scan((1.5, 1.0, 0.0), np.array([1.2, 1.5]), np.array([0.0, np.pi]), 30.0)
    assert cm.cost_at([[2.0, 1.0]])[0] < INSCRIBED
    assert cm.cost_at([[2.7, 1.0]])[0] == LETHAL and cm.costs[20, 0] == LETHAL
    w = cm.window((0.5, 1.5), 1.0)  # centre cell (30, 10): rows 20..39, columns 0..19
    assert w.costs.shape == (20, 20) and w.origin == pytest.approx((0.0, 1.0))
    assert (w.costs == cm.costs[20:40, 0:20]).all() and (w.distance == cm.distance[20:40, 0:20]).all()
    edge = cm.window((0.0, 0.0), 1.0)  # half off the map
    assert (edge.costs[:10, :] == NO_INFO).all() and (edge.costs[10:, 10] == LETHAL).all()
    assert cm.footprint_cost((1.5, 1.5, 0.0)) == 0
    assert cm.footprint_cost((0.4, 1.5, 0.0)) == INSCRIBED  # rear edge 10 cm from the wall, not on it
    assert cm.footprint_cost((0.3, 1.5, 0.0)) == LETHAL  # the rear edge (x 0.022) over the wall
    assert cm.footprint_cost((0.2, 1.5, 0.0)) == NO_INFO  # partly off the map


# ---- global planner --------------------------------------------------------------------
def corridor_with_gap(res=0.1):
    """30 x 40 cells; a wall in column 20 with a one-cell gap at row 5."""
    cm = Costmap.empty((30, 40), res, (0.0, 0.0))
    cm.static[:, 20] = True
    cm.static[5, 20] = False
    cm.inflate(0.0, 0.0, 5.0)  # no inflation: exact geometry
    return cm


def octile(a, b):
    dr, dc = abs(a[0] - b[0]), abs(a[1] - b[1])
    return max(dr, dc) + (math.sqrt(2) - 1) * min(dr, dc)


def test_planner_known_shortest_path_and_astar_agrees():
    cm = corridor_with_gap()
    s, g = (25, 5), (22, 35)
    sxy, gxy = ((s[1] + 0.5) * 0.1, (s[0] + 0.5) * 0.1), ((g[1] + 0.5) * 0.1, (g[0] + 0.5) * 0.1)
    # no corner cutting: the gap is crossed straight, (5, 19) -> (5, 20) -> (5, 21)
    cells = octile(s, (5, 19)) + 2 + octile((5, 21), g)
    d = plan(cm, sxy, gxy, "dijkstra")
    a = plan(cm, sxy, gxy, "astar")
    for r in (d, a):
        assert r.ok and r.reason == ""
        assert r.cost == pytest.approx(66 * cells, rel=1e-9)
        assert abs(r.length_m - cells * 0.1) < 0.1
        assert [5, 20] in r.cells.tolist()
        assert np.allclose(r.path[0], sxy) and np.allclose(r.path[-1], gxy)
    assert a.cost == pytest.approx(d.cost, rel=1e-12)
    assert abs(a.length_m - d.length_m) < 0.1
    assert a.expansions < d.expansions
    # free space: the straight line
    free = Costmap.empty((20, 20), 0.1, (0.0, 0.0), inflation_radius=0.0)
    r = plan(free, (0.05, 0.05), (1.85, 0.05), "astar")
    assert r.ok and r.length_m == pytest.approx(1.8) and len(r.path) == 19


def test_planner_refusals():
    g = OccupancyGrid(np.zeros((60, 100), np.int8), 0.05, (0.0, 0.0, 0.0))
    g.data[:, 50] = 100  # a wall at x 2.5..2.55
    cm = Costmap.from_grid(g)
    r = plan(cm, (1.0, 1.5), (2.3, 1.5))  # 0.2 m from the wall < 0.278 inscribed
    assert not r.ok and r.reason == GOAL_TOO_CLOSE
    assert GOAL_TOO_CLOSE == "goal in the inflated zone of an obstacle (too close to a wall or table)"
    assert plan(cm, (2.4, 1.5), (1.0, 1.5)).reason == START_IN_COLLISION
    r = plan(cm, (1.0, 1.5), (4.0, 1.5), "astar")
    assert not r.ok and r.reason == NO_PATH and r.expansions > 0
    assert plan(cm, (1.0, 1.5), (1.0, 1.5)).ok  # start == goal
    assert plan(cm, (1.0, 1.5), (9.0, 1.5)).reason == "goal outside the map"
    assert plan(cm, (1.0, 1.5), (1.8, 1.5)).ok  # 0.7 m from the wall: fine


def test_planner_prefers_low_cost_cells():
    cm = Costmap.from_grid(room())
    r = plan(cm, (0.8, 2.0), (5.2, 2.0))
    assert r.ok
    costs = cm.cost_at(r.path)
    assert (costs < INSCRIBED).all()


# ---- mapping and scan matching ---------------------------------------------------------
ANGLES = np.linspace(-0.75 * np.pi, 0.75 * np.pi, 1081)


def test_log_odds_mapping_f1():
    truth = room()
    rng = np.random.default_rng(0)
    m = LogOddsMap.from_bounds(ROOM_BOUNDS, 0.05)
    for p in circle_poses(24):
        m.integrate_scan(p, cast_rays(truth, p, ANGLES, 10.0) + rng.normal(0, 0.01, ANGLES.size), ANGLES, 10.0)
    grid = m.to_occupancy()
    assert set(np.unique(grid.data)) == {-1, 0, 100}
    # recall over the walls' and boxes' visible faces (insides of boxes are never seen)
    f = occupied_f1(grid, truth, tolerance_cells=1, observed_only=True)
    assert f.f1 >= 0.95 and f.precision >= 0.95, f
    assert occupied_f1(grid, truth).precision == f.precision
    assert occupied_f1(truth, truth).f1 == 1.0
    assert (m.logodds <= m.l_max).all() and (m.logodds >= m.l_min).all()


def test_scan_match_recovers_offset():
    truth = room()
    rng = np.random.default_rng(1)
    true = np.array([3.0, 2.0, 0.4])
    r = cast_rays(truth, true, ANGLES, 10.0) + rng.normal(0, 0.01, ANGLES.size)
    ref = ScanReference(map_points(truth))
    pose, res = match_scan_to_map(ref, true + [0.12, -0.08, 0.06], r, ANGLES, 10.0)
    assert res.ok, res
    assert np.hypot(*(pose[:2] - true[:2])) < 0.03 and abs(pose[2] - true[2]) < 0.02
    # scan to scan: the same corner seen twice, second view shifted
    pts = scan_points(true, r, ANGLES, 10.0)
    c, s = math.cos(0.05), math.sin(0.05)
    moved = pts @ np.array([[c, -s], [s, c]]).T + [0.07, 0.04]
    dx, dy, dyaw, ok = match(moved, pts)
    assert ok and abs(dyaw + 0.05) < 0.005
    back = moved @ np.array([[math.cos(dyaw), -math.sin(dyaw)], [math.sin(dyaw), math.cos(dyaw)]]).T + [dx, dy]
    assert np.abs(back - pts).max() < 0.01
    assert not match(pts[:5], pts).ok


def test_scan_match_keeps_the_guess_along_a_degenerate_direction():
    """Two long parallel walls (a corridor) fix y and the heading, not x: the degeneracy-aware
    match corrects y and leaves x at the guess whatever clutter the map lacks pulls on it; the
    plain match lets that clutter move x."""
    rng = np.random.default_rng(3)
    xs = np.arange(-6.0, 6.0, 0.02)
    walls = np.concatenate([np.column_stack([xs, np.full_like(xs, 1.0)]), np.column_stack([xs, np.full_like(xs, -1.0)])])
    scan = walls[np.abs(walls[:, 0]) < 4.0] + rng.normal(0, 0.005, (int((np.abs(walls[:, 0]) < 4.0).sum()), 2))
    clutter = np.column_stack([np.full(6, 0.6), np.linspace(-0.05, 0.05, 6)])  # a post, 8 cm off on the map
    ref = ScanReference(np.concatenate([walls, clutter - [0.08, 0.0]]))
    guess = np.concatenate([scan, clutter]) + [0.0, 0.05]  # 5 cm off across the corridor
    res = match(guess, ref, max_corr_dist=0.15, min_constraint=10.0)
    assert res.ok and abs(res.dy + 0.05) < 0.005 and abs(res.dx) < 1e-6, res
    plain = match(guess, ref, max_corr_dist=0.15)
    assert plain.ok and abs(plain.dx) > 0.02, plain


def test_mapping_with_noisy_odometry_and_scan_matching():
    truth = room()
    rng = np.random.default_rng(2)
    poses = circle_poses(40)
    m = LogOddsMap.from_bounds(ROOM_BOUNDS, 0.05)
    est, errs = poses[0].copy(), []
    for i, p in enumerate(poses):
        r = cast_rays(truth, p, ANGLES, 10.0) + rng.normal(0, 0.01, ANGLES.size)
        if i:  # odometry increment with 3-5 % scale error and noise, composed onto the estimate
            q = poses[i - 1]
            c, s = math.cos(q[2]), math.sin(q[2])
            d = np.array([c * (p[0] - q[0]) + s * (p[1] - q[1]), -s * (p[0] - q[0]) + c * (p[1] - q[1]), p[2] - q[2]])
            d = d * [1.03, 1.03, 1.05] + rng.normal(0, 0.005, 3)
            ce, se = math.cos(est[2]), math.sin(est[2])
            est = est + [ce * d[0] - se * d[1], se * d[0] + ce * d[1], d[2]]
            est, res = match_scan_to_map(m, est, r, ANGLES, 10.0)
            assert res.ok, (i, res)
        m.integrate_scan(est, r, ANGLES, 10.0)
        errs.append(np.hypot(*(est[:2] - p[:2])))
    assert max(errs) < 0.06
    assert occupied_f1(m.to_occupancy(), truth, observed_only=True).f1 >= 0.95


def test_point_map_surface_points_are_unbiased_by_the_voxel_lattice():
    """The ICP reference's surface points of a noisy wall lie on the wall wherever the wall
    falls in the voxel lattice (plain voxel means are pulled to their voxel's centre: rows up
    to 4 cm off, a mean bias up to 9 mm, which walked the mapping estimate by 16 mm)."""
    from waiter_cli.navigation.scanmatch import PointMap

    rng = np.random.default_rng(0)
    for yaw in (0.0, 0.3):
        nrm = np.array([math.cos(yaw), math.sin(yaw)])
        tan = np.array([-nrm[1], nrm[0]])
        for off in (0.0, 0.01, 0.02, 0.03, 0.04):  # where the wall falls in a 5 cm voxel
            t, e = rng.uniform(-1, 1, 20000), rng.normal(0, 0.02, 20000)  # Hokuyo: sigma 2 cm
            pm = PointMap(0.05)
            pm.add((1.0 + off + e)[:, None] * nrm + t[:, None] * tan)
            q = pm.points(2)
            dn = q[np.abs(q @ tan) < 0.8] @ nrm - (1.0 + off)
            assert abs(dn.mean()) < 0.002 and dn.std() < 0.005, (yaw, off, dn.mean(), dn.std())
            assert pm.means(2).shape == q.shape
