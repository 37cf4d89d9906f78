"""DWA local planner driving a simulated unicycle; AMCL-like particle filter convergence."""

from __future__ import annotations

import numpy as np
import pytest

from test_nav_core import room  # noqa: E402  (tests/ is on sys.path, as for synthetic_tray)
from waiter_cli.navigation.costmap import LETHAL, Costmap
from waiter_cli.navigation.dwa import DWAParams, DWAPlanner, angle_diff, rollout
from waiter_cli.navigation.grid import cast_rays, rasterise_world
from waiter_cli.navigation.localisation import ParticleFilter, wrap
from waiter_cli.navigation.planner import plan


def corridor(blocked: bool) -> Costmap:
    """A 3 m wide, 8 m long corridor; optionally a wall across it at x 3.9..4.1."""
    boxes = [(3, 0, 8, 0.1, 0), (3, 3, 8, 0.1, 0), (-1, 1.5, 0.1, 3, 0), (7, 1.5, 0.1, 3, 0)]
    if blocked:
        boxes.append((4.0, 1.5, 0.2, 3.0, 0))
    return Costmap.from_grid(rasterise_world(boxes, [], (-1.2, -0.2, 7.2, 3.2), 0.05))


def drive(dwa: DWAPlanner, cm: Costmap, pose, path, goal_yaw, steps: int):
    """Integrate the commands on a unicycle whose velocity follows them within the
    acceleration limits; returns the poses, the last command, and every footprint cost."""
    p = dwa.p
    dt = 1.0 / p.controller_frequency
    pose, vel = np.asarray(pose, float), np.zeros(2)
    poses, costs, cmd = [pose], [], None
    for _ in range(steps):
        cmd = dwa.compute(pose, vel, path, cm, goal_yaw)
        if cmd.goal_reached:
            break
        vel = np.array([np.clip(cmd.v, vel[0] - p.acc_x * dt, vel[0] + p.acc_x * dt),
                        np.clip(cmd.w, vel[1] - p.acc_theta * dt, vel[1] + p.acc_theta * dt)])
        pose = rollout(pose, [vel[0]], [vel[1]], [dt])[0, 0]
        poses.append(pose)
        costs.append(cm.footprint_cost(pose))
        if cmd.blocked and np.abs(vel).max() < 1e-9:
            break
    return np.array(poses), cmd, np.array(costs)


def test_dwa_reaches_goal_on_straight_path():
    cm = corridor(blocked=False)
    r = plan(cm, (0.0, 1.5), (4.0, 1.5))
    assert r.ok
    dwa = DWAPlanner()
    poses, cmd, costs = drive(dwa, cm, (0.0, 1.5, 0.3), r.path, goal_yaw=0.0, steps=300)
    assert cmd.goal_reached and cmd.ok and cmd.reason == "goal reached"
    end = poses[-1]
    assert np.hypot(end[0] - 4.0, end[1] - 1.5) <= dwa.p.xy_goal_tolerance + 0.01
    assert abs(angle_diff(end[2], 0.0)) <= dwa.p.yaw_goal_tolerance
    assert (costs < LETHAL).all()
    speeds = np.hypot(*np.diff(poses[:, :2], axis=0).T) * dwa.p.controller_frequency
    assert speeds.max() <= dwa.p.max_vel_x + 1e-9 and speeds.max() > 0.5  # cruised near 0.6 m/s
    assert len(poses) < 150  # about 10 s for 4 m


def test_dwa_rotates_in_place_to_goal_yaw():
    cm = corridor(blocked=False)
    dwa = DWAPlanner()
    poses, cmd, _ = drive(dwa, cm, (2.0, 1.5, 0.0), [(2.0, 1.5)], goal_yaw=2.0, steps=100)
    assert cmd.goal_reached
    assert np.hypot(*(poses[-1, :2] - [2.0, 1.5])) < 1e-9  # never translated
    assert abs(angle_diff(poses[-1, 2], 2.0)) <= 0.05


def test_dwa_stops_before_an_obstacle_on_the_path():
    cm = corridor(blocked=True)
    path = np.array([[0.0, 1.5], [5.5, 1.5]])  # planned before the wall appeared
    dwa = DWAPlanner()
    poses, cmd, costs = drive(dwa, cm, (1.0, 1.5, 0.0), path, goal_yaw=None, steps=400)
    assert (costs < LETHAL).all()  # the footprint never touched the wall
    assert poses[:, 0].max() + 0.278 < 3.9  # the front stayed before the wall's face
    assert cmd.blocked and not cmd.ok and (cmd.v, cmd.w) == (0.0, 0.0)
    assert cmd.reason.startswith("blocked")
    assert poses[-1, 0] > 3.0  # it did drive up to the wall first


