# The thesis's own test conditions (thesis.txt ~850 and ~884; reference/original_setup.md):
# Phoebe at (2.0, 5.38) facing the tray table, the tray centre 0.57 m straight ahead, robot
# and tray placed by hand with care -- here +-2 mm and +-0.5 deg per trial, no more (the
# thesis kept "robot and tray positions ... constant" for Table 5). The thesis averaged
# three perception readings only in integration (thesis.txt ~869); the perception and
# manipulation thesis profiles therefore score single readings. The sensors are the
# shipped models (Xtion, Hokuyo) of `cafe`: the thesis's Gazebo plugin was cleaner.
name: cafe_thesis
description: thesis conditions - robot 0.57 m from and facing tray1, careful hand placement
extends: cafe
robot:
  start: {x: 2.0, y: 5.38, yaw: 1.5707963}
  start_jitter: {xy: 0.002, yaw_deg: 0.5}
tray:
  model: tray1
  pose: {x: 2.0, y: 5.95, yaw: 0.0}
  jitter: {xy: 0.002, yaw_deg: 0.5}
