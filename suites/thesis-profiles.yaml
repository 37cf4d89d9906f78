# The thesis's test campaigns, Tables 5-8, run with the thesis's own methods and settings:
# perception and manipulation with profile `thesis` (its PCL parameters, the outermost-point
# rule, the strict mirror method), navigation with profile `fast` (1.85 m/s and 2.5 rad/s,
# the speeds of the thesis's test runs; `safe` is waiter's default). Results go to
# results/<campaign>-thesis/ and results/<campaign>-fast/, beside those of suite `thesis`.
# The expectations are the thesis's results (see suites/thesis.yaml): do the thesis's methods,
# rebuilt here, do at least as well as they did on Phoebe?
# Table 6 runs under the thesis's conditions (campaigns/manipulation_thesis.yaml: 0.57 m,
# facing the tray, careful placement, the thesis's tables and octomap); Table 9 with the thesis's tree
# in the same scene (campaigns/integration_thesis.yaml).
name: thesis-profiles
description: thesis Tables 5-9 with the thesis's profiles (thesis, fast)
campaigns:
  - campaign: perception
    profile: thesis
    expect:
      - pass_rate == 1
      - left_err_3d_mm.max <= 30
      - right_err_3d_mm.max <= 30
  - campaign: perception_tray2
    profile: thesis
    expect:
      - pass_rate == 1
  - campaign: manipulation_thesis
    profile: thesis
    expect:
      - "configuration == 'Tray1': pass_rate >= 0.8"
      - "configuration == 'Tray2': pass_rate >= 0.56"
  - campaign: navigation
    profile: fast
    expect:
      - pass_rate == 1
      - pos_error_mm.max <= 75
  - campaign: navigation_scenarios
    profile: fast
    expect:
      - "configuration == 'goal between the tables': pass_rate == 1"
      - "configuration == 'goal too close to the wall': pass_rate == 1"
      - "configuration == 'path too close to the table edge': pass_rate >= 0.6"
      - "configuration == 'obstacle added in the path': pass_rate >= 0.8"
  - campaign: integration_thesis          # Table 9: 14/20, in the thesis's scene (campaigns/integration_thesis.yaml)
    profile: thesis
    expect:
      - pass_rate >= 0.7
