# Thesis Table 9: locate the handles in the point cloud, pick the tray with both arms, carry
# it across the cafe to the serving table and place it there, driven by a behaviour tree
# (20 repetitions in the thesis, 14 passed). Two configurations of 20 trials: "thesis start"
# (the robot 0.57 m in front of the tray, as the thesis) and "from the cafe" (the robot starts
# among the cafe tables and drives to the tray table first). `--profile thesis` runs the
# thesis's own tree and methods (results in results/integration-thesis/).
name: integration
kind: integration
description: perceive, pick, carry, place by a behaviour tree (thesis Table 9)
scenario: integration
trials: 40
seed: 2026
profile: default
keep_artifacts: 40          # every trial's bt.json, paths and tilt samples
params:
  configurations:
    - {name: thesis start, scenario: integration, trials: 20}
    - {name: from the cafe, scenario: integration_cafe, trials: 20, go_to_tray_table: true}
  place: {table: serving_table}
