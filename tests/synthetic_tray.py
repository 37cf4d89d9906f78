"""Synthetic depth-camera clouds of tray1 on the small tray table, for the perception tests.

A pinhole camera (Xtion-like, 640x480, f = 577.2 px by default) ray-casts a scene of boxes:
the floor, the square tray table (top 0.4 x 0.4 x 0.04, its column) and tray1 (base plate,
four walls, a flat handle tab at each end of the long axis with an end lip). Only the first
surface hit along each pixel ray is kept, so -- as with a rendered depth image -- a cloud
holds only surfaces facing the camera, the walls occlude part of the base and the handle
ends' outer faces are unseen. Axial (Kinect/Xtion-style) depth noise
``sigma(z) = 0.0012 + 0.0019 * (z - 0.4)**2`` (z = depth along the optical axis) moves
each point along its ray.

The tray geometry follows /work/shared/reference/original_setup.md ("Trays"); where the
reference gives no number (heights of the walls / tabs / lip) the values in
:class:`TrayGeometry` are a guess. The ground-truth handle reference point is the outermost
point of each handle along the tray's long axis, at the centre of the tab's cross-section
in the other two axes.

This module is for tests only; the real clouds come from the PyBullet camera.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

# ----------------------------------------------------------------------------- geometry


@dataclass(frozen=True)
class TrayGeometry:
    """tray1 (or, with handle_style "bridge", tray2) in its own frame: x = long axis,
    y = lateral, z up, origin at the centre of the bottom of the base plate (which rests
    on the table)."""

    base: tuple[float, float, float] = (0.36, 0.25, 0.01)  # x, y, z sizes
    wall_height: float = 0.05  # walls stand on the base plate
    wall_thickness: float = 0.01
    long_wall_y: float = 0.12  # long walls centred at y = +-0.12
    short_wall_x: float = 0.175  # short walls centred at x = +-0.175, 0.23 long
    short_wall_length: float = 0.23
    tab_x: tuple[float, float] = (0.172, 0.272)  # tab extent along |x|
    tab_width: float = 0.01  # along y
    tab_thickness: float = 0.01  # along z
    tab_top: float = 0.06  # flush with the wall tops (base 0.01 + wall 0.05)
    lip_thickness: float = 0.01  # along x, flush with the tab's outer end
    lip_height: float = 0.03  # from the tab's bottom upwards (negative: downwards)
    # "bridge" = tray2: instead of tabs, a bar over each short wall (0.10 long along y,
    # 0.01 thick along x, 0.005 high) on two posts 0.025 high at y = +-0.045
    handle_style: str = "tab"
    bridge: tuple[float, float, float] = (0.10, 0.01, 0.005)
    post_height: float = 0.025
    post_y: float = 0.045

    def boxes(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Axis-aligned boxes (lo, hi) in the tray frame."""
        bx, by, bz = self.base
        h0, h1 = bz, bz + self.wall_height
        t = self.wall_thickness
        out = [((-bx / 2, -by / 2, 0.0), (bx / 2, by / 2, bz))]
        for s in (1.0, -1.0):
            yc = s * self.long_wall_y
            out.append(((-bx / 2, yc - t / 2, h0), (bx / 2, yc + t / 2, h1)))
            xc = s * self.short_wall_x
            L = self.short_wall_length / 2
            out.append(((xc - t / 2, -L, h0), (xc + t / 2, L, h1)))
        if self.handle_style == "bridge":
            L, t_b, h_b = self.bridge
            z0 = h1 + self.post_height
            for s in (1.0, -1.0):
                xc = s * self.short_wall_x
                out.append(((xc - t_b / 2, -L / 2, z0), (xc + t_b / 2, L / 2, z0 + h_b)))
                for py in (self.post_y, -self.post_y):
                    out.append(((xc - t / 2, py - t / 2, h1), (xc + t / 2, py + t / 2, z0)))
            return [(np.array(lo, float), np.array(hi, float)) for lo, hi in out]
        for s in (1.0, -1.0):
            x0, x1 = self.tab_x
            w = self.tab_width / 2
            z1 = self.tab_top
            z0 = z1 - self.tab_thickness
            out.append(_mirror((x0, -w, z0), (x1, w, z1), s))
            if self.lip_height > 0:
                lz0, lz1 = z0, z0 + self.lip_height
            else:
                lz0, lz1 = z1 + self.lip_height, z1
            out.append(_mirror((x1 - self.lip_thickness, -w, lz0), (x1, w, lz1), s))
        return [(np.array(lo, float), np.array(hi, float)) for lo, hi in out]

    def handle_refs(self) -> np.ndarray:
        """Ground-truth handle points in the tray frame, rows (+x end, -x end)."""
        if self.handle_style == "bridge":
            end = self.short_wall_x + self.bridge[1] / 2
            zc = self.base[2] + self.wall_height + self.post_height + self.bridge[2] / 2
            return np.array([[end, 0.0, zc], [-end, 0.0, zc]])
        end = self.tab_x[1]
        zc = self.tab_top - self.tab_thickness / 2
        return np.array([[end, 0.0, zc], [-end, 0.0, zc]])


