# The thesis's cafe (Gazebo world), rebuilt from primitive shapes.
# Box/cylinder poses are their centres; a table's pose is the centre of its foot on the floor.
name: cafe
description: cafe of about 9.4 x 21.5 m with five cafe tables, a tray table and a serving table
interior: {x: [-5.1, 4.3], y: [-11.05, 10.45]}
walls: {thickness: 0.1, height: 1.2}
table_types:
  cafe:            # round top 0.913 m across, 0.04 thick, surface at 0.775 m
    top: round
    top_size: [0.913, 0.913]
    top_thickness: 0.04
    height: 0.775
    column: [0.042, 0.042]
    foot: [0.56, 0.56, 0.03]
  small:           # small square table: top 0.4 x 0.4 x 0.04, surface at 0.637 m
    top: box
    top_size: [0.4, 0.4]
    top_thickness: 0.04
    height: 0.637
    column: [0.05, 0.05]
    foot: [0.34, 0.34, 0.03]
objects:
  - {name: cafe_table_1, shape: table, type: cafe, pose: {x: 2.4, y: -1.6}}
  - {name: cafe_table_2, shape: table, type: cafe, pose: {x: 2.4, y: -5.5}}
  - {name: cafe_table_3, shape: table, type: cafe, pose: {x: -1.5, y: -5.5}}
  - {name: cafe_table_4, shape: table, type: cafe, pose: {x: 2.4, y: -9.0}}
  - {name: cafe_table_5, shape: table, type: cafe, pose: {x: -1.5, y: -9.0}}
  - {name: tray_table, shape: table, type: small, pose: {x: 2.0, y: 6.0}}
  - {name: serving_table, shape: table, type: small, pose: {x: -3.0, y: -9.0}}
