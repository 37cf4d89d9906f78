# Thesis Table 8: four test configurations x 5 runs (trial i runs configuration i // 5).
# Each configuration's scenario sets the start pose (seeded jitter) and any object added
# to the world that is not in the map. Goals are in the map's frame (see campaigns/navigation.yaml;
# world coordinates in the comments). `--profile fast` runs 1.85 m/s and 2.5 rad/s.
name: navigation_scenarios
kind: navigation_scenarios
description: goal between tables, goal too close to the wall, path at a table edge, added obstacle (Table 8)
scenario: nav_cafe
trials: 20
seed: 2026
profile: safe
keep_artifacts: 50
params:
  runs_per_configuration: 5
  configurations:
    - name: goal between the tables
      scenario: nav_between_tables
      goal: {x: -10.88, y: 1.55, yaw: 3.1416}     # world (0.45, -5.5, -pi/2)
    - name: goal too close to the wall
      scenario: nav_near_wall
      goal: {x: -3.38, y: -2.15, yaw: -1.5708}    # world (4.15, 2.0, 0)
      outcome: refuse              # the planner must refuse the goal (default: reach)
    - name: path too close to the table edge
      scenario: nav_table_edge
      goal: {x: -8.78, y: -1.6, yaw: 3.1416}      # world (3.6, -3.4, -pi/2)
    - name: obstacle added in the path
      scenario: nav_obstacle
      goal: {x: -7.38, y: 4.5, yaw: 3.1416}       # world (-2.5, -2.0, -pi/2)
