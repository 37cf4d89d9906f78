"""``waiter replay``: a recorded trial (``sim.recorder``) played back into a fresh scene and
written as an MP4 (``scene``: the trial's world rebuilt from the results folder; ``video``:
the frames, their overlays and the H.264 file; ``cli``: the command)."""
