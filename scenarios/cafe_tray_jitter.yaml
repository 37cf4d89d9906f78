name: cafe_tray_jitter
description: the cafe scene with the tray's pose on the table randomised per trial
extends: cafe
tray:
  jitter: {xy: 0.03, yaw_deg: 5.0}
