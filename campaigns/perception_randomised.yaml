# Table 5 with the tray's pose on the table randomised per trial (+-3 cm, +-5 deg).
name: perception_randomised
kind: perception
description: handle detection with the tray shifted and turned on the table
scenario: cafe_tray_jitter
trials: 30
seed: 2027
profile: default
params:
  ptu: {pan: 0.0, tilt: -0.7}
