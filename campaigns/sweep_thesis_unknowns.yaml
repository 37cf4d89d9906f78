# What the thesis's code does not say, and how much the thesis profile's Table 6 count depends on
# it (issue 23; docs/fidelity.md, "The thesis's method"); every combination of:
#   tray: tray1 (tray_mod of the thesis's worlds) / tray2 (the thesis's my_test.world tray2, bridge bars)
#   table_height: 0.650 (the thesis's table_square as Table 5's "actual" handles place it: tab centre at
#     0.705 m; scenarios/cafe_thesis_gazebo.yaml) / 0.637 (the world file's spawn pose of the tray, waiter's
#     cafe tray table: tab centre at 0.692 m)
#   grasp_euler: the code's one orientation (-1.57, 1.57, -1.57) / the commented alternative in
#     ManipulaitonServers.py (-1.57, 0, -1.57), "Gripper parallel to x-axis" (Tray2's unknown)
#   the code version: demo.py at 4d88b50 (depth range [0.0505, 0.0535], fixed right depth 0.0525) /
#     commit 204fed8 (no upper bound, 0.052)
# The shipped choice (manipulation_thesis.yaml) is the first of each. Variants are never compared
# with the thesis in the report (its Sweeps section).
name: sweep_thesis_unknowns
kind: manipulation
description: the thesis profile's Table 6 over what the thesis's code leaves unknown
scenario: cafe_thesis_gazebo
trials: 5
seed: 2026
profile: thesis
params:
  planner: {name: RRTConnect, time_limit: 10.0}  # set_planning_time(10)
sweep:
  scenario.tray.model: [tray1, tray2]
  scenario.tray.table_height: [0.650, 0.637]
  params.thesis.grasp_euler: [[-1.57, 1.57, -1.57], [-1.57, 0.0, -1.57]]
  params.thesis.depth_range: [[0.0505, 0.0535], [0.0505, 1.0]]
  params.thesis.depth_fixed_right: [0.0525, 0.052]
  zip: [[params.thesis.depth_range, params.thesis.depth_fixed_right]]
