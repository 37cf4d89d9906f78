name: cafe_manipulation_tray2
description: the manipulation scene (Phoebe 0.57 m from the tray) with tray2 (raised bridge handles)
extends: cafe_manipulation
tray: {model: tray2}
