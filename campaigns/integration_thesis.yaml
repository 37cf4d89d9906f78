# Thesis Table 9 under the thesis's conditions, as manipulation_thesis is Table 6's: the thesis's
# tree and methods (profile thesis: waiter.cpp's hard-coded handles, a Pick that answers success, the
# fixed GoToTable goal and the open-loop metre, MoveBack 0.5 m/s for 2 s; thesis_method.md), the
# robot and the tray where the thesis's Gazebo put them (Phoebe at (2.0, 5.38) facing tray1, placed
# with care: cafe_thesis, +-2 mm, +-0.5 deg; not integration.yaml's +-1 cm / 3 deg, which is
# waiter's robustness test) on the thesis's tables (tray and serving table tops at 0.650 m:
# scenarios/cafe_thesis_gazebo.yaml, docs/fidelity.md "The thesis's tables"). Thesis: 14/20.
name: integration_thesis
kind: integration
description: the thesis's Table 9 task with its tree and methods, in the thesis's scene
scenario: cafe_thesis_gazebo
trials: 20
seed: 2026
profile: thesis
keep_artifacts: 20
params:
  configurations:
    - {name: thesis start, scenario: cafe_thesis_gazebo, trials: 20}
  place: {table: serving_table}
