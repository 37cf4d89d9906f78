# Mapping start on the flat world (waiter map flat --scenario flat): the open middle of the flat, facing east.
name: flat
description: Phoebe in the open middle of the flat, facing east
world: flat
tray: null
robot:
  start: {x: 3.4, y: 2.0, yaw: 0.0}
sensors:
  lidar: {beams: 1081, fov_deg: 270, range_min: 0.05, range_max: 30.0, noise: {model: hokuyo, sigma: 0.02, max_incidence_deg: 80.0}}
  odometry: {slip_sigma: 0.01, radius_sigma: 0.005}
physics: {timestep: 0.008333333333333333, settle_s: 0.3}   # as nav_cafe (stable for driving)
