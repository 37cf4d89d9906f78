# Navigation base scenario (thesis Tables 7 and 8): the cafe, the robot started in the
# open middle of the room a few metres from the Table 7 goal, with a seeded start jitter.
# Sensors: the Hokuyo over +-1.5 rad as in the thesis (Gazebo: 720 samples, 10 Hz), here 360 beams at 5 Hz (speed);
# sigma 0.01; the Xtion is rendered at 80 x 60 for the obstacle layer (table tops).
# Physics at 1/120 s (checked stable for driving: see benchmarks/navigation.py).
name: nav_cafe
extends: cafe
description: Phoebe in the middle of the cafe, 4.5 m from the Table 7 goal (2.0, 5.25)
robot:
  start: {x: 0.0, y: 1.5, yaw: 1.0}
  start_jitter: {xy: 0.2, yaw_deg: 10.0}
  arms: frozen    # the arms stay folded while driving: rigid, merged into 6 links (sim/frozen.py), ~8x cheaper physics
sensors:
  camera: {width: 80, height: 60}
  lidar: {beams: 360, fov_deg: 171.887, range_max: 30.0, period_s: 0.2}
physics: {timestep: 0.008333333333333333, settle_s: 0.3}
