# Issue 29's "busy cafe": thesis Table 9's carry (the thesis start: perceive, pick, carry the
# tray across the cafe to the serving table, place it) with 4 guests walking in the cafe
# (random starts, routes and speeds per trial from the `guests` stream; a social force model,
# sim/guests.py). The navigator tracks them from the LiDAR on every drive, predicts them in
# its local planner (the carried tray counted in its shape) and waits for them. Rows add the
# guest metrics (guest_contacts, min_guest_distance_m, intrusion_s, ...). Targets: >= 18/20
# pass, 0 guest contacts, carry tilt <= 3 deg.
name: integration_busy_cafe
kind: integration
description: Table 9's carry with 4 guests walking in the cafe (issue 29)
scenario: integration
trials: 20
seed: 2026
profile: default
keep_artifacts: 20
params:
  configurations:
    - name: busy cafe
      scenario: {name: integration_busy_cafe, extends: integration, guests: {count: 4}}
      trials: 20
  place: {table: serving_table}
