# Table 9 in the bistro (issue 28): the tables a cafe has besides a rectangular serving
# table. Phoebe picks tray1 from the small high counter (0.5 x 0.45 m top at 0.75 m: its
# foot and top limit the stance) and puts it on a round guest table (0.8 m and 0.7 m tops),
# a small high table turned 23 deg, or a square table in a corner, 5 trials each. The place
# stance keeps the tray's centre of mass over the top (it may overhang or turn;
# integration/place_stance.py); the lowering goes onto the surface seen in the depth cloud.
# docs/serving.md has the figures.
name: integration_bistro
kind: integration
description: Table 9 in the bistro - round guest tables, a high table, a corner table
scenario: bistro
trials: 20
seed: 2026
profile: default
keep_artifacts: 20
params:
  configurations:
    - {name: round 0.8 m, scenario: bistro, trials: 5, place_table: round_table_1}
    - {name: round 0.7 m, scenario: bistro, trials: 5, place_table: round_table_2}
    - {name: high table, scenario: bistro, trials: 5, place_table: high_table}
    - {name: corner table, scenario: bistro, trials: 5, place_table: corner_table}
