# Table 8, "path too close to the table edge": the shortest path on the LiDAR map passes
# next to cafe table 1's column (2.4, -1.6), under its 0.913 m round top that overhangs the
# 0.56 m foot; the LiDAR plane (0.30 m) sees only the column, so only the depth camera
# can see the top.
name: nav_table_edge
extends: nav_cafe
description: start (1.0, 0.4) to goal (3.6, -3.4) diagonally past cafe table 1
robot:
  start: {x: 1.0, y: 0.4, yaw: -0.8}