def test_dwa_threads_a_tight_gap_without_contact():
    """A table 0.56 m square leaves a 1.27 m gap to the wall for the 0.92 m wide footprint.
    The thesis's inflation (0.35 < circumscribed 0.46) lets the global path pass where the
    arms cannot, so the robot stops short (blocked, no contact); with inflation 0.6 and
    ROS's default occdist_scale 0.01 it passes."""
    boxes = [(3, 0, 6.2, 0.1, 0), (3, 3, 6.2, 0.1, 0), (0, 1.5, 0.1, 3.1, 0), (6, 1.5, 0.1, 3.1, 0),
             (3.0, 1.6, 0.56, 0.56, 0)]
    grid = rasterise_world(boxes, [], (-0.3, -0.3, 6.3, 3.3), 0.05)
    thesis = Costmap.from_grid(grid)
    r = plan(thesis, (0.8, 1.0), (5.2, 1.0), "astar")
    poses, cmd, costs = drive(DWAPlanner(), thesis, (0.8, 1.0, 0.0), r.path, 0.0, 400)
    assert (costs < LETHAL).all() and cmd.blocked and poses[-1, 0] < 3.0
    tuned = Costmap.from_grid(grid, inflation_radius=0.6)
    r = plan(tuned, (0.8, 1.0), (5.2, 1.0), "astar")
    poses, cmd, costs = drive(DWAPlanner(DWAParams(occdist_bias=0.01)), tuned, (0.8, 1.0, 0.0), r.path, 0.0, 400)
    assert cmd.goal_reached and (costs < LETHAL).all()
    assert np.hypot(poses[-1, 0] - 5.2, poses[-1, 1] - 1.0) <= 0.06


def test_dwa_blocked_when_boxed_in_and_params():
    p = DWAParams()
    assert (p.max_vel_x, p.min_vel_x, p.max_rot, p.min_rot, p.acc_x, p.acc_theta) == (0.6, 0.0, 2.0, 0.3, 2.0, 4.0)
    assert (p.vx_samples, p.vth_samples, p.path_bias, p.goal_bias, p.occdist_bias) == (20, 40, 32.0, 20.0, 0.55)
    assert (p.xy_goal_tolerance, p.yaw_goal_tolerance, p.controller_frequency) == (0.05, 0.05, 10.0)
    box = [(1.0, 0.55, 2.0, 0.1, 0), (1.0, -0.55, 2.0, 0.1, 0), (0.4, 0.0, 0.1, 1.2, 0), (1.6, 0.0, 0.1, 1.2, 0)]
    cm = Costmap.from_grid(rasterise_world(box, [], (-0.5, -1.0, 2.5, 1.0), 0.05))
    cmd = DWAPlanner().compute((1.0, 0.0, 0.0), (0.0, 0.0), [(1.0, 0.0), (3.0, 0.0)], cm)
    assert cmd.blocked and cmd.reason == "blocked: no valid trajectory"


# ---- particle filter -------------------------------------------------------------------
BEAMS = np.linspace(-0.75 * np.pi, 0.75 * np.pi, 361)


def run_pf(model: str, seed: int, steps: int = 40):
    """Robot on a 0.9 m circle in the room; odometry with 1.5 % noise per step; the filter
    starts 0.3 m and 0.3 rad off with a 0.3 m / 0.3 rad spread."""
    grid = room()
    pf = ParticleFilter(grid, 500, np.random.default_rng(seed), model=model)
    true = np.array([3.0, 1.1, 0.0])
    pf.init_pose(true + [0.3 * np.cos(1.0), 0.3 * np.sin(1.0), 0.3], np.diag([0.09, 0.09, 0.09]))
    noise = np.random.default_rng(seed + 100)
    odom, errors = true.copy(), []
    for _ in range(steps):
        new = true + [0.1 * np.cos(true[2]), 0.1 * np.sin(true[2]), 0.1 / 0.9]
        odom = odom + (new - true) * (1.0 + noise.normal(0, 0.015, 3))
        true = new
        ranges = cast_rays(grid, true, BEAMS, 10.0) + noise.normal(0, 0.01, BEAMS.size)
        if pf.step(odom, ranges, BEAMS, 10.0):
            e = pf.estimate()
            errors.append((np.hypot(*(e.mean[:2] - true[:2])), abs(float(wrap(e.mean[2] - true[2])))))
    return pf, np.array(errors)