def _mirror(lo, hi, s):
    if s > 0:
        return lo, hi
    return (-hi[0], lo[1], lo[2]), (-lo[0], hi[1], hi[2])


@dataclass(frozen=True)
class Camera:
    position: tuple[float, float, float] = (0.03, -0.007, 1.32)
    pitch: float = 0.70  # rad, looking down (the thesis used PTU tilt -0.7)
    width: int = 640
    height: int = 480
    focal_px: float = 577.2
    clip: tuple[float, float] = (0.08, 5.0)

    def rays(self) -> tuple[np.ndarray, np.ndarray]:
        """(origin (3,), directions (H*W, 3)) in base_footprint, scaled so that each
        direction has unit length along the optical axis (ray parameter = depth)."""
        return _rays(self)


@functools.lru_cache(maxsize=4)
def _rays(cam: Camera) -> tuple[np.ndarray, np.ndarray]:
    p = cam.pitch
    fwd = np.array([np.cos(p), 0.0, -np.sin(p)])
    right = np.array([0.0, -1.0, 0.0])
    down = np.cross(fwd, right)
    j, i = np.meshgrid(np.arange(cam.width), np.arange(cam.height))
    u = (j.ravel() + 0.5 - cam.width / 2) / cam.focal_px
    v = (i.ravel() + 0.5 - cam.height / 2) / cam.focal_px
    d = fwd[None, :] + u[:, None] * right[None, :] + v[:, None] * down[None, :]
    d.setflags(write=False)
    return np.array(cam.position, float), d


