# Table 8, "goal between the tables": from the open middle to the gap between cafe tables
# 2 (2.4, -5.5) and 3 (-1.5, -5.5); the tops leave a 3 m gap.
name: nav_between_tables
extends: nav_cafe
description: goal (0.45, -5.5, -pi/2) between cafe tables 2 and 3
robot:
  start: {x: 0.3, y: -1.0, yaw: -1.5707963}
