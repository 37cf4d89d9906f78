"""Parameters of the perception pipeline (every number the pipeline uses lives here).

Two profiles:

* ``thesis`` -- the original PCL pipeline's numbers (voxel leaf 0.01; pass-through
  x [-1, 3.5], y [-1, 1], z [0.1, 3.5]; RANSAC 200 iterations, threshold 0.02, plane
  inliers removed; Euclidean clusters, tolerance 0.025, size 200..50000, the largest kept;
  handles = the outermost points, left = max y, right = min y; 3 readings averaged).
* ``default`` -- this project's robust variant (see :mod:`waiter_cli.perception.pipeline`
  for the method): 3 mm voxels, a crop around the table in front of the robot, a
  near-horizontal-plane RANSAC (MSAC, 3 mm) with everything on or below the plane removed,
  clusters with a 1.5 cm tolerance, and a geometric fit of each handle in the tray's principal-axis
  frame.

``perception_params(profile, overrides)`` deep-merges a dict of overrides onto a profile
and validates the result.
"""

from __future__ import annotations

import copy
from typing import Any, Literal

from pydantic import Field, field_validator, model_validator

from waiter_cli.config.base import Strict
from waiter_cli.config.loader import deep_merge


class VoxelParams(Strict):
    """Voxel-grid down-sampling (centroid of the points in each occupied voxel, grid aligned
    to the frame origin as in PCL's VoxelGrid). ``leaf`` null or 0 = no down-sampling."""

    leaf: float | None = Field(0.01, description="voxel edge (m); null/0 = off")

    @field_validator("leaf")
    @classmethod
    def _leaf(cls, v: float | None) -> float | None:
        if v is None:
            return None
        if v < 0:
            raise ValueError(f"voxel leaf must be > 0 (or 0/null for none), got {v}")
        return None if v == 0 else float(v)


class CropParams(Strict):
    """Pass-through box in base_footprint (m); a point is kept if min <= coord <= max."""

    x: tuple[float, float] = (-1.0, 3.5)
    y: tuple[float, float] = (-1.0, 1.0)
    z: tuple[float, float] = (0.1, 3.5)

    @model_validator(mode="after")
    def _non_empty(self) -> "CropParams":
        for axis in ("x", "y", "z"):
            lo, hi = getattr(self, axis)
            if not lo < hi:
                raise ValueError(
                    f"crop box is empty along {axis}: min {lo} must be < max {hi}"
                )
        return self


class PlaneParams(Strict):
    """RANSAC plane (the table top), followed by a least-squares refit on its inliers."""

    iterations: int = Field(200, ge=1)
    threshold: float = Field(0.02, gt=0, description="inlier distance (m)")
    score: Literal["count", "msac"] = Field(
        "count", description="'count' = inlier count (PCL RANSAC); 'msac' = truncated squared distance"
    )
    score_points: int | None = Field(
        None, ge=3, description="score candidates on a random subset of this many points (null = all)"
    )
    max_tilt_deg: float | None = Field(
        None, gt=0, le=90, description="only planes whose normal is within this angle of +z"
    )
    min_inliers: int = Field(3, ge=3, description="fewer inliers = no plane (nothing removed)")
    remove: Literal["inliers", "below"] = Field(
        "inliers",
        description="'inliers': drop the points within remove_margin of the plane (PCL); "
        "'below': drop every point less than remove_margin above the plane (or under it)",
    )
    remove_margin: float | None = Field(None, gt=0, description="null = threshold (m)")

    @property
    def margin(self) -> float:
        return self.threshold if self.remove_margin is None else self.remove_margin


class ClusterParams(Strict):
    """Euclidean clustering (connected components at distance <= tolerance)."""

    tolerance: float = Field(0.025, gt=0)
    min_size: int = Field(200, ge=1)
    max_size: int = Field(50000, ge=1)
    select: Literal["largest", "nearest_to_plane_centre"] = "largest"
    backend: Literal["scipy", "open3d"] = Field(
        "scipy", description="scipy: KD-tree pairs + connected components; open3d: DBSCAN, min_points 1"
    )
    attach_distance: float = Field(
        0.0, ge=0, description="merge into the tray clusters (>= attach_min_size points) this close to it (m); 0 = off"
    )
    attach_min_size: int = Field(20, ge=1)
    min_extent: float = Field(
        0.0, ge=0, description="reject clusters shorter than this along their principal axis (m)"
    )
    max_extent: float | None = Field(None, gt=0, description="... or longer than this (m)")

    @model_validator(mode="after")
    def _sizes(self) -> "ClusterParams":
        if self.max_size < self.min_size:
            raise ValueError(f"cluster max_size {self.max_size} < min_size {self.min_size}")
        if self.max_extent is not None and self.max_extent <= self.min_extent:
            raise ValueError("cluster max_extent must be > min_extent")
        return self


