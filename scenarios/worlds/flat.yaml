# A small flat room (5 x 4 m) for mapping tests: furniture against the walls (a sofa, a shelf),
# a round table on a single column in the open and a plant pot in a corner.
name: flat
description: 5 x 4 m room, sofa and shelf against the walls, a round table, a plant pot
interior: {x: [0.0, 5.0], y: [0.0, 4.0]}
walls: {thickness: 0.1, height: 1.2}
table_types:
  round:           # the cafe's table: round top 0.913 m across on a 0.042 m column
    top: round
    top_size: [0.913, 0.913]
    top_thickness: 0.04
    height: 0.775
    column: [0.042, 0.042]
    foot: [0.56, 0.56, 0.03]
objects:
  - {name: sofa, shape: box, size: [2.0, 0.9, 0.8], pose: {x: 2.0, y: 3.55, z: 0.4}, color: [0.3, 0.35, 0.6, 1]}
  - {name: shelf, shape: box, size: [0.4, 1.2, 1.8], pose: {x: 4.8, y: 1.2, z: 0.9}, color: [0.5, 0.4, 0.3, 1]}
  - {name: table, shape: table, type: round, pose: {x: 2.1, y: 1.6}}
  - {name: plant_pot, shape: cylinder, radius: 0.2, height: 0.6, pose: {x: 4.6, y: 3.6, z: 0.3}}
