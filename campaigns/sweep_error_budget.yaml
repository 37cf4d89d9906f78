# The error budget (issue 26): each calibration error source of the scenario's errors: block
# (config/errors.py) alone at 1, 2 and 4 times its realistic magnitude, and all at 0 (the
# perfect robot), for Table 6 (Tray1 and Tray2, the default profile: the pre-grasp look on).
# Each variant is a whole errors: block: `only` keeps one source (its values the same draws at
# every scale), `scale` multiplies it; 1 + 6 x 3 = 19 variants x (2 + 2) trials. Table 7's budget:
# sweep_error_budget_nav.yaml. The report draws pass rate and handle error against the scale,
# one line per source (report/error_budget.py).
name: sweep_error_budget
kind: manipulation
description: Table 6 with each calibration error source alone at 0, 1, 2 and 4 x its magnitude
scenario: cafe_manipulation
trials: 4
seed: 2026
profile: default
params:
  configurations:
    - {name: Tray1, scenario: cafe_manipulation, trials: 2}
    - {name: Tray2, scenario: cafe_manipulation_tray2, trials: 2}
  planner: {name: RRTConnect, time_limit: 3.0}
sweep:
  params.error_budget:
    - {name: none_x0, scale: 0}
    - {name: camera_mount_x1, only: camera_mount, scale: 1}
    - {name: camera_mount_x2, only: camera_mount, scale: 2}
    - {name: camera_mount_x4, only: camera_mount, scale: 4}
    - {name: ptu_x1, only: ptu, scale: 1}
    - {name: ptu_x2, only: ptu, scale: 2}
    - {name: ptu_x4, only: ptu, scale: 4}
    - {name: arm_zero_x1, only: arm_zero, scale: 1}
    - {name: arm_zero_x2, only: arm_zero, scale: 2}
    - {name: arm_zero_x4, only: arm_zero, scale: 4}
    - {name: wheels_x1, only: wheels, scale: 1}
    - {name: wheels_x2, only: wheels, scale: 2}
    - {name: wheels_x4, only: wheels, scale: 4}
    - {name: lidar_mount_x1, only: lidar_mount, scale: 1}
    - {name: lidar_mount_x2, only: lidar_mount, scale: 2}
    - {name: lidar_mount_x4, only: lidar_mount, scale: 4}
    - {name: gripper_x1, only: gripper, scale: 1}
    - {name: gripper_x2, only: gripper, scale: 2}
    - {name: gripper_x4, only: gripper, scale: 4}