@dataclass(frozen=True)
class Scene:
    tray_xy: tuple[float, float] = (0.57, 0.0)
    tray_yaw: float = 0.0  # rad; 0 = tray long axis along the robot's y axis
    table_z: float = 0.637  # table surface height
    table_centre: tuple[float, float] = (0.62, 0.0)
    table_size: float = 0.4
    table_thickness: float = 0.04
    with_tray: bool = True
    with_floor: bool = True
    geometry: TrayGeometry = field(default_factory=TrayGeometry)
    camera: Camera = field(default_factory=Camera)

    def tray_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Rotation (tray frame -> base) and translation of the tray frame."""
        a = np.pi / 2 + self.tray_yaw
        R = np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0], [0, 0, 1]])
        return R, np.array([self.tray_xy[0], self.tray_xy[1], self.table_z])

    def objects(self) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
        """(lo, hi, R, t) boxes: a point q of the box frame is R @ q + t in base."""
        eye = np.eye(3)
        cx, cy = self.table_centre
        s, zt, th = self.table_size / 2, self.table_z, self.table_thickness
        out = [
            (np.array([cx - s, cy - s, zt - th]), np.array([cx + s, cy + s, zt]), eye, np.zeros(3)),
            (np.array([cx - 0.021, cy - 0.021, 0.0]), np.array([cx + 0.021, cy + 0.021, zt - th]), eye, np.zeros(3)),
        ]
        if self.with_floor:
            out.append((np.array([-6.0, -6.0, -0.1]), np.array([6.0, 6.0, 0.0]), eye, np.zeros(3)))
        if self.with_tray:
            R, t = self.tray_pose()
            out += [(lo, hi, R, t) for lo, hi in self.geometry.boxes()]
        return out

    def handle_truth(self) -> tuple[np.ndarray, np.ndarray]:
        """Ground-truth (left, right) handle reference points in base_footprint."""
        R, t = self.tray_pose()
        refs = self.geometry.handle_refs() @ R.T + t
        left, right = (refs[0], refs[1]) if refs[0, 1] >= refs[1, 1] else (refs[1], refs[0])
        return left, right


# ----------------------------------------------------------------------------- rendering

_DEPTH_CACHE: dict[Scene, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}


def render_depth(scene: Scene) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Noise-free ray cast: (origin, directions of the rays that hit, depths). Cached."""
    if scene in _DEPTH_CACHE:
        return _DEPTH_CACHE[scene]
    origin, d = scene.camera.rays()
    best = np.full(len(d), np.inf)
    objects = scene.objects()
    # Tray parts are tested only on the rays that hit the tray's bounding box.
    groups: dict[int, list] = {}
    for lo, hi, R, t in objects:
        groups.setdefault(id(R), []).append((lo, hi, R, t))
    for group in groups.values():
        R, t = group[0][2], group[0][3]
        o = R.T @ (origin - t)
        dl = d @ R
        dl = np.where(np.abs(dl) < 1e-12, 1e-12, dl)
        inv = 1.0 / dl
        idx = np.arange(len(d))
        if len(group) > 1:
            lo = np.min([g[0] for g in group], axis=0)
            hi = np.max([g[1] for g in group], axis=0)
            tmin, tmax = _slab(o, inv, lo, hi)
            idx = np.flatnonzero((tmax >= tmin) & (tmax > 0))
        for lo, hi, _, _ in group:
            tmin, tmax = _slab(o, inv[idx], lo, hi)
            hit = (tmax >= tmin) & (tmin > 0) & (tmin < best[idx])
            best[idx[hit]] = tmin[hit]
    near, far = scene.camera.clip
    ok = np.isfinite(best) & (best >= near) & (best <= far)
    out = (origin, d[ok], best[ok])
    _DEPTH_CACHE[scene] = out
    return out


def _slab(o, inv, lo, hi):
    t1 = (lo - o) * inv
    t2 = (hi - o) * inv
    a = np.minimum(t1, t2)
    b = np.maximum(t1, t2)
    tmin = np.maximum(np.maximum(a[:, 0], a[:, 1]), a[:, 2])
    tmax = np.minimum(np.minimum(b[:, 0], b[:, 1]), b[:, 2])
    return tmin, tmax


def noise_sigma(depth: np.ndarray) -> np.ndarray:
    return 0.0012 + 0.0019 * (depth - 0.4) ** 2


def make_cloud(
    scene: Scene,
    rng: np.random.Generator | None,
    noise_scale: float = 1.0,
    outlier_fraction: float = 0.0,
    outlier_range: float = 0.05,
) -> np.ndarray:
    """The scene's point cloud in base_footprint, (N, 3); rng None = noise-free.
    ``outlier_fraction`` of the points get a depth error uniform in +-outlier_range."""
    origin, d, z = render_depth(scene)
    if rng is not None and noise_scale > 0:
        z = z + rng.normal(size=z.shape) * noise_sigma(z) * noise_scale
    if rng is not None and outlier_fraction > 0:
        bad = rng.random(z.shape) < outlier_fraction
        z = np.where(bad, z + rng.uniform(-outlier_range, outlier_range, size=z.shape), z)
    return origin[None, :] + d * z[:, None]


def tray_cloud(
    x: float = 0.57,
    y: float = 0.0,
    yaw: float = 0.0,
    *,
    table_z: float = 0.637,
    seed: int | None = 0,
    noise_scale: float = 1.0,
    outlier_fraction: float = 0.0,
    with_tray: bool = True,
    with_floor: bool = True,
    geometry: TrayGeometry | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Convenience: (points, left truth, right truth) for a tray pose (x, y, yaw)."""
    scene = Scene(
        tray_xy=(x, y),
        tray_yaw=yaw,
        table_z=table_z,
        with_tray=with_tray,
        with_floor=with_floor,
        geometry=geometry or TrayGeometry(),
    )
    rng = None if seed is None else np.random.default_rng(seed)
    pts = make_cloud(scene, rng, noise_scale, outlier_fraction)
    left, right = scene.handle_truth()
    return pts, left, right
