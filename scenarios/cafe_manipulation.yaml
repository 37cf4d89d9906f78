# The manipulation scene: Phoebe at the thesis's 0.57 m in front of the tray (scenarios/cafe.yaml).
# From here the default profile does not pick at once: it searches a stance from the
# perceived handles (manipulation/stance.py: with this URDF's Cyton arms the tray1 grasp
# at 0.57 m needs the shoulder roll at its limit and the Cartesian lift fails part-way),
# drives there on its wheels and looks again (manipulation.skills.align). The thesis
# profile keeps this fixed stance (no alignment), as the thesis did.
# Noise: base pose offset (a few mm, up to 3 deg of yaw) and tray placement jitter.
name: cafe_manipulation
description: Phoebe 0.57 m in front of tray1 (thesis setup) with base-pose and tray-placement noise
extends: cafe
robot:
  start: {x: 2.0, y: 5.38, yaw: 1.5707963}
  start_jitter: {xy: 0.005, yaw_deg: 3.0}
tray:
  model: tray1
  jitter: {xy: 0.01, yaw_deg: 2.0}
