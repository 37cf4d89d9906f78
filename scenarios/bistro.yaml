# Table 9 in the bistro (issue 28): Phoebe 0.57 m in front of tray1 on the high counter
# (a 0.5 x 0.45 m top at 0.75 m on a 0.4 m foot), with the integration campaign's noise:
# base pose a few mm / up to 3 deg off, tray placement +-1 cm, +-2 deg.
name: bistro
description: Phoebe 0.57 m in front of tray1 on the bistro's high counter, with noise
extends: cafe
world: bistro
robot:
  start: {x: 0.0, y: 2.03, yaw: 1.5707963}
  start_jitter: {xy: 0.005, yaw_deg: 3.0}
tray:
  model: tray1
  table: counter
  pose: {x: 0.0, y: 2.6, yaw: 0.0}
  jitter: {xy: 0.01, yaw_deg: 2.0}
