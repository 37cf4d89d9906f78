"""Pure navigation cores (numpy/scipy only, no simulator): occupancy grids and log-odds
mapping (:mod:`.grid`), ROS map files (:mod:`.mapio`), costmaps (:mod:`.costmap`), the
global planner (:mod:`.planner`), the DWA local planner (:mod:`.dwa`), the AMCL-like
particle filter (:mod:`.localisation`) and scan matching (:mod:`.scanmatch`)."""
