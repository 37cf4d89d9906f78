"""Temporal fusion of the depth frames of a still camera into one depth image.

A structured-light sensor's noise and its dropouts at depth edges and grazing surfaces
change from frame to frame while the scene does not (the robot and the PTU stand still
while the tray is looked at), so k frames fused per pixel give a cloud with less noise and
fewer holes: the median of the frames that returned a depth at the pixel, the pixel kept
if at least ``min_valid`` did. numpy only, deterministic.
"""

from __future__ import annotations

import numpy as np


def fuse_depth(depths: list[np.ndarray], min_valid: int = 1) -> np.ndarray:
    """Per-pixel median over the finite values of the frames ``depths`` (each HxW, nan = no
    depth); nan where fewer than ``min_valid`` frames have a value."""
    if len(depths) == 1:
        out = np.array(depths[0], dtype=np.float64, copy=True)
        if min_valid > 1:
            out[:] = np.nan
        return out
    n = sum(np.isfinite(d).astype(np.int8) for d in depths)
    if len(depths) <= 3:  # closed form: the sum minus the extremes of three, else the mean
        total = np.nansum(np.stack(depths), axis=0)
        med = total / np.maximum(n, 1)
        if len(depths) == 3:
            three = n == 3
            lo = np.fmin(np.fmin(depths[0], depths[1]), depths[2])
            hi = np.fmax(np.fmax(depths[0], depths[1]), depths[2])
            med[three] = (total - lo - hi)[three]
        med[n < max(1, min_valid)] = np.nan
        return med
    stack = np.sort(np.stack(depths), axis=0)  # nan sorts last
    n = np.isfinite(stack).sum(axis=0)
    lo = np.maximum((n - 1) // 2, 0)[None]
    hi = np.maximum(n // 2, 0)[None]
    med = 0.5 * (np.take_along_axis(stack, lo, 0)[0] + np.take_along_axis(stack, hi, 0)[0])
    med[n < max(1, min_valid)] = np.nan
    return med
