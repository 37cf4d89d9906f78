# The serving campaign's start (issue 28): the integration scenario (Phoebe 0.57 m in front
# of tray1 on the tray table) with three cups of coffee on the tray, 85 % full: 8 cm across,
# 9 cm tall, 0.3 kg each with the coffee. They stand between the handles, clear of the
# fingers; each is a free rigid body that can slide and tip (sim/cups.py), its coffee the
# spill model's (integration/spill.py).
name: serving
description: the integration start with three cups of coffee on tray1
extends: integration
tray:
  load:
    - {kind: cup, x: -0.10, y: 0.0, radius: 0.04, height: 0.09, mass: 0.3, friction: 0.6, fill: 0.85}
    - {kind: cup, x: 0.0, y: 0.0, radius: 0.04, height: 0.09, mass: 0.3, friction: 0.6, fill: 0.85}
    - {kind: cup, x: 0.10, y: 0.0, radius: 0.04, height: 0.09, mass: 0.3, friction: 0.6, fill: 0.85}
