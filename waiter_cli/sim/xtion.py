"""The Xtion PRO LIVE depth model (``noise.model: xtion``), applied by ``DepthCamera``.

The model is a PrimeSense structured-light sensor
(Kinect v1 / Xtion PRO LIVE), applied to the rendered image in this order (every draw from
the trial's ``camera`` stream, a fixed number per frame so the stream never depends on the
scene):

1. **Projector shadow.** The IR projector sits ``baseline`` = 7.5 cm to the right of the IR
   camera (Khoshelham & Elberink 2012, "Accuracy and resolution of Kinect depth data for
   indoor mapping applications", Sensors 12:1437: b ~ 7.5 cm, f ~ 580 px). A pixel whose
   surface point the projector's rays cannot reach (another point along the same
   epipolar row hides it: its projector column u - f b / z is not smaller than every one
   to its right) gets no depth: the shadow band on the far side of every foreground edge.
2. **Depth edges.** Pixels within ``edge_px`` sensor pixels of a disparity step >
   ``edge_jump_px`` (the block matcher's window straddles two depths) drop out with
   ``edge_dropout`` (an image rendered coarser than 640 px drops the part of its pixels
   that lies in that band).
3. **Grazing angles.** The incidence angle theta between the ray and the surface normal
   (from the exact depth image); the dropout probability ramps from 0 to 1 over
   ``grazing_deg`` (70-85 deg: Nguyen, Izadi & Lovell 2012, "Modeling Kinect sensor noise
   for improved 3D reconstruction and tracking", 3DIMPVT: noise grows sharply past ~70 deg
   and returns vanish towards 90 deg).
4. **Lateral noise.** Each pixel reads the scene at a position displaced by
   round(N(0, sigma_L)) pixels in row and column, sigma_L = 0.8 + 0.035 theta / (pi/2 - theta)
   px (Nguyen et al. 2012, at 640 px; constant in pixels, so the lateral error in metres is
   sigma_L z / f and grows with z), keeping its own ray: edges jitter and slanted surfaces
   get the depth of a neighbouring spot.
5. **Disparity noise and quantisation.** d = f b / z (px) gets Gaussian noise of
   ``disparity_sigma_px`` = 0.07 px and is rounded to 1/``subpixel`` = 1/8 px (the 11-bit
   normalised disparity of the PrimeSense chip). Khoshelham & Elberink: inverse depth
   changes by 2.85e-5 cm^-1 per disparity unit (= 1/(8 f b)), so the depth step is
   2.85e-3 z^2 m (2.9 mm at 1 m, 7 cm at 5 m) and the random error, quadratic in z,
   reaches ~4 cm at 5 m: sigma_z = z^2 sigma_d / (f b) -> sigma_d = 0.56 units = 0.07 px.
   The axial term of Nguyen et al. for large angles, 0.0001 / sqrt(z) theta^2 / (pi/2 - theta)^2
   m, is added in quadrature.
6. **Range.** No depth nearer than ``min_range`` (0.5 m) or farther than ``max_range``
   (5 m): the Kinect's working range in Khoshelham & Elberink 2012.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from waiter_cli.config.scenario import XtionNoise


_TABLE_SIZE = 1 << 16


@functools.cache
def _normal_table() -> np.ndarray:
    """The standard normal's quantiles at the centres of 65536 equiprobable bins (float32):
    a uniform 16-bit index into it is a normal deviate (tails cut at 4.3 sigma)."""
    from scipy.special import ndtri

    return ndtri((np.arange(_TABLE_SIZE) + 0.5) / _TABLE_SIZE).astype(np.float32)


def _dilate(mask: np.ndarray, n: int) -> np.ndarray:
    """Binary dilation by n pixels (4-neighbourhood, n times)."""
    for _ in range(n):
        m = mask.copy()
        m[1:] |= mask[:-1]
        m[:-1] |= mask[1:]
        m[:, 1:] |= mask[:, :-1]
        m[:, :-1] |= mask[:, 1:]
        mask = m
    return mask


def projector_shadow(z: np.ndarray, f_px: float, baseline: float) -> np.ndarray:
    """HxW bool: pixels the projector (at +baseline along optical x) cannot light. ``z`` is
    the exact depth (nan = nothing). Along each row the projector column u - f b / z must
    be smaller than that of every pixel to the right; a nearer surface to the right whose
    projector column is at or left of this pixel's hides it."""
    h, w = z.shape
    up = np.where(np.isfinite(z), np.arange(w)[None, :] - f_px * baseline / np.where(np.isfinite(z), z, 1.0), np.inf)
    right_min = np.minimum.accumulate(up[:, ::-1], axis=1)[:, ::-1]
    right_min = np.concatenate([right_min[:, 1:], np.full((h, 1), np.inf)], axis=1)
    return right_min < up


