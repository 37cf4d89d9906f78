"""Manipulation benchmark: wall time of one trial split into perception, IK, planning and
execution, and planning-time medians per OMPL planner on the pick's planning problem
(down pose -> pre-grasp of Tray1, in the planning scene, at the stance 0.50 m from the tray the
default profile aligns to). The trial split includes the alignment (stance search, drive, re-look).

    python benchmarks/manipulation.py [--trials 6] [--repeats 5]   (--repeats 0: trials only)
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np


def trial_split(trials: int) -> None:
    """``trials`` Table 6 trials (half Tray1, half Tray2), each in this process one after
    the other, with their wall time split; then the medians (issue 11: median trial wall
    <= 15 s, alignment included)."""
    from waiter_cli.campaigns.loading import load_campaign
    from waiter_cli.runner.worker import quiet_fds, run_one

    res = load_campaign("manipulation")
    n1 = res.params.configurations[0].trials
    picks = [i for k in range((trials + 1) // 2) for i in (k, n1 + k)][:trials]
    keys = ("trial_wall_s", "perception_s", "align_wall_s", "ik_s", "plan_s", "exec_s")
    cols: dict[str, list[float]] = {k: [] for k in keys}
    for i in picks:
        with quiet_fds():
            row, _ = run_one(res, i)
        vals = {k: float(row.get(k, 0.0) or 0.0) for k in keys}
        for k in keys:
            cols[k].append(vals[k])
        print(f"trial {i:3d} {row['configuration']}: {row['status']:4s} wall {vals['trial_wall_s']:.2f} s = perception "
              f"{vals['perception_s']:.2f} + alignment {vals['align_wall_s']:.2f} + IK/grasp search {vals['ik_s']:.2f} "
              f"+ planning {vals['plan_s']:.2f} + execution {vals['exec_s']:.2f} (+ setup) {row.get('failure_stage', '')}")
    med = {k: statistics.median(v) for k, v in cols.items() if v}
    print(f"median over {len(picks)} trials: wall {med['trial_wall_s']:.2f} s (target <= 15 s), perception "
          f"{med['perception_s']:.2f}, alignment {med['align_wall_s']:.2f}, IK/grasp search {med['ik_s']:.2f}, "
          f"planning {med['plan_s']:.2f}, execution {med['exec_s']:.2f}")
    try:
        import os
        print(f"load average while measuring: {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    except OSError:
        pass


def planner_medians(repeats: int) -> None:
    from waiter_cli.config.resolve import load_scenario
    from waiter_cli.kinematics.phoebe import DOWN_RIGHT, mirror_right_to_left
    from waiter_cli.manipulation import kinematics as K
    from waiter_cli.manipulation.planner import PLANNERS, plan, seed_ompl
    from waiter_cli.paths import REPO_ROOT
    from waiter_cli.sim.planning_scene import PlanningScene

    seed_ompl(1)
    scen, world = load_scenario("cafe_manipulation", REPO_ROOT / "campaigns" / "_.yaml")
    st = scen.robot.start
    st = st.model_copy(update={"y": st.y + 0.07})  # the aligned stance (0.50 m from the tray), as the pick plans it
    T = np.eye(4)
    T[:3, 3] = (scen.tray.pose.x, scen.tray.pose.y, world.surface_height(scen.tray.table))
    ps = PlanningScene(world, (st.x, st.y, st.yaw), "tray1.urdf", T)
    ar, al = K.arm_model("right"), K.arm_model("left")
    T_r, T_l = K.dual_grasp_targets((0.5, -0.224, 0.692), (0.5, 0.224, 0.692), "horizontal")
    q = ar.ik(K.offset_pose(T_r, (-0.054, 0, 0)), None, np.random.default_rng(0), restarts=20).q
    start = np.concatenate([DOWN_RIGHT, mirror_right_to_left(DOWN_RIGHT)])
    goal = np.concatenate([q, mirror_right_to_left(q)])
    lo, hi = np.concatenate([ar.lower, al.lower]), np.concatenate([ar.upper, al.upper])
    for name in PLANNERS:
        times, lengths, ok = [], [], 0
        for _ in range(repeats):
            r = plan(start, goal, lo, hi, ps.checker("both"), name, 5.0, 0.01)
            times.append(r.plan_s + r.simplify_s)
            ok += r.ok
            lengths.append(r.length)
        print(f"{name:10s} 14-D: solved {ok}/{repeats}, planning time median {statistics.median(times):.3f} s "
              f"(max {max(times):.3f}), path length median {statistics.median(lengths):.2f} rad")
    ps.close()


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=6)
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    t0 = time.perf_counter()
    ap_planners = a.repeats > 0
    if ap_planners:
        planner_medians(a.repeats)
    trial_split(a.trials)
    print(f"total {time.perf_counter() - t0:.1f} s")
