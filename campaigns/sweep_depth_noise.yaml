# Table 5 under more and less depth noise: the Xtion model's disparity and lateral noise sigmas
# scaled by 0.5, 1, 2 and 4 (XtionNoise.scale; 1 is the model of the scenario `cafe`; the
# quantisation, shadows and dropouts stay), for waiter's perception (`default`) and the
# thesis's (`thesis`): 8 variants x 10 trials.
name: sweep_depth_noise
kind: perception
description: handle detection as the depth noise grows, both perception profiles
scenario: cafe
trials: 10
seed: 2026
params:
  ptu: {pan: 0.0, tilt: -0.7}    # LookAtTheTray
sweep:
  profile: [default, thesis]
  scenario.sensors.camera.noise.scale: [0.5, 1, 2, 4]
