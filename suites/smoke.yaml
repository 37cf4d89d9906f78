# A quick check for pull requests (about a minute on two cores, plus the install): a few
# trials of each thesis campaign with the default profiles.
#   waiter run suite smoke --junit results/junit.xml
# Trials run in order, so a few trials cover only a campaign's first configurations:
# manipulation's 8 are all Tray1 (Tray2 starts at trial 30; perception_tray2 covers tray2's
# handles); navigation_scenarios' 10 are "goal between the tables" and "goal too close to
# the wall" (refused), five each.
name: smoke
description: a few trials of every thesis campaign, for pull requests
campaigns:
  - campaign: perception
    trials: 5
    # the default robot's calibration errors put the handles 5-15 mm off: the thesis's 3/10
    # within the 11.5 mm slack is the bound (suites/thesis.yaml)
    expect: [pass_rate >= 0.3, left_err_3d_mm.max <= 30, right_err_3d_mm.max <= 30]
  - campaign: perception_tray2
    trials: 3
    expect: [pass_rate == 1]
  - campaign: manipulation
    trials: 8
    expect: ["configuration == 'Tray1': pass_rate >= 0.6"]
  - campaign: navigation
    trials: 3
    expect: [pass_rate == 1]
  - campaign: navigation_scenarios
    trials: 10
    expect:
      - "configuration == 'goal between the tables': pass_rate >= 0.8"
      - "configuration == 'goal too close to the wall': pass_rate == 1"