@pytest.mark.parametrize("model", ["amcl", "product"])
def test_particle_filter_converges(model):
    pf, err = run_pf(model, seed=4)
    assert len(err) >= 15  # gated every 0.2 m / 0.2 rad
    assert err[0, 0] > 0.1 or err[0, 1] > 0.1 or model == "product"
    assert (err[-5:, 0] < 0.1).all() and (err[-5:, 1] < 0.1).all(), err[-5:]
    sd = np.sqrt(np.diag(pf.estimate().cov))  # started at 0.3 each
    assert (sd < (0.15 if model == "amcl" else 0.05)).all(), sd  # AMCL's 1 + sum(pz^3) stays broad


def test_particle_filter_is_deterministic():
    a, ea = run_pf("amcl", seed=7, steps=12)
    b, eb = run_pf("amcl", seed=7, steps=12)
    assert np.array_equal(a.particles, b.particles) and np.array_equal(ea, eb)
    c, _ = run_pf("amcl", seed=8, steps=12)
    assert not np.array_equal(a.particles, c.particles)
    with pytest.raises(TypeError):
        ParticleFilter(room(), 10, np.random.RandomState(0))


def test_particle_filter_motion_model_and_resampling():
    pf = ParticleFilter(room(), 2000, np.random.default_rng(0))
    pf.init_pose((1.0, 1.0, 0.0), np.zeros(3) + 1e-12)
    pf.predict((0.0, 0.0, 0.0), (1.0, 0.0, np.pi / 2))  # 1 m ahead, then turn left
    e = pf.estimate()
    assert np.allclose(e.mean, (2.0, 1.0, np.pi / 2), atol=0.05)
    assert 0.01 < np.sqrt(e.cov[0, 0]) < 0.5  # the alphas spread the particles
    pf.weights = np.zeros(pf.n)
    pf.weights[:10] = 0.1
    assert pf.n_eff() == pytest.approx(10.0)
    kept = pf.particles[:10].copy()
    pf.resample()
    assert all(any(np.array_equal(p, k) for k in kept) for p in pf.particles[::97])
    assert np.allclose(pf.weights, 1.0 / pf.n)


def test_footprint_table_finds_an_obstacle_anywhere_under_the_outline():
    """The outline cells come from a table (sub-cell position x heading bin, off by at most
    1 cm): an obstacle cell under the exact outline, anywhere along it where the outline
    passes more than 1 cm inside the cell, makes the pose illegal; the obstacle 1.5 cells
    further out does not."""
    from waiter_cli.navigation.costmap import OccupancyGrid, polygon_outline

    dwa = DWAPlanner()
    rng = np.random.default_rng(7)
    outline = polygon_outline(dwa._footprint, 0.002)
    for _ in range(60):
        pose = np.r_[rng.uniform(2.4, 2.6, 2), rng.uniform(-np.pi, np.pi)]
        c, s = np.cos(pose[2]), np.sin(pose[2])
        pts = pose[:2] + outline @ np.array([[c, s], [-s, c]])  # the exact outline
        frac = pts / 0.05 - np.floor(pts / 0.05)
        inner = np.flatnonzero(((frac > 0.21) & (frac < 0.79)).all(axis=1))  # > 1.05 cm from cell borders
        hit = pts[rng.choice(inner)]
        data = np.zeros((100, 100), np.int8)
        data[int(hit[1] / 0.05), int(hit[0] / 0.05)] = 100
        cm = Costmap.from_grid(OccupancyGrid(data, 0.05))
        legal, _ = dwa.evaluate(pose[None], cm)
        assert not legal[0], (pose, hit)
        # the same obstacle pushed 1.5 cells out from the centre, beyond the outline
        away = hit + (hit - pose[:2]) / np.linalg.norm(hit - pose[:2]) * 0.075
        data[:] = 0
        data[int(away[1] / 0.05), int(away[0] / 0.05)] = 100
        legal, _ = dwa.evaluate(pose[None], Costmap.from_grid(OccupancyGrid(data, 0.05)))
        inside = np.linalg.norm(away - pose[:2]) < np.linalg.norm(hit - pose[:2])
        assert legal[0] or inside, (pose, away)
