# A short integration scene for the tests: Phoebe 0.50 m in front of tray1 (no noise on the
# poses); the tests' campaigns put the tray back on the same table (a short carry).
name: integration_short
description: Phoebe 0.50 m in front of tray1, no pose noise (tests)
extends: integration
robot:
  start: {x: 2.0, y: 5.45, yaw: 1.5707963}
  start_jitter: {xy: 0.0, yaw_deg: 0.0}
tray:
  jitter: {xy: 0.0, yaw_deg: 0.0}
