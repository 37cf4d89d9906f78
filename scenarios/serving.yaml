# The serving campaign's start (issue 28): the integration scenario (Phoebe 0.57 m in front
# of tray1 on the tray table) with three paper cups of coffee on the tray, 0.2 L each (66 mm
# across, 8 cm tall, 85 % full: 0.25 kg with the coffee), on a non-slip tray mat (friction
# 0.9). They stand in a row between the handles, clear of the fingers; each is a free rigid
# body that can slide and tip (sim/cups.py), its coffee the spill model's (integration/spill.py).
name: serving
description: the integration start with three cups of coffee on tray1
extends: integration
tray:
  load:
    - {kind: cup, x: -0.10, y: 0.0, radius: 0.033, height: 0.08, mass: 0.25, friction: 0.9, fill: 0.85}
    - {kind: cup, x: 0.0, y: 0.0, radius: 0.033, height: 0.08, mass: 0.25, friction: 0.9, fill: 0.85}
    - {kind: cup, x: 0.10, y: 0.0, radius: 0.033, height: 0.08, mass: 0.25, friction: 0.9, fill: 0.85}
