# Table 5 for tray2, whose handles are raised bridges over the short walls.
name: perception_tray2
kind: perception
description: locate tray2's bridge handles, robot and tray fixed
scenario: cafe_tray2
trials: 10
seed: 2028
profile: default
params:
  ptu: {pan: 0.0, tilt: -0.7}
