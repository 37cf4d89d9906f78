# Thesis Table 6 under the thesis's own conditions (issue 15 item 4): the thesis profile
# (fixed stance, no alignment, the one fixed grasp, the strict mirror, a planning scene
# holding only the table: "No extra obstacle has been added in the planning scene except
# the table", thesis section 5.3) with the robot 0.57 m from and facing the tray, placed
# with care (scenarios/cafe_thesis.yaml: +-2 mm, +-0.5 deg), on the thesis's own tables
# (scenarios/cafe_thesis_gazebo.yaml: the tray table's top at 0.650 m, where Table 5's "actual" handles
# put the thesis's tray; docs/fidelity.md, "The thesis's tables"). Thesis: Tray1 24/30, Tray2 17/30.
name: manipulation_thesis
kind: manipulation
description: dual-arm tray pick and place under the thesis's conditions (thesis Table 6)
scenario: cafe_thesis_gazebo
trials: 60
seed: 2026
profile: thesis
params:
  configurations:
    - {name: Tray1, scenario: cafe_thesis_gazebo, trials: 30}
    - name: Tray2
      scenario: {extends: cafe_thesis_gazebo, name: cafe_thesis_gazebo_tray2, tray: {model: tray2}}
      trials: 30
  planner: {name: RRTConnect, time_limit: 10.0}  # set_planning_time(10) (thesis_method.md)
