# Thesis Table 7: the same goal ten times, given in the map's frame as with ROS (the shipped
# map's frame is the pose `waiter map cafe` started from, scenarios/cafe.yaml: world (2.0, 5.38,
# pi/2)); (-0.13, 0, 0) is world (2.0, 5.25, pi/2), in front of the tray table. The robot starts in the
# middle of the cafe (nav_cafe: (0.0, 1.5, yaw 1.0), seeded jitter 0.2 m / 10 deg), about
# 4.5 m from the goal, localised by the particle filter from the nominal start pose.
# `--profile fast` runs the thesis's test speeds (1.85 m/s, 2.5 rad/s).
name: navigation
kind: navigation
description: drive to the goal in front of the tray table ten times (thesis Table 7)
scenario: nav_cafe
trials: 10
seed: 2026
profile: safe
keep_artifacts: 50
params:
  goal: {x: -0.13, y: 0.0, yaw: 0.0}          # map frame
