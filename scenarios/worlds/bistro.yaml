# A small bistro (issue 28): the tables a cafe has besides the shipped cafe's serving table.
# Round guest tables (0.8 and 0.7 m tops), a small high counter and a high table
# (0.5 x 0.45 m tops on 0.4 m feet: the foot and the top limit where the base can stand),
# and a square table in a corner (0.1 m from both walls). Poses are the centres of the feet.
name: bistro
description: bistro of 6 x 7 m with two round guest tables, a high counter, a high table and a corner table
interior: {x: [-3.0, 3.0], y: [-3.5, 3.5]}
walls: {thickness: 0.1, height: 1.2}
table_types:
  round80:         # round top 0.8 m across, surface at 0.72 m, foot 0.5 m square
    top: round
    top_size: [0.8, 0.8]
    top_thickness: 0.03
    height: 0.72
    column: [0.06, 0.06]
    foot: [0.5, 0.5, 0.03]
  round70:         # round top 0.7 m across, surface at 0.72 m, foot 0.45 m square
    top: round
    top_size: [0.7, 0.7]
    top_thickness: 0.03
    height: 0.72
    column: [0.06, 0.06]
    foot: [0.45, 0.45, 0.03]
  high:            # small high table: top 0.5 x 0.45 m, surface at 0.75 m
    top: box
    top_size: [0.5, 0.45]
    top_thickness: 0.03
    height: 0.75
    column: [0.06, 0.06]
    foot: [0.4, 0.4, 0.03]
  square60:        # square table 0.6 x 0.6 m, surface at 0.72 m
    top: box
    top_size: [0.6, 0.6]
    top_thickness: 0.03
    height: 0.72
    column: [0.06, 0.06]
    foot: [0.45, 0.45, 0.03]
objects:
  - {name: counter, shape: table, type: high, pose: {x: 0.0, y: 2.6}}
  - {name: round_table_1, shape: table, type: round80, pose: {x: -1.6, y: -0.2}}
  - {name: round_table_2, shape: table, type: round70, pose: {x: 1.5, y: -1.4}}
  - {name: high_table, shape: table, type: high, pose: {x: -1.7, y: -2.3, yaw: 0.4}}
  - {name: corner_table, shape: table, type: square60, pose: {x: 2.6, y: 3.1}}
