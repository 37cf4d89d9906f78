# The workspace study (issue 11): where can Phoebe pick a tray that someone put down, from
# wherever its navigation stopped? Both trays; per trial the tray's centre is placed
# anywhere within +-8 cm of the centre of the tray table's 0.4 m top and turned up to
# +-15 deg, the table's surface is 0.60, 0.65, 0.70 or 0.75 m high (scenario variants of
# the tray table, taken in turn), and the robot starts 0.45-0.65 m from the table's edge,
# up to 5 cm to the side and 5 deg off facing the table. The default profile finds a base
# stance from the perceived handles, aligns on its wheels and searches grasps; a placement
# with no feasible stance and grasp pair fails at stage `reach` before any motion.
# `--profile thesis` keeps the thesis's fixed stance (no alignment), so the report shows
# what alignment buys. Plot: plots/workspace.png.
name: manipulation_workspace
kind: manipulation
description: tray placements over the table top, table heights 0.60-0.75 m, robot starts of a navigation stop
scenario: cafe_manipulation
trials: 80
seed: 2026
profile: default
params:
  configurations:
    - {name: Tray1, scenario: cafe_manipulation, trials: 40}
    - {name: Tray2, scenario: cafe_manipulation_tray2, trials: 40}
  workspace:
    table_heights: [0.60, 0.65, 0.70, 0.75]
    tray_dx: [-0.08, 0.08]
    tray_dy: [-0.08, 0.08]
    tray_yaw_deg: 15
    start_distance: [0.45, 0.65]
    start_lateral: 0.05
    start_yaw_deg: 5
