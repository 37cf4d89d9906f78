# The integration campaign's "thesis start" (Table 9): Phoebe where the thesis put it,
# 0.57 m in front of the tray on the tray table (cafe.yaml's start), with the same noise as
# the manipulation campaign: base pose a few mm / up to 3 deg off, tray placement +-1 cm, +-2 deg.
name: integration
description: Phoebe 0.57 m in front of tray1 on the tray table (the thesis's start), with noise
extends: cafe
robot:
  start: {x: 2.0, y: 5.38, yaw: 1.5707963}
  start_jitter: {xy: 0.005, yaw_deg: 3.0}
tray:
  model: tray1
  table: tray_table
  pose: {x: 2.0, y: 5.95, yaw: 0.0}
  jitter: {xy: 0.01, yaw_deg: 2.0}