class HandleParams(Strict):
    """How the two handle reference points are computed from the tray cluster.

    ``outermost`` (thesis): left = the cluster point of largest y, right = smallest y.
    ``robust_fit``: in the tray frame (u = principal in-plane axis, w = plane normal,
    v = w x u) the handle points are those within ``band`` of each end along u (optionally
    only the top ``top_band`` of them), within ``lateral_window`` of their median v; a
    region wider than ``max_width`` is refused (the handle is not seen). The outer end
    along u is the k-th outermost point plus (k - 0.5) / density (density of points along
    u within ``end_window`` below it). The cross-section centre is fitted to the points
    farther than ``end_exclude`` from the end (so a lip at the end does not bias it):
    ``box`` fits a rectangle of the known cross-section ``size_v`` x ``size_w`` (each point
    belongs to its nearest side); ``mean`` is the plain trimmed mean (biased towards the
    faces the camera sees). See :mod:`waiter_cli.perception.pipeline`.
    """

    method: Literal["outermost", "robust_fit"] = "outermost"
    band: float = Field(0.085, gt=0, description="handle region length from the outer end (m)")
    lateral_window: float = Field(0.03, gt=0, description="max |v - median v| of handle points (m)")
    top_band: float | None = Field(
        None, gt=0, description="keep only the handle-region points within this of its k-th highest w (m); null = all"
    )
    end_k: int = Field(8, ge=1, description="k of the k-th outermost point")
    end_window: float = Field(0.006, gt=0, description="window for the density along u (m)")
    max_end_correction: float = Field(0.004, ge=0, description="cap of (k - 0.5) / density (m)")
    end_exclude: float = Field(0.015, ge=0, description="points this close to the end are not used for the cross-section (m)")
    cross_section: Literal["box", "mean"] = "box"
    size_v: float = Field(0.01, gt=0, description="handle cross-section, horizontal (m)")
    size_w: float = Field(0.01, gt=0, description="handle cross-section, vertical (m)")
    box_iterations: int = Field(10, ge=1)
    min_side_fraction: float = Field(
        0.1, ge=0, le=1,
        description="a coordinate is fitted from its two sides' points only if they are at least this "
        "fraction of the points; else from the edges of the other sides' points",
    )
    trim: float = Field(0.1, ge=0, lt=0.5, description="fraction trimmed at each tail of robust means")
    min_points: int = Field(10, ge=1, description="fewer handle points = 'no handle points'")
    max_width: float | None = Field(
        0.03, gt=0, description="handle region wider than this (10-90 % quantiles of v) = 'handle region too wide' (null = no check)"
    )
    refine_axis: bool = Field(
        True, description="re-estimate the long axis from the two handles' tabs before the final fit"
    )
    axis: Literal["pca", "rectangle"] = Field(
        "pca", description="first estimate of the tray's long axis: the principal axis of its points, or the long "
        "side of the minimum-area rectangle around them (independent of how densely each part is seen)")


class ReadingsParams(Strict):
    """How many readings are averaged per estimate (``k``: the pipeline runs k times and
    :func:`waiter_cli.perception.pipeline.average_readings` averages the handle points, as
    the thesis did in integration), and how many depth frames of the still camera make one
    reading's cloud (``frames``: fused per pixel by :func:`waiter_cli.perception.fusion.fuse_depth`,
    the median of the frames that returned a depth there; a pixel needs ``min_valid`` of them)."""

    k: int = Field(1, ge=1)
    frames: int = Field(1, ge=1, description="depth frames fused into each reading's cloud")
    min_valid: int = Field(1, ge=1, description="frames that must return a depth at a pixel")

    @model_validator(mode="after")
    def _valid_frames(self) -> "ReadingsParams":
        if self.min_valid > self.frames:
            raise ValueError(f"readings min_valid {self.min_valid} > frames {self.frames}")
        return self


class PerceptionParams(Strict):
    crop_before_voxel: bool = Field(
        False, description="crop first (fast: the voxel grid then sees ~10x fewer points); "
        "the thesis's PCL order is voxel then crop")
    voxel: VoxelParams = VoxelParams()
    crop: CropParams = CropParams()
    plane: PlaneParams = PlaneParams()
    cluster: ClusterParams = ClusterParams()
    handles: HandleParams = HandleParams()
    readings: ReadingsParams = ReadingsParams()


