# The error budget of Table 7 (issue 26): the calibration errors that reach the navigation
# (wheel radii and track, LiDAR mount yaw, the camera's mount and the PTU's zero, which place
# the obstacle points) each alone at 1, 2 and 4 times its realistic magnitude, and all at 0;
# localised by the particle filter's scan matching against the map. 13 variants x 5 trials.
name: sweep_error_budget_nav
kind: navigation
description: Table 7 with each calibration error source alone at 0, 1, 2 and 4 x its magnitude
scenario: nav_cafe
trials: 5
seed: 2026
profile: safe
keep_artifacts: 0
params:
  goal: {x: -0.13, y: 0.0, yaw: 0.0}          # map frame (campaigns/navigation.yaml)
sweep:
  scenario.errors:
    - {name: none_x0, scale: 0}
    - {name: wheels_x1, only: wheels, scale: 1}
    - {name: wheels_x2, only: wheels, scale: 2}
    - {name: wheels_x4, only: wheels, scale: 4}
    - {name: lidar_mount_x1, only: lidar_mount, scale: 1}
    - {name: lidar_mount_x2, only: lidar_mount, scale: 2}
    - {name: lidar_mount_x4, only: lidar_mount, scale: 4}
    - {name: camera_mount_x1, only: camera_mount, scale: 1}
    - {name: camera_mount_x2, only: camera_mount, scale: 2}
    - {name: camera_mount_x4, only: camera_mount, scale: 4}
    - {name: ptu_x1, only: ptu, scale: 1}
    - {name: ptu_x2, only: ptu, scale: 2}
    - {name: ptu_x4, only: ptu, scale: 4}
