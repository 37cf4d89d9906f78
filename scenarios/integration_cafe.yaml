# The integration campaign's "from the cafe": Phoebe starts in the middle of the cafe, among
# the cafe tables, and must first drive to the tray table (GoToTrayTable).
name: integration_cafe
description: Phoebe in the middle of the cafe, tray1 on the tray table 5 m away
extends: integration
robot:
  start: {x: 0.5, y: 0.0, yaw: 1.5707963}
  start_jitter: {xy: 0.05, yaw_deg: 5.0}
