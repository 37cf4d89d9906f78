# Negative control of Table 6 under the thesis's method (issue 23 item 4): the thesis profile with
# the perceived right handle replaced by the true one where the method uses it (the approach depth;
# params.thesis.control_exact_perception, a control flag, never in a profile) and an exact joint
# mirror (waiter's reflected left arm, robot_model: phoebe, instead of the thesis's literal copy).
# The thesis blamed its handle collisions on "inaccuracy of perception calculations" and its
# unequal arm motion on the robot not aligned with the tray: this control shows which of waiter's
# failure kinds go away when perception and the mirror are exact. Same seeds and tables as
# manipulation_thesis.
name: manipulation_thesis_control
kind: manipulation
description: negative control - the thesis's method with exact perception and an exact mirror
scenario: cafe_thesis_gazebo
trials: 60
seed: 2026
profile: thesis
params:
  configurations:
    - {name: Tray1, scenario: cafe_thesis_gazebo, trials: 30}
    - name: Tray2
      scenario: {extends: cafe_thesis_gazebo, name: cafe_thesis_gazebo_tray2, tray: {model: tray2}}
      trials: 30
  robot_model: phoebe
  thesis: {control_exact_perception: true}
