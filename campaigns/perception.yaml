# Thesis Table 5: ten trials under the thesis's conditions (scenarios/cafe_thesis.yaml: robot
# 0.57 m from and facing the tray, careful hand placement); the Xtion's noise varies by seed.
# `waiter run campaign perception --profile thesis` runs the thesis's PCL parameters instead
# (results in results/perception-thesis/); docs/fidelity.md compares both with the thesis.
name: perception
kind: perception
description: locate the tray handles in the Xtion cloud under the thesis conditions (thesis Table 5)
scenario: cafe_thesis
trials: 10
seed: 2026
profile: default
params:
  ptu: {pan: 0.0, tilt: -0.7}    # LookAtTheTray
