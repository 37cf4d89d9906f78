# Mapping start on the office world (waiter map office --scenario office_room): the south-east corner of room B, facing west.
name: office_room
description: Phoebe in the south-east corner of room B, facing west
world: office
tray: null
robot:
  start: {x: 9.2, y: 2.8, yaw: 3.1416}
sensors:
  lidar: {beams: 1081, fov_deg: 270, range_min: 0.05, range_max: 30.0, noise: {model: hokuyo, sigma: 0.02, max_incidence_deg: 80.0}}
  odometry: {slip_sigma: 0.01, radius_sigma: 0.005}
physics: {timestep: 0.008333333333333333, settle_s: 0.3}   # as nav_cafe (stable for driving)
