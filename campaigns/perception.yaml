# Thesis Table 5: ten trials under unchanged conditions; only the depth noise varies by seed.
# `waiter run campaign perception --profile thesis` runs the thesis's PCL parameters instead
# (results in results/perception-thesis/).
name: perception
kind: perception
description: locate the tray handles in the Xtion cloud, robot and tray fixed (thesis Table 5)
scenario: cafe
trials: 10
seed: 2026
profile: default
params:
  ptu: {pan: 0.0, tilt: -0.7}    # LookAtTheTray