def _derivative(z: np.ndarray, axis: int) -> np.ndarray:
    """dz per pixel along ``axis``: the forward or backward difference, whichever changes
    less (so a depth edge does not tilt the normal of the surface beside it)."""
    f = np.diff(z, axis=axis, append=np.nan)
    b = np.diff(z, axis=axis, prepend=np.nan)
    return np.where((np.abs(b) < np.abs(f)) | np.isnan(f), b, f)


def incidence(z: np.ndarray, rx: np.ndarray, ry: np.ndarray, f_px: float) -> np.ndarray:
    """HxW incidence angle (rad) between each pixel's ray and the surface normal, from the
    exact depth image; nan where there is no depth (float32: it only sets probabilities).
    For P = z(u, v) (x, y, 1) the normal is (-z_u, -z_v, x z_u + y z_v + z / f) and its
    dot product with the ray (x, y, 1) is z / f."""
    z = z.astype(np.float32)
    rx, ry = rx.astype(np.float32), ry.astype(np.float32)
    zu, zv = _derivative(z, 1), _derivative(z, 0)
    zf = z / np.float32(f_px)
    nz = rx * zu + ry * zv + zf
    norm = np.sqrt((zu * zu + zv * zv + nz * nz) * (rx * rx + ry * ry + np.float32(1.0)))
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = np.abs(zf) / norm
    return np.arccos(np.clip(cos, 0.0, 1.0))


@dataclass
class XtionGeometry:
    """What the Xtion model derives from one exact depth image (no randomness): reused for
    every frame of a still scene."""

    z32: np.ndarray  # exact depth (float32), nan = nothing
    p_drop: np.ndarray  # dropout probability (edges, grazing angles), float32
    shadow: np.ndarray  # bool, in the projector's shadow
    s_theta: np.ndarray  # large-angle axial sigma times sqrt(z) (m^1.5), float32
    s_lat: np.ndarray  # lateral sigma (render px), float32
    row_index: np.ndarray  # HxW row of each pixel (int32, broadcast view)
    col_index: np.ndarray

    @property
    def z(self) -> np.ndarray:
        return self.z32


def xtion_geometry(z: np.ndarray, rx: np.ndarray, ry: np.ndarray, f_render: float,
                   noise: XtionNoise) -> XtionGeometry:
    h, w = z.shape
    px = w / 640.0  # render pixels per sensor pixel
    seen = np.isfinite(z)
    p_drop = np.zeros((h, w), dtype=np.float32)
    if noise.edge_px > 0 and noise.edge_dropout > 0:
        d = np.where(seen, np.float32(noise.focal_px * noise.baseline) / np.where(seen, z, 1.0).astype(np.float32),
                     np.float32(0.0))  # nothing = far
        jump_c = np.abs(np.diff(d, axis=1)) > noise.edge_jump_px
        jump_r = np.abs(np.diff(d, axis=0)) > noise.edge_jump_px
        edge = np.zeros((h, w), dtype=bool)
        edge[:, 1:] |= jump_c
        edge[:, :-1] |= jump_c
        edge[1:] |= jump_r
        edge[:-1] |= jump_r
        # the band is edge_px sensor pixels wide on each side: ring k (1 = the pixels at the
        # step) of this image drops with edge_dropout times the part of it inside the band
        # (at 640 px rings 1 and 2 fully; at 80 px ring 1 with a quarter of it)
        band = noise.edge_px * px
        ring, seen_rings = edge, edge.copy()
        for k in range(1, int(np.ceil(band)) + 1):
            if k > 1:
                grown = _dilate(seen_rings, 1)
                ring, seen_rings = grown & ~seen_rings, grown
            p_drop[ring] = noise.edge_dropout * min(1.0, band - (k - 1))
    theta = np.nan_to_num(incidence(z, rx, ry, f_render), nan=0.0)
    g0, g1 = np.radians(noise.grazing_deg)
    p_drop = np.maximum(p_drop, np.clip((theta - np.float32(g0)) / np.float32(g1 - g0), 0.0, 1.0))
    shadow = projector_shadow(z, f_render, noise.baseline) if noise.shadow else np.zeros((h, w), dtype=bool)
    th = np.minimum(theta, np.float32(np.radians(89.0)))
    s_lat = np.float32(noise.scale * px) * (np.float32(noise.lateral_sigma_px)
                                            + np.float32(0.035) * th / (np.float32(np.pi / 2) - th))
    # Nguyen's large-angle axial term without its 1/sqrt(z) (applied per frame at the sampled depth)
    s_theta = np.float32(1e-4) * th * th / (np.float32(np.pi / 2) - th) ** 2
    rows = np.broadcast_to(np.arange(h, dtype=np.int32)[:, None], (h, w))
    cols = np.broadcast_to(np.arange(w, dtype=np.int32)[None, :], (h, w))
    return XtionGeometry(z.astype(np.float32), p_drop, shadow, s_theta, s_lat, rows, cols)


