# Table 7's goal at five top speeds, from the safe profile's 0.35 m/s to the thesis's 1.85 m/s
# (everything else as in the safe profile): 5 variants x 5 trials.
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
