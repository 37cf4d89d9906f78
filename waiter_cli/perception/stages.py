"""The generic point-cloud stages: voxel grid, pass-through box, RANSAC plane, clusters.

All are deterministic functions of their inputs (and of the numpy ``Generator`` handed to
the RANSAC): no Open3D randomness, no thread-count dependent reductions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .params import ClusterParams, CropParams, PlaneParams


def finite_points(points: np.ndarray) -> np.ndarray:
    """(N, 3) float64 rows without NaN/inf (depth images have holes); not a copy if all
    rows are finite (the pipeline never writes into it)."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    ok = np.isfinite(p).all(axis=1)
    return p if ok.all() else p[ok]


def voxel_downsample(points: np.ndarray, leaf: float | None) -> np.ndarray:
    """Centroid of the points in each occupied cubic voxel of edge ``leaf``.

    The grid is aligned to the frame origin (voxel index = floor(p / leaf)), as PCL's
    VoxelGrid; the output is ordered by voxel index. numpy only: voxels are numbered via a
    sort of their linear index and the sums are ``bincount``s, which add in input order,
    so the result is bit-identical across runs and processes.
    """
    if leaf is None or len(points) == 0:
        return points
    keys = np.floor(points / leaf).astype(np.int64)
    keys -= keys.min(axis=0)
    dims = keys.max(axis=0) + 1
    if float(dims[0]) * float(dims[1]) * float(dims[2]) < 2.0**62:
        lin = (keys[:, 0] * dims[1] + keys[:, 1]) * dims[2] + keys[:, 2]
        order = np.argsort(lin)
        srt = lin[order]
        new = np.empty(len(srt), dtype=bool)
        new[0] = True
        np.not_equal(srt[1:], srt[:-1], out=new[1:])
        ids = np.empty(len(srt), dtype=np.int64)
        ids[order] = np.cumsum(new) - 1
    else:  # absurdly large extent: row-wise unique
        _, ids = np.unique(keys, axis=0, return_inverse=True)
        ids = ids.ravel()
    counts = np.bincount(ids)
    sums = np.stack([np.bincount(ids, weights=points[:, i], minlength=len(counts)) for i in range(3)], axis=1)
    return sums / counts[:, None]


def crop_box(points: np.ndarray, crop: CropParams) -> np.ndarray:
    m = np.ones(len(points), dtype=bool)
    for i, axis in enumerate("xyz"):
        lo, hi = getattr(crop, axis)
        m &= (points[:, i] >= lo) & (points[:, i] <= hi)
    return points[m]


@dataclass(frozen=True)
class Plane:
    coeffs: tuple[float, float, float, float]  # a, b, c, d with (a, b, c) unit, c >= 0
    centre: np.ndarray  # centroid of the inliers
    n_inliers: int

    @property
    def normal(self) -> np.ndarray:
        return np.array(self.coeffs[:3])

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        a, b, c, d = self.coeffs
        return points[:, 0] * a + points[:, 1] * b + points[:, 2] * c + d


def _covariance(points: np.ndarray, centre: np.ndarray) -> np.ndarray:
    d = points - centre
    # elementwise products and numpy's pairwise sums: no BLAS, fixed summation order
    return (d[:, :, None] * d[:, None, :]).sum(axis=0)


