# The manipulation scene: Phoebe 0.50 m (not the thesis's 0.57 m) in front of the tray.
# Why closer: with this URDF's Cyton arms the thesis grasp point (0.57, -0.224, 0.692) is
# reachable only with the shoulder roll at its limit and the +0.054 m Cartesian approach
# fails after 18 %; at 0.50 m the pre-grasp, grasp, lift and place poses of both trays are
# inside the workspace with margin for a few degrees of base yaw.
# Noise: base pose offset (a few mm, up to 3 deg of yaw) and tray placement jitter.
name: cafe_manipulation
description: Phoebe 0.50 m in front of tray1 with base-pose and tray-placement noise
extends: cafe
robot:
  start: {x: 2.0, y: 5.45, yaw: 1.5707963}
  start_jitter: {xy: 0.005, yaw_deg: 3.0}
tray:
  model: tray1
  jitter: {xy: 0.01, yaw_deg: 2.0}
