"""Tray-handle perception core: a point cloud in base_footprint -> two handle points.

Stages (all parameters in :class:`~waiter_cli.perception.params.PerceptionParams`):

1. **Voxel grid** -- non-finite points dropped, then the centroid of each occupied voxel
   (numpy; grid aligned to the origin as PCL's VoxelGrid). ``leaf`` null = skipped.
2. **Pass-through crop box** in base_footprint.
3. **RANSAC plane** (the table top) -- ``iterations`` random triples drawn from the caller's
   ``numpy.random.Generator``, optionally only near-horizontal candidates
   (``max_tilt_deg``), scored by inlier count (PCL) or MSAC cost (truncated squared
   distance), optionally on a random subset of ``score_points`` points; least-squares
   refit on the inliers, inliers recomputed. Removal: ``inliers`` (PCL: the band |d| <= margin) or ``below``
   (everything with signed distance <= margin: the table top, its edges and anything
   under it). The default scores candidates by MSAC with a tight 3 mm threshold: with a
   6 mm or wider band, a plane tilted ~2 deg that cuts through both the tray base and the
   table 1 cm below it wins and its refit normal is tilted. With 3 mm the winner is the
   largest single layer -- usually the tray base (it has more visible pixels than the
   table around it) -- whose normal is the table's; 'below' then removes base and table
   alike and the tray cluster is its walls and handles.
4. **Euclidean clusters** -- connected components at ``tolerance`` (scipy KD-tree pairs +
   connected components, or Open3D DBSCAN with min_points 1; both are PCL's
   EuclideanClusterExtraction), labels canonicalised (size desc, then
   first point index); clusters outside [min_size, max_size] (and optionally outside an
   in-plane principal extent range) are dropped; the tray is the largest remaining (or
   the one nearest the plane inliers' centroid); clusters of >= ``attach_min_size``
   points within ``attach_distance`` of it are merged into it (handles whose joint to the
   walls is hidden, e.g. a tab set lower than the wall tops).
5. **Handles** --
   * ``outermost`` (thesis): left = the tray point with the largest y, right = smallest y.
   * ``robust_fit`` (default): a tray frame is built from the plane normal w, the
     principal in-plane axis u of the cluster (oriented to +y) and v = w x u. At each end
     of u the handle points are those within ``band`` of the k-th outermost point and
     within ``lateral_window`` of their median v (for tray2, ``top_band`` keeps only the
     top of the end: the bridge bar). If their width in v (10-90 % quantiles) exceeds
     ``max_width`` the handle is taken as unseen ("handle region too wide": e.g. only the
     short wall is there) rather than guessed.
     The *outer end* along u is the k-th outermost handle point plus (k - 0.5)/rho, rho
     being the density of handle points along u just inside it: for points spread
     uniformly up to an edge and blurred by symmetric noise the k-th largest lies on
     average (k - 0.5)/rho inside the edge, so this removes both the sampling gap and the
     noise spread that a plain max suffers, and is not thrown by a few outliers.
     The *cross-section centre* (v, w) comes from the handle points farther than
     ``end_exclude`` from the end (an end lip would bias it): a rectangle of the known
     cross-section (``size_v`` x ``size_w``) is fitted to them -- each point is assigned
     to the nearest side (of the two facing the camera when its position, ``viewpoint``,
     is given: with only two faces seen the fit could otherwise lock onto the opposite
     pair, a full size off), and each pair of opposite sides gives its coordinate of the
     centre as the trimmed mean of (coordinate -/+ half size); a coordinate whose sides
     hold too few points (``min_side_fraction``; e.g. the ends of tray2's bar) is the
     midpoint of the edges of the other sides' points, estimated like the outer end.
     So it does not matter which faces the camera sees; a plain mean of the visible top
     and front faces would be biased ~3-4 mm towards them.
     With ``refine_axis`` the long axis is then re-estimated as the line through both
     tabs' fitted centre lines (the PCA axis of a partly occluded, rotated tray is
     slightly off; this halved the mean error on the synthetic clouds) and the fit
     repeated. The reference point is
     centre + end*u + v_c*v + w_c*w for each side.

Ground truth the method aims at: the outermost point of each handle along the tray's long
axis, at the centre of the handle's cross-section in the other two axes.

Measured on synthetic Xtion clouds (tests/synthetic_tray.py: 640x480 ray cast of tray1
on the tray table, axial noise 0.0012 + 0.0019 (z - 0.4)^2, poses within 3 cm / 5 deg),
20 seeds: default mean 0.3-0.4 mm, max < 1 mm per handle; thesis mean ~14 mm, max ~25 mm
(the outermost 1 cm voxel is anywhere on the end lip). Those clouds are idealised (no
mixed pixels, exactly the assumed geometry): expect more on rendered clouds.

Determinism: every random draw comes from the ``rng`` argument, reductions are numpy
element-wise operations, sorts and bincounts (no BLAS, no threads), clusters are connected
components (independent of visiting order; the Open3D backend gives the same labels) and
are renumbered canonically -- the same cloud and seed give bit-identical results in any
process.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .handles import outermost, robust_fit
from .params import PerceptionParams
from .stages import (
    cluster_labels,
    crop_box,
    finite_points,
    ransac_plane,
    remove_plane,
    select_cluster,
    voxel_downsample,
)

NO_CLUSTER = "no tray cluster"
NO_HANDLES = "no handle points"
N_POINT_KEYS = ("raw", "voxel", "crop", "non_plane", "tray", "left", "right")
STAGES = ("voxel", "crop", "plane", "cluster", "handles")


@dataclass
class HandleResult:
    found: bool
    reason: str = ""
    left: np.ndarray | None = None  # (3,) base_footprint
    right: np.ndarray | None = None
    n_points: dict[str, int] = field(default_factory=lambda: {k: 0 for k in N_POINT_KEYS})
    timings_s: dict[str, float] = field(default_factory=lambda: {k: 0.0 for k in STAGES})
    plane: tuple[float, float, float, float] | None = None  # a x + b y + c z + d = 0, c >= 0
    tray_points: np.ndarray | None = None
    handle_points: dict[str, np.ndarray] = field(default_factory=dict)
    axis: np.ndarray | None = None  # tray long axis used by robust_fit (unit, towards +y)
    n_readings: int = 1  # > 1 for an average_readings result


def locate_handles(points: np.ndarray, params: PerceptionParams, rng: np.random.Generator,
                   viewpoint: np.ndarray | None = None) -> HandleResult:
    """Run the pipeline on one cloud (N, 3) in base_footprint (NaN/inf rows are dropped);
    ``viewpoint`` is the camera's position in that frame (the box fit then knows which faces
    of a handle it can see), None = unknown.
    Never raises on bad data: an empty cloud or no admissible cluster give
    ``found=False, reason='no tray cluster'``; unseen handles give 'no handle points' or
    'handle region too wide'. Only a wrongly shaped array raises ValueError."""
    res = HandleResult(found=False)
    raw = np.asarray(points if points is not None else np.zeros((0, 3)), dtype=np.float64)
    if raw.size == 0:
        raw = np.zeros((0, 3))
    elif raw.ndim != 2 or raw.shape[1] != 3:
        raise ValueError(f"points must be an (N, 3) array, got shape {raw.shape}")
    res.n_points["raw"] = len(raw)
    clock = time.perf_counter

    t0 = clock()
    pts = finite_points(raw)
    t_voxel = t_crop = 0.0
    for stage in (("crop", "voxel") if params.crop_before_voxel else ("voxel", "crop")):
        ts = clock()
        if stage == "voxel":
            pts = voxel_downsample(pts, params.voxel.leaf)
            t_voxel = clock() - ts
        else:
            pts = crop_box(pts, params.crop)
            t_crop = clock() - ts
        res.n_points[stage] = len(pts)
    t2 = clock()
    plane = ransac_plane(pts, params.plane, rng)
    pts = remove_plane(pts, plane, params.plane)
    res.plane = plane.coeffs if plane is not None else None
    res.n_points["non_plane"] = len(pts)
    t3 = clock()
    labels = cluster_labels(pts, params.cluster.tolerance, params.cluster.backend)
    tray = select_cluster(pts, labels, params.cluster, plane)
    t4 = clock()
    res.timings_s.update(voxel=t_voxel + (t2 - t0 - t_voxel - t_crop), crop=t_crop, plane=t3 - t2,
                         cluster=t4 - t3)
    if tray is None:
        res.reason = NO_CLUSTER
        return res
    res.tray_points = tray
    res.n_points["tray"] = len(tray)

    if params.handles.method == "outermost":
        fit = outermost(tray)
    else:
        normal = plane.normal if plane is not None else np.array([0.0, 0.0, 1.0])
        fit = robust_fit(tray, normal, params.handles, viewpoint)
    res.timings_s["handles"] = clock() - t4
    res.handle_points = {"left": fit.left_points, "right": fit.right_points}
    res.n_points["left"] = len(fit.left_points)
    res.n_points["right"] = len(fit.right_points)
    res.axis = fit.axis
    if fit.left is None or fit.right is None:
        res.reason = fit.reason or NO_HANDLES
        return res
    res.left, res.right = fit.left, fit.right
    res.found = True
    return res


def average_readings(results: list[HandleResult]) -> HandleResult:
    """Average k readings (the thesis ran the pipeline 3 times and averaged).

    Positions are the mean over the readings that found both handles; ``found`` is True if
    at least one did. ``n_points`` are the rounded means over those readings, ``timings_s``
    the sums over all readings, ``plane`` the mean coefficients (re-normalised), the point
    arrays those of the last successful reading. No successful reading: found=False with
    the first reading's reason (or 'no tray cluster' for an empty list).
    """
    if not results:
        return HandleResult(found=False, reason=NO_CLUSTER, n_readings=0)
    ok = [r for r in results if r.found]
    timings = {k: float(sum(r.timings_s.get(k, 0.0) for r in results)) for k in STAGES}
    if not ok:
        first = results[0]
        return HandleResult(
            found=False,
            reason=first.reason or NO_CLUSTER,
            n_points=dict(first.n_points),
            timings_s=timings,
            plane=first.plane,
            tray_points=first.tray_points,
            handle_points=dict(first.handle_points),
            n_readings=len(results),
        )
    left = np.mean(np.stack([r.left for r in ok]), axis=0)
    right = np.mean(np.stack([r.right for r in ok]), axis=0)
    n_points = {k: int(round(float(np.mean([r.n_points.get(k, 0) for r in ok])))) for k in N_POINT_KEYS}
    planes = [r.plane for r in ok if r.plane is not None]
    plane = None
    if planes:
        m = np.mean(np.array(planes), axis=0)
        m = m / np.linalg.norm(m[:3])
        plane = (float(m[0]), float(m[1]), float(m[2]), float(m[3]))
    last = ok[-1]
    return HandleResult(
        found=True,
        reason="",
        left=left,
        right=right,
        n_points=n_points,
        timings_s=timings,
        plane=plane,
        tray_points=last.tray_points,
        handle_points=dict(last.handle_points),
        axis=last.axis,
        n_readings=len(results),
    )
