# The thesis's test scene: Phoebe 0.57 m in front of the tray table, facing the tray.
name: cafe
description: Phoebe at (2.0, 5.38) facing the tray table; tray1 centred at (2.0, 5.95)
world: cafe
robot:
  model: phoebe
  start: {x: 2.0, y: 5.38, yaw: 1.5707963}
  ptu: {pan: 0.0, tilt: 0.0}
tray:
  model: tray1
  table: tray_table
  pose: {x: 2.0, y: 5.95, yaw: 0.0}
sensors:
  camera:
    width: 640
    height: 480
    hfov: 1.01229
    near: 0.08
    far: 5.0
    # Xtion PRO LIVE: structured-light disparity noise, quantisation, shadows, edge and grazing
    # dropouts, 0.5-5 m (waiter_cli/sim/xtion.py); the older model: {model: axial_quadratic,
    # sigma0: 0.0012, k: 0.0019, z0: 0.4}
    noise: {model: xtion}
  lidar:
    beams: 1081
    fov_deg: 270
    range_min: 0.05
    range_max: 30.0
    # Hokuyo (thesis Table 4, +-40 mm): sigma 0.02 m, no return beyond range, NaN on grazing hits
    noise: {model: hokuyo, sigma: 0.02, max_incidence_deg: 80.0}
  # wheel slip per step, and a per-trial systematic wheel-radius error (seeded)
  odometry: {slip_sigma: 0.01, radius_sigma: 0.005}