def xtion_sample(g: XtionGeometry, noise: XtionNoise, rng: np.random.Generator) -> np.ndarray:
    """One noisy frame (HxW float64 depth, nan = no depth) of the scene ``g`` (float32
    inside: 0.1 um at 1 m, ample against mm-scale noise, and twice as fast)."""
    h, w = g.z.shape
    f32 = np.float32
    fs_b = f32(noise.focal_px * noise.baseline)  # sensor disparity (px) times depth
    # a fixed number of draws per frame; standard normal deviates by table look-up (3x faster)
    u_drop = rng.random((h, w), dtype=f32)
    normal = _normal_table()[rng.integers(0, _TABLE_SIZE, size=(3, h, w), dtype=np.uint16)]
    lat, n_d = normal[:2], normal[2]
    zm = g.z32.copy()
    zm[(u_drop < g.p_drop) | g.shadow] = np.nan
    # lateral: read the (masked) image at a displaced pixel, keep the own ray
    lat *= g.s_lat
    rows = np.rint(lat[0]).astype(np.int32)
    rows += g.row_index
    np.clip(rows, 0, h - 1, out=rows)
    cols = np.rint(lat[1]).astype(np.int32)
    cols += g.col_index
    np.clip(cols, 0, w - 1, out=cols)
    rows *= w
    rows += cols
    flat = rows.reshape(-1)
    zl = zm.reshape(-1)[flat]
    # disparity noise (+ Nguyen's large-angle axial term, in quadrature) and quantisation
    ok = np.isfinite(zl)
    zz = np.where(ok, zl, f32(1.0))
    s_d = g.s_theta.reshape(-1)[flat] * fs_b / (zz * zz * np.sqrt(zz))
    s_d *= s_d
    s_d += f32(noise.disparity_sigma_px) ** 2
    np.sqrt(s_d, out=s_d)
    s_d *= f32(noise.scale)
    disp = fs_b / zz
    disp += n_d.reshape(-1) * s_d
    disp *= f32(noise.subpixel)
    np.rint(disp, out=disp)
    disp /= f32(noise.subpixel)
    ok &= disp > 0
    out = np.full(h * w, np.nan)
    z_out = fs_b / disp[ok]
    z_out[~((z_out >= noise.min_range) & (z_out <= noise.max_range))] = np.nan
    out[ok] = z_out
    return out.reshape(h, w)


def xtion_depth(z: np.ndarray, rx: np.ndarray, ry: np.ndarray, f_render: float,
                noise: XtionNoise, rng: np.random.Generator) -> np.ndarray:
    """The depth image (HxW, nan = no depth) an Xtion returns for the exact depth ``z``
    (HxW, nan = nothing) rendered with focal length ``f_render`` px; ``rx``, ``ry`` are the
    pixels' ray slopes. See the module docstring for the model and its sources."""
    return xtion_sample(xtion_geometry(z, rx, ry, f_render, noise), noise, rng)