PROFILES: dict[str, dict[str, Any]] = {
    "thesis": {
        "voxel": {"leaf": 0.01},
        "crop": {"x": [-1.0, 3.5], "y": [-1.0, 1.0], "z": [0.1, 3.5]},
        "plane": {
            "iterations": 200,
            "threshold": 0.02,
            "score": "count",
            "score_points": None,
            "max_tilt_deg": None,
            "min_inliers": 3,
            "remove": "inliers",
            "remove_margin": None,
        },
        "cluster": {
            "tolerance": 0.025,
            "min_size": 200,
            "max_size": 50000,
            "select": "largest",
            "backend": "scipy",
            "attach_distance": 0.0,
            "min_extent": 0.0,
            "max_extent": None,
        },
        "handles": {"method": "outermost"},
        "readings": {"k": 1},  # Table 5 scored single readings; integration averages 3
    },
    "default": {
        "crop_before_voxel": True,
        "voxel": {"leaf": 0.003},
        "crop": {"x": [0.3, 1.4], "y": [-0.8, 0.8], "z": [0.35, 1.0]},
        "plane": {
            "iterations": 300,
            "threshold": 0.003,
            "score": "msac",
            "score_points": 20000,
            "max_tilt_deg": 15.0,
            "min_inliers": 200,
            "remove": "below",
            "remove_margin": 0.008,
        },
        "cluster": {
            "tolerance": 0.015,
            "min_size": 200,
            "max_size": 500000,
            "select": "largest",
            "backend": "scipy",
            "attach_distance": 0.05,
            "attach_min_size": 20,
            "min_extent": 0.2,
            "max_extent": 1.0,
        },
        "handles": {
            "method": "robust_fit",
            "band": 0.085,
            "lateral_window": 0.03,
            "top_band": None,
            "end_k": 8,
            "end_window": 0.006,
            "max_end_correction": 0.004,
            "end_exclude": 0.015,
            "cross_section": "box",
            "size_v": 0.01,
            "size_w": 0.01,
            "box_iterations": 10,
            "min_side_fraction": 0.1,
            "trim": 0.1,
            "min_points": 10,
            "max_width": 0.03,
            "refine_axis": True,
            "axis": "rectangle",
        },
        # three frames of the still camera fused per pixel (median of those with a depth):
        # the Xtion's edge dropouts and noise differ from frame to frame, the scene does not
        "readings": {"k": 1, "frames": 3, "min_valid": 1},
    },
}


# Overrides for "tray2" (a bridge bar 0.10 x 0.01 x 0.005 over each short wall instead of
# tabs): the handle is the top 5 mm of each end; its cross-section in (v, w) is the bar's
# length x height. Use as perception_params("default", TRAY2_OVERRIDES).
TRAY2_OVERRIDES: dict[str, Any] = {
    "handles": {
        "band": 0.025,
        "top_band": 0.005,
        "lateral_window": 0.07,
        "max_width": 0.12,
        "size_v": 0.10,
        "size_w": 0.005,
        "end_exclude": 0.0,
    }
}


def perception_params(profile: str = "default", overrides: dict | None = None) -> PerceptionParams:
    """The named profile with ``overrides`` deep-merged onto it, validated."""
    return PerceptionParams.model_validate(profile_dict(profile, overrides))


def profile_dict(profile: str, overrides: dict | None = None) -> dict[str, Any]:
    """The named profile's parameters with ``overrides`` deep-merged, not yet validated."""
    if profile not in PROFILES:
        raise ValueError(
            f"unknown perception profile {profile!r}; valid profiles: {', '.join(sorted(PROFILES))}"
        )
    return deep_merge(copy.deepcopy(PROFILES[profile]), overrides or {})


# Handle-shape parameters per tray handle style (a known object model, not its pose); the
# default profile applies them, the thesis profile keeps its one fixed pipeline.
STYLE_OVERRIDES: dict[str, dict[str, Any]] = {"bridge": TRAY2_OVERRIDES}


def pipeline_dict(profile: str, handle_style: str | None, overrides: dict | None = None) -> dict[str, Any]:
    """Profile -> the tray's handle-style overrides (default profile only) -> ``overrides``;
    not yet validated (a campaign validates it so errors name its ``params`` fields)."""
    merged = profile_dict(profile)
    if profile == "default" and handle_style is not None:
        merged = deep_merge(merged, STYLE_OVERRIDES.get(handle_style, {}))
    return deep_merge(merged, overrides or {})
