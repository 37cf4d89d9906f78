# The thesis's test campaigns, Tables 5-8, with waiter's default profiles (ours):
#   waiter run suite thesis --junit results/junit.xml
# runs them one after the other into results/ and writes results/report.md and report.html.
# The expectations are the thesis's own results as lower bounds: the rebuild must do at least
# as well as Phoebe did (Table 5: both handles within the gripper's slack in 3/10 tests, the
# worst error about 28 mm; Table 6: Tray1 24/30, Tray2 17/30; Table 7: 10/10 reached, the worst pose error about
# 75 mm; Table 8: 5/5, 5/5 refused, 3/5, 4/5).
# Table 9 (integration: perceive, pick, carry, place, by a behaviour tree): the thesis passed 14/20.
name: thesis
description: thesis Tables 5-8 with the default profiles
campaigns:
  - campaign: perception                  # Table 5, tray1
    # a pass is both handles within the gripper's 11.5 mm slack; the thesis's own Table 5 rows
    # meet that in 3/10 tests (docs/fidelity.md), and waiter's default robot now has
    # calibration errors (handles 5-15 mm off), so the bound is the thesis's 3/10
    expect:
      - pass_rate >= 0.3
      - left_err_3d_mm.max <= 30
      - right_err_3d_mm.max <= 30
  - campaign: perception_tray2            # Table 5 for tray2's bridge handles
    expect:
      - pass_rate == 1
  - campaign: manipulation                # Table 6
    expect:
      - "configuration == 'Tray1': pass_rate >= 0.8"
      - "configuration == 'Tray2': pass_rate >= 0.56"
  - campaign: navigation                  # Table 7
    expect:
      - pass_rate == 1
      - pos_error_mm.max <= 75
  - campaign: navigation_scenarios        # Table 8
    expect:
      - "configuration == 'goal between the tables': pass_rate == 1"
      - "configuration == 'goal too close to the wall': pass_rate == 1"
      - "configuration == 'path too close to the table edge': pass_rate >= 0.6"
      - "configuration == 'obstacle added in the path': pass_rate >= 0.8"
  - campaign: integration                 # Table 9
    expect:
      - pass_rate >= 0.7
