# Thesis Table 6: lift a tray with both arms, keep it level, set it down; 30 trials per tray.
# Trials 0..29 run Tray1 (flat tab handles), 30..59 Tray2 (raised bridge handles).
# The robot starts at the thesis's 0.57 m from the tray; the default profile searches a
# stance from the perceived handles, drives there on its wheels (odometry) and looks again
# before the pick (columns stance_*, align_s, align_residual_*, true_residual_* for scoring).
# Noise per trial: depth-camera noise (as in the perception campaign), base pose offset
# (+-5 mm, +-3 deg yaw), tray placement jitter (+-1 cm, +-2 deg), odometry slip, see
# scenarios/cafe_manipulation.yaml. `--profile thesis` runs the thesis's method from the
# fixed 0.57 m stance, no alignment (results in results/manipulation-thesis/).
name: manipulation
kind: manipulation
description: dual-arm tray pick and place, Tray1 and Tray2 (thesis Table 6)
scenario: cafe_manipulation
trials: 60
seed: 2026
profile: default
params:
  configurations:
    - {name: Tray1, scenario: cafe_manipulation, trials: 30}
    - {name: Tray2, scenario: cafe_manipulation_tray2, trials: 30}
  planner: {name: RRTConnect, time_limit: 3.0}
