# Negative control of navigation_guests.yaml (issue 29): the same drives with the people
# tracker off (nav.people.tracking: off): people are obstacles in the costmaps like anything
# else (static costmap marking only), no prediction, no waiting for them.
# Issue 29: Table 7's goal and Table 8's four configurations with 2, 4 and 8 guests walking
# in the cafe (random starts, routes and speeds per trial from the `guests` stream; a social
# force model, sim/guests.py). Goals in the map frame as in navigation_scenarios.yaml.
name: navigation_guests_untracked
kind: navigation_guests
description: navigation_guests with the people tracker off (negative control, issue 29)
scenario: nav_cafe
trials: 75
seed: 2026
profile: safe
keep_artifacts: 75
params:
  nav: {people: {tracking: "off"}}
  runs_per_configuration: 5
  configurations:
    - name: "Table 7 goal, 2 guests"
      scenario: {name: nav_cafe_guests2, extends: nav_cafe, guests: {count: 2}}
      goal: {x: -0.13, y: 0.0, yaw: 0.0}   # world (2.0, 5.25, pi/2), in front of the tray table
    - name: "goal between the tables, 2 guests"
      scenario: {name: nav_between_tables_guests2, extends: nav_between_tables, guests: {count: 2}}
      goal: {x: -10.88, y: 1.55, yaw: 3.1416}   # world (0.45, -5.5, -pi/2)
    - name: "goal too close to the wall, 2 guests"
      scenario: {name: nav_near_wall_guests2, extends: nav_near_wall, guests: {count: 2}}
      goal: {x: -3.38, y: -2.15, yaw: -1.5708}   # world (4.15, 2.0, 0)
      outcome: refuse
    - name: "path too close to the table edge, 2 guests"
      scenario: {name: nav_table_edge_guests2, extends: nav_table_edge, guests: {count: 2}}
      goal: {x: -8.78, y: -1.6, yaw: 3.1416}   # world (3.6, -3.4, -pi/2)
    - name: "obstacle added in the path, 2 guests"
      scenario: {name: nav_obstacle_guests2, extends: nav_obstacle, guests: {count: 2}}
      goal: {x: -7.38, y: 4.5, yaw: 3.1416}   # world (-2.5, -2.0, -pi/2)
    - name: "Table 7 goal, 4 guests"
      scenario: {name: nav_cafe_guests4, extends: nav_cafe, guests: {count: 4}}
      goal: {x: -0.13, y: 0.0, yaw: 0.0}   # world (2.0, 5.25, pi/2), in front of the tray table
    - name: "goal between the tables, 4 guests"
      scenario: {name: nav_between_tables_guests4, extends: nav_between_tables, guests: {count: 4}}
      goal: {x: -10.88, y: 1.55, yaw: 3.1416}   # world (0.45, -5.5, -pi/2)
    - name: "goal too close to the wall, 4 guests"
      scenario: {name: nav_near_wall_guests4, extends: nav_near_wall, guests: {count: 4}}
      goal: {x: -3.38, y: -2.15, yaw: -1.5708}   # world (4.15, 2.0, 0)
      outcome: refuse
    - name: "path too close to the table edge, 4 guests"
      scenario: {name: nav_table_edge_guests4, extends: nav_table_edge, guests: {count: 4}}
      goal: {x: -8.78, y: -1.6, yaw: 3.1416}   # world (3.6, -3.4, -pi/2)
    - name: "obstacle added in the path, 4 guests"
      scenario: {name: nav_obstacle_guests4, extends: nav_obstacle, guests: {count: 4}}
      goal: {x: -7.38, y: 4.5, yaw: 3.1416}   # world (-2.5, -2.0, -pi/2)
    - name: "Table 7 goal, 8 guests"
      scenario: {name: nav_cafe_guests8, extends: nav_cafe, guests: {count: 8}}
      goal: {x: -0.13, y: 0.0, yaw: 0.0}   # world (2.0, 5.25, pi/2), in front of the tray table
    - name: "goal between the tables, 8 guests"
      scenario: {name: nav_between_tables_guests8, extends: nav_between_tables, guests: {count: 8}}
      goal: {x: -10.88, y: 1.55, yaw: 3.1416}   # world (0.45, -5.5, -pi/2)
    - name: "goal too close to the wall, 8 guests"
      scenario: {name: nav_near_wall_guests8, extends: nav_near_wall, guests: {count: 8}}
      goal: {x: -3.38, y: -2.15, yaw: -1.5708}   # world (4.15, 2.0, 0)
      outcome: refuse
    - name: "path too close to the table edge, 8 guests"
      scenario: {name: nav_table_edge_guests8, extends: nav_table_edge, guests: {count: 8}}
      goal: {x: -8.78, y: -1.6, yaw: 3.1416}   # world (3.6, -3.4, -pi/2)
    - name: "obstacle added in the path, 8 guests"
      scenario: {name: nav_obstacle_guests8, extends: nav_obstacle, guests: {count: 8}}
      goal: {x: -7.38, y: 4.5, yaw: 3.1416}   # world (-2.5, -2.0, -pi/2)
