"""The depth camera (Xtion class): TinyRenderer images turned into metric depth and a cloud.

Conventions. The camera frame is the ROS optical frame: z along the view, x right, y down.
Pixel (row r, col c) has its centre at image coordinates (u, v) = (c + 0.5, r + 0.5), the
principal point is the image centre (W/2, H/2) and f = W / 2 / tan(hfov / 2); so the ray of
pixel (r, c) is ((c + 0.5 - W/2) / f, (r + 0.5 - H/2) / f, 1). PyBullet's (OpenGL) camera
looks along -z with y up, and its matrices are column-major; both are converted here.

Noise (``DepthNoise``): axial Gaussian along the pixel's ray, sigma(z) = scale (sigma0 + k (z - z0)^2)
(scale sigma0 below z0), then optional disparity quantisation: 1/z rounded to a step of
``quantisation`` (so the depth step is about quantisation * z^2 m).

The ``xtion`` model (``XtionNoise``, the default): see :mod:`waiter_cli.sim.xtion`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import pybullet as p

from waiter_cli.config.scenario import CameraSetup, DepthNoise
from waiter_cli.sim.xtion import xtion_geometry, xtion_sample

# optical frame (z forward, y down) -> OpenGL camera frame (-z forward, y up)
_OPTICAL_TO_GL = np.diag([1.0, -1.0, -1.0, 1.0])


@dataclass
class DepthFrame:
    """One capture. ``depth`` is HxW metres (nan where nothing was seen); ``points`` (N, 3) are
    the valid pixels in the optical frame and ``pixels`` (N, 2) their (row, col)."""

    depth: np.ndarray
    points: np.ndarray
    pixels: np.ndarray
    render_s: float
    convert_s: float
    rgb: np.ndarray | None = None
    segmentation: np.ndarray | None = field(default=None, repr=False)  # body id per pixel, -1 = none

    @property
    def n_points(self) -> int:
        return int(self.points.shape[0])


def intrinsics(width: int, height: int, hfov: float) -> np.ndarray:
    """3x3 K in the continuous convention (pixel c spans [c, c+1), its centre at c + 0.5)."""
    f = width / 2.0 / np.tan(hfov / 2.0)
    return np.array([[f, 0.0, width / 2.0], [0.0, f, height / 2.0], [0.0, 0.0, 1.0]])


def projection_matrix(width: int, height: int, hfov: float, near: float, far: float) -> np.ndarray:
    """4x4 OpenGL projection (row-major numpy) matching ``intrinsics``."""
    f = width / 2.0 / np.tan(hfov / 2.0)
    # TinyRenderer samples each pixel at its lower-left corner in window coordinates (measured:
    # without the shift a tilted plane comes out ~1 mm off); the 1/W, 1/H terms move the sample
    # points by half a pixel onto the pixel centres that ``intrinsics`` assumes.
    return np.array([
        [2.0 * f / width, 0.0, 1.0 / width, 0.0],
        [0.0, 2.0 * f / height, 1.0 / height, 0.0],
        [0.0, 0.0, -(far + near) / (far - near), -2.0 * far * near / (far - near)],
        [0.0, 0.0, -1.0, 0.0],
    ])


def view_matrix(T_world_optical: np.ndarray) -> np.ndarray:
    """4x4 OpenGL view matrix (world -> GL camera, row-major numpy) of an optical-frame pose."""
    T_world_gl = np.asarray(T_world_optical, dtype=float) @ _OPTICAL_TO_GL
    return np.linalg.inv(T_world_gl)


def _column_major(m: np.ndarray) -> list[float]:
    return [float(v) for v in np.asarray(m).T.reshape(-1)]


def sigma_of_z(z: np.ndarray, noise: DepthNoise) -> np.ndarray:
    dz = np.maximum(np.asarray(z) - noise.z0, 0.0)
    return noise.scale * (noise.sigma0 + noise.k * dz * dz)


def apply_depth_noise(z: np.ndarray, noise: DepthNoise, rng: np.random.Generator) -> np.ndarray:
    """Noisy copy of the metric depths ``z`` (1-D, all valid) under ``noise``."""
    if noise.model == "none":
        return z.copy()
    out = z + rng.standard_normal(z.shape) * sigma_of_z(z, noise)
    if noise.quantisation > 0:
        inv = 1.0 / np.maximum(out, 1e-6)
        out = 1.0 / np.maximum(np.round(inv / noise.quantisation), 1.0) / noise.quantisation
    return out


class DepthCamera:
    """Renders from a 4x4 world pose of the optical frame; TinyRenderer (no GPU needed)."""

    def __init__(self, client: int, setup: CameraSetup, with_rgb: bool = False):
        self.client = client
        self.setup = setup
        self.with_rgb = with_rgb
        self.width, self.height = setup.width, setup.height
        self.K = intrinsics(setup.width, setup.height, setup.hfov)
        self.f = float(self.K[0, 0])
        self._proj = _column_major(projection_matrix(setup.width, setup.height, setup.hfov,
                                                     setup.near, setup.far))
        cols = (np.arange(self.width) + 0.5 - self.width / 2.0) / self.f
        rows = (np.arange(self.height) + 0.5 - self.height / 2.0) / self.f
        self._ray_x_flat = np.tile(cols, self.height)
        self._ray_y_flat = np.repeat(rows, self.width)
        rr, cc = np.divmod(np.arange(self.width * self.height), self.width)
        self._pixel_of = np.stack([rr, cc], axis=1).astype(np.int32)  # flat index -> (row, col)
        # depth-buffer value of the far clip (slightly inside it): farther pixels are "nothing"
        near, far = setup.near, setup.far
        z_lim = far * (1.0 - 1e-6)
        self._d_far = (far - far * near / z_lim) / (far - near)

    def render(self, T_world_optical: np.ndarray, rgb: bool | None = None):
        """Raw (rgb HxWx3 uint8 or None, depth buffer HxW in [0, 1], segmentation HxW)."""
        want_rgb = self.with_rgb if rgb is None else rgb
        _, _, rgba, zbuf, seg = p.getCameraImage(
            self.width, self.height, viewMatrix=_column_major(view_matrix(T_world_optical)),
            projectionMatrix=self._proj, renderer=p.ER_TINY_RENDERER, shadow=0,
            lightDirection=[0.3, 0.4, 1.0], physicsClientId=self.client)
        zbuf = np.asarray(zbuf, dtype=np.float64).reshape(self.height, self.width)
        seg = np.asarray(seg).reshape(self.height, self.width)
        img = None
        if want_rgb:
            img = np.asarray(rgba, dtype=np.uint8).reshape(self.height, self.width, 4)[:, :, :3].copy()
        return img, zbuf, seg

    def _valid(self, zbuf: np.ndarray, seg: np.ndarray) -> np.ndarray:
        """Flat indices of pixels that saw something inside the clip range."""
        ok = seg.reshape(-1) >= 0
        ok &= zbuf.reshape(-1) < self._d_far
        return np.flatnonzero(ok)

    def _z_of(self, d: np.ndarray) -> np.ndarray:
        near, far = self.setup.near, self.setup.far
        return far * near / (far - (far - near) * d)

    def metric_depth(self, zbuf: np.ndarray, seg: np.ndarray) -> np.ndarray:
        """Metric z (optical-frame depth) from the depth buffer; nan for background/far clip."""
        z = np.full(zbuf.size, np.nan)
        idx = self._valid(zbuf, seg)
        z[idx] = self._z_of(zbuf.reshape(-1)[idx])
        return z.reshape(zbuf.shape)

    def capture(self, T_world_optical: np.ndarray, rng: np.random.Generator | None = None,
                rgb: bool | None = None) -> DepthFrame:
        """Render, convert to metric depth, add the scenario's noise (``rng`` needed unless
        the model is ``none``) and return the cloud in the optical frame."""
        return self.capture_frames(T_world_optical, rng, 1, rgb)[0]

    def capture_frames(self, T_world_optical: np.ndarray, rng: np.random.Generator | None, k: int,
                       rgb: bool | None = None, points: bool = True) -> list[DepthFrame]:
        """k frames of a scene that does not move between them: rendered once, each with its
        own noise (as k successive frames of a still camera); ``render_s`` is on the first.
        ``points=False``: depth images only (``points``/``pixels`` empty; see ``cloud``)."""
        noise = self.setup.noise
        if noise.model != "none" and rng is None:
            raise ValueError("DepthCamera.capture: an rng is needed for a noisy camera")
        t0 = time.perf_counter()
        img, zbuf, seg = self.render(T_world_optical, rgb)
        render_s = time.perf_counter() - t0
        idx0 = self._valid(zbuf, seg)
        z0 = self._z_of(zbuf.reshape(-1)[idx0])
        frames, geometry = [], None
        for i in range(k):
            t1 = time.perf_counter()
            idx, zs = idx0, z0
            if noise.model == "xtion":
                if geometry is None:
                    exact = np.full(zbuf.size, np.nan)
                    exact[idx0] = z0
                    geometry = xtion_geometry(exact.reshape(zbuf.shape), self._ray_x_flat.reshape(zbuf.shape),
                                              self._ray_y_flat.reshape(zbuf.shape), self.f, noise)
                noisy = xtion_sample(geometry, noise, rng).reshape(-1)
                idx = np.flatnonzero(np.isfinite(noisy))
                zs = noisy[idx]
            elif noise.model != "none":
                zs = apply_depth_noise(z0, noise, rng)
            keep = (zs > self.setup.near) & (zs < self.setup.far)
            if not keep.all():
                idx, zs = idx[keep], zs[keep]
            depth = np.full(zbuf.size, np.nan)
            depth[idx] = zs
            if not points:
                idx, zs = idx[:0], zs[:0]
            frames.append(DepthFrame(depth.reshape(zbuf.shape), self._points(idx, zs), self._pixel_of[idx],
                                     render_s if i == 0 else 0.0, time.perf_counter() - t1, img, seg))
        return frames

    def _points(self, idx: np.ndarray, zs: np.ndarray) -> np.ndarray:
        pts = np.empty((zs.shape[0], 3))
        np.multiply(self._ray_x_flat[idx], zs, out=pts[:, 0])
        np.multiply(self._ray_y_flat[idx], zs, out=pts[:, 1])
        pts[:, 2] = zs
        return pts

    def cloud(self, depth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(points (N, 3) in the optical frame, pixels (N, 2)) of a depth image of this
        camera (HxW, nan = no depth), e.g. several frames fused."""
        flat = np.asarray(depth, dtype=np.float64).reshape(-1)
        idx = np.flatnonzero(np.isfinite(flat))
        return self._points(idx, flat[idx]), self._pixel_of[idx]


