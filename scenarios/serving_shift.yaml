# The serving campaign's shift (issue 28): the serving start (three cups of coffee on tray1 on
# the counter, the tray table) and two small guest tables the cafe's map does not have
# (extra_objects: the robot's sensors see them, its map not), beside the serving table: the
# shift's orders go to serving_table, guest_table_1 and guest_table_2.
name: serving_shift
description: the serving start with two small guest tables added to the cafe
extends: serving
extra_objects:
  - {name: guest_table_1, shape: table, type: small, pose: {x: -2.6, y: 2.0}}
  - {name: guest_table_2, shape: table, type: small, pose: {x: 0.4, y: -3.6}}
