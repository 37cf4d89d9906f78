name: cafe_tray2
description: the cafe scene with tray2 (raised bridge handles, the hard case)
extends: cafe
tray: {model: tray2}
