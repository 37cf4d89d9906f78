name: cafe_manipulation_tray2
description: the manipulation scene with tray2 (raised bridge handles)
extends: cafe_manipulation
tray: {model: tray2}
