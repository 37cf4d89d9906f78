image: bistro.pgm
resolution: 0.05
origin: [-9.025, -9.025, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary
