# OMPL planners compared as in OMPL's Planner Arena: four planners x two planning time limits,
# ten Tray1 trials per variant (8 variants, 80 trials in all; a trial takes 5-15 s).
# Each variant writes results/sweep_planners/<variant>/ (e.g. name=PRMstar,time_limit=1/);
# `waiter report results/sweep_planners` compares them (pass rates, plan_s, plan_length_rad, ...).
# RRTConnect stops at its first path; PRMstar, RRTstar and BITstar optimise until the time limit.
name: sweep_planners
kind: manipulation
description: dual-arm tray pick and place with each OMPL planner and time limit (Tray1)
scenario: cafe_manipulation
trials: 10
seed: 2026
profile: default
params:
  configurations:
    - {name: Tray1, scenario: cafe_manipulation, trials: 10}
sweep:
  params.planner.name: [RRTConnect, PRMstar, BITstar, RRTstar]
  params.planner.time_limit: [1.0, 3.0]
