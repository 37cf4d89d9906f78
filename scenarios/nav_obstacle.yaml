# Table 8, "obstacle added in the path": a 0.5 x 0.5 x 0.9 m box that is not in the map
# stands on the straight path from the start to the goal.
name: nav_obstacle
extends: nav_cafe
description: a box not in the map on the path from (-2.5, 3.5) to (-2.5, -2.0)
robot:
  start: {x: -2.5, y: 3.5, yaw: -1.5707963}
extra_objects:
  - {name: added_box, shape: box, size: [0.5, 0.5, 0.9], pose: {x: -2.5, y: 0.8, z: 0.45},
     color: [0.2, 0.4, 0.8, 1.0]}