def to_frame(points: np.ndarray, T: np.ndarray) -> np.ndarray:
    """Apply the 4x4 transform ``T`` to (N, 3) points (e.g. T_base_optical: optical -> base)."""
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    T = np.asarray(T, dtype=float)
    out = np.empty_like(pts)
    for i in range(3):  # element-wise, not BLAS: no thread pool, fixed rounding
        out[:, i] = pts[:, 0] * T[i, 0] + pts[:, 1] * T[i, 1] + pts[:, 2] * T[i, 2] + T[i, 3]
    return out


def pose_matrix(position, quaternion) -> np.ndarray:
    """4x4 from a PyBullet (position, quaternion xyzw)."""
    T = np.eye(4)
    T[:3, :3] = np.asarray(p.getMatrixFromQuaternion(quaternion)).reshape(3, 3)
    T[:3, 3] = position
    return T


def look_at(eye, target, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """Optical-frame pose at ``eye`` looking at ``target`` (image x right, y down)."""
    eye, target, up = (np.asarray(v, dtype=float) for v in (eye, target, up))
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, up)
    if np.linalg.norm(x) < 1e-9:
        x = np.cross(z, [1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, y, z, eye
    return T


def camera_pose_world(sim_world) -> np.ndarray:
    """Ground-truth 4x4 world pose of the robot's camera (``xtion_optical_frame`` and, on a
    robot with calibration errors, its true mount: ``SimWorld.camera_pose``)."""
    return sim_world.camera_pose()
