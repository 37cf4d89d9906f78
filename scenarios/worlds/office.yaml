# An office floor (10 x 6 m): a 2 m corridor along the south wall, two rooms off it through
# 1.5 m doorways, and in the north-east corner of room B a 1.4 x 1.4 m store room behind a
# 0.8 m doorway (narrower than Phoebe's 0.92 m: its inside can only be seen from outside).
# Furniture against the walls (desk, cabinet, shelf, a bench in the corridor), a round table
# and a pillar. Inner walls are boxes as high as the outer walls.
name: office
description: 10 x 6 m office, corridor, two rooms (1.5 m doors), a store room behind a 0.8 m door
interior: {x: [0.0, 10.0], y: [0.0, 6.0]}
walls: {thickness: 0.1, height: 1.2}
table_types:
  round:
    top: round
    top_size: [0.913, 0.913]
    top_thickness: 0.04
    height: 0.775
    column: [0.042, 0.042]
    foot: [0.56, 0.56, 0.03]
objects:
  # corridor's north wall (y 2.0-2.1) with doors x 1.5-3.0 (room A) and x 6.5-8.0 (room B)
  - {name: wall_c1, shape: box, size: [1.5, 0.1, 1.2], pose: {x: 0.75, y: 2.05, z: 0.6}}
  - {name: wall_c2, shape: box, size: [3.5, 0.1, 1.2], pose: {x: 4.75, y: 2.05, z: 0.6}}
  - {name: wall_c3, shape: box, size: [2.0, 0.1, 1.2], pose: {x: 9.0, y: 2.05, z: 0.6}}
  # wall between room A and room B
  - {name: wall_ab, shape: box, size: [0.1, 3.9, 1.2], pose: {x: 4.55, y: 4.05, z: 0.6}}
  # store room: west wall x 8.5-8.6 (door y 5.0-5.8), south wall y 4.5-4.6
  - {name: store_w1, shape: box, size: [0.1, 0.5, 1.2], pose: {x: 8.55, y: 4.75, z: 0.6}}
  - {name: store_w2, shape: box, size: [0.1, 0.2, 1.2], pose: {x: 8.55, y: 5.9, z: 0.6}}
  - {name: store_s, shape: box, size: [1.5, 0.1, 1.2], pose: {x: 9.25, y: 4.55, z: 0.6}}
  # furniture
  - {name: desk, shape: box, size: [1.4, 0.7, 0.75], pose: {x: 1.2, y: 5.65, z: 0.375}, color: [0.6, 0.5, 0.35, 1]}
  - {name: cabinet, shape: box, size: [0.45, 1.0, 1.8], pose: {x: 0.225, y: 3.5, z: 0.9}, color: [0.4, 0.4, 0.45, 1]}
  - {name: table_a, shape: table, type: round, pose: {x: 3.1, y: 4.1}}
  - {name: shelf_b, shape: box, size: [1.5, 0.4, 1.5], pose: {x: 5.45, y: 2.3, z: 0.75}, color: [0.5, 0.4, 0.3, 1]}
  - {name: pillar, shape: box, size: [0.3, 0.3, 1.2], pose: {x: 6.6, y: 4.4, z: 0.6}}
  - {name: bench, shape: box, size: [1.5, 0.4, 0.45], pose: {x: 4.0, y: 0.2, z: 0.225}, color: [0.45, 0.3, 0.2, 1]}
  - {name: crate, shape: box, size: [0.5, 0.5, 0.5], pose: {x: 9.5, y: 5.5, z: 0.25}}