def _refit(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares plane through ``points``: (unit normal with z >= 0, centroid)."""
    centre = points.mean(axis=0)
    _, vecs = np.linalg.eigh(_covariance(points, centre))
    n = vecs[:, 0]
    if n[2] < 0 or (n[2] == 0 and (n[0] < 0 or (n[0] == 0 and n[1] < 0))):
        n = -n
    return n, centre


def ransac_plane(
    points: np.ndarray, params: PlaneParams, rng: np.random.Generator, chunk: int = 25
) -> Plane | None:
    """RANSAC over ``params.iterations`` random point triples (all drawn at once from
    ``rng``), scored by inlier count or MSAC cost (first best wins ties), optionally on a
    random subset of ``score_points`` points; then a least-squares refit on the inliers and
    the inliers recomputed from the refitted plane. None when fewer than
    ``params.min_inliers`` inliers or no valid (non-degenerate, tilt-admissible) sample."""
    n = len(points)
    if n < 3:
        return None
    idx = rng.integers(0, n, size=(params.iterations, 3))
    a, b, c = points[idx[:, 0]], points[idx[:, 1]], points[idx[:, 2]]
    normals = np.cross(b - a, c - a)
    norm = np.sqrt((normals**2).sum(axis=1))
    valid = norm > 1e-12
    normals = np.where(valid[:, None], normals / np.where(valid, norm, 1.0)[:, None], 0.0)
    if params.max_tilt_deg is not None:
        valid &= np.abs(normals[:, 2]) >= np.cos(np.radians(params.max_tilt_deg))
    if not valid.any():
        return None
    offsets = -(normals * a).sum(axis=1)
    cand = np.flatnonzero(valid)
    sample = points
    if params.score_points is not None and n > params.score_points:
        sample = points[np.sort(rng.choice(n, size=params.score_points, replace=False))]
    thr = params.threshold
    scores = np.zeros(len(cand))
    x, y, z = sample[:, 0:1], sample[:, 1:2], sample[:, 2:3]
    for s in range(0, len(cand), chunk):
        j = cand[s : s + chunk]
        nn = normals[j]
        dist = np.abs(x * nn[:, 0] + y * nn[:, 1] + z * nn[:, 2] + offsets[j])
        if params.score == "msac":
            scores[s : s + chunk] = -np.minimum(dist * dist, thr * thr).sum(axis=0)
        else:
            scores[s : s + chunk] = (dist <= thr).sum(axis=0)
    best = cand[int(np.argmax(scores))]
    nb = normals[best]
    dist = np.abs(points[:, 0] * nb[0] + points[:, 1] * nb[1] + points[:, 2] * nb[2] + offsets[best])
    inl = dist <= thr
    if inl.sum() < max(params.min_inliers, 3):
        return None
    nrm, centre = _refit(points[inl])
    d = -float((nrm * centre).sum())
    plane = Plane((float(nrm[0]), float(nrm[1]), float(nrm[2]), d), centre, 0)
    inl2 = np.abs(plane.signed_distance(points)) <= thr
    if inl2.sum() < params.min_inliers:
        return None
    return Plane(plane.coeffs, points[inl2].mean(axis=0), int(inl2.sum()))


def remove_plane(points: np.ndarray, plane: Plane | None, params: PlaneParams) -> np.ndarray:
    if plane is None:
        return points
    sd = plane.signed_distance(points)
    if params.remove == "below":
        return points[sd > params.margin]
    return points[np.abs(sd) > params.margin]


def cluster_labels(points: np.ndarray, tolerance: float, backend: str = "scipy") -> np.ndarray:
    """Euclidean clusters = connected components of the graph 'distance <= tolerance'
    (PCL's EuclideanClusterExtraction; Open3D's DBSCAN with min_points 1 is the same).
    Labels are canonical: 0 = largest cluster, ties broken by the smallest point index.
    Memory grows with the number of neighbour pairs (points x neighbours within tolerance)."""
    n = len(points)
    if n == 0:
        return np.zeros(0, dtype=np.int64)
    if backend == "open3d":
        from waiter_cli.o3d import open3d

        o3d = open3d()
        pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
        raw = np.asarray(pc.cluster_dbscan(eps=float(tolerance), min_points=1, print_progress=False))
        return canonical_labels(raw)
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    pairs = cKDTree(points).query_pairs(float(tolerance), output_type="ndarray")
    graph = coo_matrix(
        (np.ones(len(pairs), dtype=np.int8), (pairs[:, 0], pairs[:, 1])), shape=(n, n)
    )
    _, raw = connected_components(graph, directed=False)
    return canonical_labels(raw)


def canonical_labels(raw: np.ndarray) -> np.ndarray:
    """Renumber labels (negative = noise, kept as -1) by size desc, then first index."""
    raw = np.asarray(raw, dtype=np.int64)
    out = np.full(len(raw), -1, dtype=np.int64)
    ok = raw >= 0
    if not ok.any():
        return out
    uniq, first, inverse, counts = np.unique(raw[ok], return_index=True, return_inverse=True, return_counts=True)
    first_global = np.flatnonzero(ok)[first]
    order = np.lexsort((first_global, -counts))  # primary: size desc; then first index
    rank = np.empty(len(uniq), dtype=np.int64)
    rank[order] = np.arange(len(uniq))
    out[ok] = rank[inverse.ravel()]
    return out


def principal_extent(points: np.ndarray, normal: np.ndarray) -> float:
    """Extent of ``points`` along their principal axis in the plane of ``normal``."""
    centre, e_u = principal_axis(points, normal)
    d = points - centre
    s = d[:, 0] * e_u[0] + d[:, 1] * e_u[1] + d[:, 2] * e_u[2]
    return float(s.max() - s.min())


def plane_basis(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors spanning the plane of ``normal`` (e1 = base x projected)."""
    ref = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = ref - (ref @ normal) * normal
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(normal, e1)


def principal_axis(points: np.ndarray, normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(centroid, unit principal axis in the plane of ``normal``, oriented towards +y)."""
    centre = points.mean(axis=0)
    e1, e2 = plane_basis(normal)
    d = points - centre
    a = d[:, 0] * e1[0] + d[:, 1] * e1[1] + d[:, 2] * e1[2]
    b = d[:, 0] * e2[0] + d[:, 1] * e2[1] + d[:, 2] * e2[2]
    cov = np.array([[np.sum(a * a), np.sum(a * b)], [np.sum(a * b), np.sum(b * b)]])
    _, vecs = np.linalg.eigh(cov)
    v = vecs[:, 1]
    axis = v[0] * e1 + v[1] * e2
    axis /= np.linalg.norm(axis)
    if axis[1] < 0 or (axis[1] == 0 and axis[0] < 0):
        axis = -axis
    return centre, axis


def rectangle_axis(points: np.ndarray, normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(centroid, unit long axis of the minimum-area rectangle around the points projected
    on the plane of ``normal``, oriented towards +y). Unlike the principal axis it does not
    depend on how densely each part is sampled (near faces, occluded corners) -- only on
    the outline; rotating calipers over the convex hull's edge directions."""
    from scipy.spatial import ConvexHull

    centre = points.mean(axis=0)
    e1, e2 = plane_basis(normal)
    d = points - centre
    xy = np.stack([d @ e1, d @ e2], axis=1)
    try:
        hull = xy[ConvexHull(xy).vertices]
    except Exception:  # degenerate (collinear or too few points): fall back to PCA
        return principal_axis(points, normal)
    edges = np.roll(hull, -1, axis=0) - hull
    ang = np.arctan2(edges[:, 1], edges[:, 0])
    c, s_ = np.cos(ang), np.sin(ang)
    a = hull[:, 0][None, :] * c[:, None] + hull[:, 1][None, :] * s_[:, None]  # along each edge
    b = -hull[:, 0][None, :] * s_[:, None] + hull[:, 1][None, :] * c[:, None]
    la, lb = a.max(1) - a.min(1), b.max(1) - b.min(1)
    i = int(np.argmin(la * lb))
    t = ang[i] if la[i] >= lb[i] else ang[i] + np.pi / 2
    axis = np.cos(t) * e1 + np.sin(t) * e2
    axis /= np.linalg.norm(axis)
    if axis[1] < 0 or (axis[1] == 0 and axis[0] < 0):
        axis = -axis
    return centre, axis


def select_cluster(
    points: np.ndarray, labels: np.ndarray, params: ClusterParams, plane: Plane | None
) -> np.ndarray | None:
    """The tray cluster's points, or None. Clusters outside [min_size, max_size] are
    discarded (as PCL does), then those outside [min_extent, max_extent]; of the rest the
    largest (or the one nearest the plane inliers' centroid) is the tray, to which the
    clusters of >= attach_min_size points within attach_distance are added (e.g. handles
    whose joint to the walls the camera does not see)."""
    if len(points) == 0 or labels.max(initial=-1) < 0:
        return None
    counts = np.bincount(labels[labels >= 0])
    normal = plane.normal if plane is not None else np.array([0.0, 0.0, 1.0])
    candidates: list[int] = []
    for lab in range(len(counts)):  # canonical order: largest first
        if not params.min_size <= counts[lab] <= params.max_size:
            continue
        if params.min_extent > 0 or params.max_extent is not None:
            ext = principal_extent(points[labels == lab], normal)
            if ext < params.min_extent or (params.max_extent is not None and ext > params.max_extent):
                continue
        candidates.append(lab)
        if params.select == "largest":
            break
    if not candidates:
        return None
    chosen = candidates[0]
    if params.select == "nearest_to_plane_centre" and plane is not None:
        dists = [float(np.linalg.norm(points[labels == c].mean(axis=0) - plane.centre)) for c in candidates]
        chosen = candidates[int(np.argmin(dists))]
    tray = points[labels == chosen]
    if params.attach_distance <= 0:
        return tray
    from scipy.spatial import cKDTree

    tree = cKDTree(tray)
    parts = [tray]
    for lab in range(len(counts)):
        if counts[lab] < params.attach_min_size:
            break  # canonical order: sizes descending
        if lab == chosen:
            continue
        pts = points[labels == lab]
        dist, _ = tree.query(pts, k=1, distance_upper_bound=params.attach_distance)
        if np.isfinite(dist).any():
            parts.append(pts)
    return np.concatenate(parts) if len(parts) > 1 else tray
