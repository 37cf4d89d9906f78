# Issue 28: Table 9 with drinks. Three cups of coffee (85 % full) on tray1, free rigid bodies
# on the tray, their coffee a first-mode slosh model (docs/serving.md). "cafe": Table 9's
# thesis start, one delivery to the serving table (20 trials); "shift": three orders to three
# tables (serving_table and two small guest tables), a fresh loaded tray on the counter for
# each (10 trials). The default profile caps the carry's accelerations by what the cups
# allow; `--profile thesis` runs the thesis's own method under the same load, without caps.
name: serving
kind: serving
description: Table 9 with three cups on the tray (spill model), and a shift of three orders
scenario: serving
trials: 30
seed: 2026
profile: default
trial_timeout_s: 3600       # a shift trial is three Table 9 trials (~160 s CPU; far more wall on a loaded machine)
keep_artifacts: 30          # every trial's bt.json and slosh samples
params:
  configurations:
    - {name: cafe, scenario: serving, trials: 20}
    - {name: shift, scenario: serving_shift, trials: 10, orders: [serving_table, guest_table_1, guest_table_2]}
  place: {table: serving_table}
