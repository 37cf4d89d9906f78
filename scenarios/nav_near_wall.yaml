# Table 8, "goal too close to the wall": the goal is 0.15 m from the east wall (x 4.3),
# inside the inflated zone; the planner must refuse it (the thesis's safe behaviour).
name: nav_near_wall
extends: nav_cafe
description: goal (4.15, 2.0, 0) 0.15 m from the east wall
robot:
  start: {x: 1.5, y: 2.0, yaw: 0.0}
