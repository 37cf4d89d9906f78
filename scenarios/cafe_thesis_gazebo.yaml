# The thesis's conditions (cafe_thesis: Phoebe 0.57 m from and facing tray1, placed with care) on the
# thesis's own tables. In the thesis's Gazebo worlds (qasimimran1/robotic_waiter, cafe.world and
# my_test3.world at 4d88b50) the tray table and the serving table are the same model,
# `table_square`, whose model file is not in the repository. Its height is read from the thesis's
# Table 5: the "actual" handles, which the thesis read off Gazebo's link poses in the robot's frame
# (thesis.txt ~850), stand at z 0.705 m; tray_mod's tab is 0.0538 m above its base (the world
# files' inline tray_mod), so the tray stood on a top at about 0.650 m, 13 mm above the 0.637 m
# that the world file's spawn pose (tray at z 0.6935) implies. The code's fixed pre-grasp
# (z 0.713) needs the tab there too: on the thesis's arm model its open fingers clear a tab
# centred between about 0.703 and 0.722 m only. docs/fidelity.md, "The thesis's tables".
name: cafe_thesis_gazebo
description: thesis conditions on the thesis's Gazebo tables (tray and serving table tops at 0.650 m)
extends: cafe_thesis
table_heights: {tray_table: 0.650, serving_table: 0.650}
