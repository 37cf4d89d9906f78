# Table 7's goal at five top speeds, from the safe profile's 0.35 m/s to the thesis's 1.85 m/s
# (everything else as in the safe profile): 5 variants x 5 trials.
# Only the top speed varies, on purpose: what raising max_vel_x alone does. It is one of a
# coupled set (COUPLED in waiter_cli/campaigns/navigation/params.py: the rotation speed,
# accelerations, inflation, tolerances, physics step, camera rate and filter beams that the
# fast profile changes with it); with the safe profile's others, 1.5 and 1.85 m/s lose the
# localisation (issue 24) while `--profile fast` passes at 1.85 m/s. So `waiter validate` and
# `waiter run` warn here. To compare validated sets, sweep `profile: [safe, fast]`, or zip
# every key of the set with params.nav.max_vel_x.
name: sweep_nav_speed
kind: navigation
description: drive to the goal in front of the tray table at five top speeds
scenario: nav_cafe
trials: 5
seed: 2026
profile: safe
keep_artifacts: 5
params:
  goal: {x: -0.13, y: 0.0, yaw: 0.0}          # map frame (campaigns/navigation.yaml)
sweep:
  params.nav.max_vel_x: [0.35, 0.7, 1.1, 1.5, 1.85]
