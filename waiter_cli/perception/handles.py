"""Handle reference points from the tray cluster (see pipeline's docstring for the method)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .params import HandleParams
from .stages import principal_axis, rectangle_axis


@dataclass
class HandleFit:
    left: np.ndarray | None
    right: np.ndarray | None
    left_points: np.ndarray
    right_points: np.ndarray
    reason: str = ""
    axis: np.ndarray | None = None  # long axis used (unit, towards +y)


def outermost(tray: np.ndarray) -> HandleFit:
    """Thesis rule: left = the point of largest y, right = of smallest y (first on ties)."""
    li, ri = int(np.argmax(tray[:, 1])), int(np.argmin(tray[:, 1]))
    return HandleFit(tray[li].copy(), tray[ri].copy(), tray[li : li + 1].copy(), tray[ri : ri + 1].copy())


def trimmed_mean(x: np.ndarray, trim: float) -> float:
    x = np.sort(x)
    k = int(np.floor(trim * len(x)))
    if len(x) - 2 * k < 1:
        k = (len(x) - 1) // 2
    return float(x[k : len(x) - k].mean())


def _dot(points: np.ndarray, e: np.ndarray) -> np.ndarray:
    return points[:, 0] * e[0] + points[:, 1] * e[1] + points[:, 2] * e[2]


@dataclass
class _Side:
    end: float  # outer end along s * u
    v: float  # cross-section centre
    w: float
    u_mid: float  # mean s * u of the cross-section points (where (v, w) applies)
    points: np.ndarray  # indices into the tray cloud of the handle points


def _end(su: np.ndarray, p: HandleParams) -> float:
    """Upper edge of the values su (e.g. the outer end along the axis): the k-th largest
    plus (k - 0.5) / (density of values just below it), capped at max_end_correction."""
    k = min(p.end_k, len(su))
    top = np.sort(su)[::-1]
    sk = float(top[k - 1])
    n_win = int(np.count_nonzero((su <= sk) & (su >= sk - p.end_window)))
    corr = p.max_end_correction if n_win <= 1 else min((k - 0.5) * p.end_window / n_win, p.max_end_correction)
    return sk + corr


def _centre(side_est: np.ndarray, across: np.ndarray, current: float, p: HandleParams, min_side: int) -> float:
    """From the points on the sides normal to this coordinate if there are enough, else
    the midpoint of the edges of the other sides' points (which span the rectangle's full
    width; the edges, estimated as the handle's end is, vary far less than their mean)."""
    if len(side_est) >= min_side:
        return trimmed_mean(side_est, p.trim)
    if len(across) >= 2 * p.end_k:
        return 0.5 * (_end(across, p) - _end(-across, p))
    if len(across) >= 1:
        return trimmed_mean(across, p.trim)
    return current


def _box_fit(v: np.ndarray, w: np.ndarray, p: HandleParams,
             facing: tuple[float, float] | None = None) -> tuple[float, float]:
    """Centre of a rectangle size_v x size_w fitted to 2D points (nearest-side ICP).

    ``facing`` = (sign of v, sign of w) of the direction to the camera: only the two sides
    whose outward normals face the camera can have points (a convex box shows no other),
    so each point is put on one of those two. Without it, on any of the four -- and with
    only two faces seen, the fit can lock onto the opposite pair, a full size off."""
    hv, hw = p.size_v / 2, p.size_w / 2
    min_side = max(5, int(np.ceil(p.min_side_fraction * len(v))))
    vc, wc = float(np.median(v)), float(np.median(w))
    for _ in range(p.box_iterations):
        dv, dw = v - vc, w - wc
        if facing is None:
            dist = np.stack([np.abs(dv - hv), np.abs(dv + hv), np.abs(dw - hw), np.abs(dw + hw)], axis=1)
            side = np.argmin(dist, axis=1)
        else:
            sv, sw = facing
            side = np.where(np.abs(dv - sv * hv) <= np.abs(dw - sw * hw), 0 if sv > 0 else 1, 2 if sw > 0 else 3)
        on_v = side < 2
        on_w = ~on_v
        v_est = np.where(side == 0, v - hv, v + hv)[on_v]
        w_est = np.where(side == 2, w - hw, w + hw)[on_w]
        new_vc = _centre(v_est, v[on_w], vc, p, min_side)
        new_wc = _centre(w_est, w[on_v], wc, p, min_side)
        done = abs(new_vc - vc) < 1e-7 and abs(new_wc - wc) < 1e-7
        vc, wc = new_vc, new_wc
        if done:
            break
    return vc, wc


NO_POINTS = "no handle points"
TOO_WIDE = "handle region too wide"


def _fit_side(u: np.ndarray, v: np.ndarray, w: np.ndarray, s: float, p: HandleParams,
              view: np.ndarray | None = None) -> _Side | str:
    """The handle at the end s (+1: +u, -1: -u) of the tray, or the reason it is missing."""
    su = s * u
    if len(su) < p.min_points:
        return NO_POINTS
    k = min(p.end_k, len(su))
    e0 = float(np.sort(su)[::-1][k - 1])
    reg = np.flatnonzero(su >= e0 - p.band)
    if len(reg) < p.min_points:
        return NO_POINTS
    if p.top_band is not None:  # e.g. tray2: the bridge bar above the short wall
        wk = float(np.sort(w[reg])[::-1][min(p.end_k, len(reg)) - 1])
        reg = reg[w[reg] >= wk - p.top_band]
    vmed = float(np.median(v[reg]))
    reg = reg[np.abs(v[reg] - vmed) <= p.lateral_window]
    if len(reg) < p.min_points:
        return NO_POINTS
    if p.max_width is not None:
        q10, q90 = np.quantile(v[reg], [0.1, 0.9])
        if q90 - q10 > p.max_width:  # e.g. the tray's short wall: the handle is not seen
            return TOO_WIDE
    end = _end(su[reg], p)
    cs = reg[su[reg] <= end - p.end_exclude]
    if len(cs) < p.min_points:  # short handle: use all of it
        cs = reg
    if p.cross_section == "box":
        facing = None
        if view is not None:  # the camera in (u, v, w) of the tray frame
            to_cam = view - np.array([float(su[cs].mean()) * s, float(np.median(v[cs])), float(np.median(w[cs]))])
            facing = (1.0 if to_cam[1] >= 0 else -1.0, 1.0 if to_cam[2] >= 0 else -1.0)
        vc, wc = _box_fit(v[cs], w[cs], p, facing)
    else:
        vc, wc = trimmed_mean(v[cs], p.trim), trimmed_mean(w[cs], p.trim)
    return _Side(end, vc, wc, float(su[cs].mean()), reg)


def robust_fit(tray: np.ndarray, normal: np.ndarray, p: HandleParams,
               viewpoint: np.ndarray | None = None) -> HandleFit:
    """Handles in the tray frame u (long axis, towards +y), v = w x u, w = plane normal.
    ``viewpoint``: the camera's position in the cloud's frame (which handle faces it can see)."""
    w_ax = normal / np.linalg.norm(normal)
    centre, u_ax = (rectangle_axis if p.axis == "rectangle" else principal_axis)(tray, w_ax)
    empty = np.zeros((0, 3))
    sides: tuple[_Side | str, _Side | str] = (NO_POINTS, NO_POINTS)
    for it in range(2 if p.refine_axis else 1):
        v_ax = np.cross(w_ax, u_ax)
        d = tray - centre
        u, v, w = _dot(d, u_ax), _dot(d, v_ax), _dot(d, w_ax)
        view = None
        if viewpoint is not None:
            dc = np.asarray(viewpoint, dtype=float) - centre
            view = np.array([dc @ u_ax, dc @ v_ax, dc @ w_ax])
        sides = (_fit_side(u, v, w, 1.0, p, view), _fit_side(u, v, w, -1.0, p, view))
        if isinstance(sides[0], str) or isinstance(sides[1], str):
            break
        if it == 0 and p.refine_axis:
            # the tab centre lines of both handles lie on the long axis: use them to fix it
            a = centre + sides[0].u_mid * u_ax + sides[0].v * v_ax
            b = centre - sides[1].u_mid * u_ax + sides[1].v * v_ax
            new = a - b
            new -= (new @ w_ax) * w_ax
            nn = np.linalg.norm(new)
            if nn > 0:
                u_ax = new / nn
    L, R = sides
    if isinstance(L, str) or isinstance(R, str):
        return HandleFit(
            None,
            None,
            empty if isinstance(L, str) else tray[L.points],
            empty if isinstance(R, str) else tray[R.points],
            reason=L if isinstance(L, str) else R,
            axis=u_ax,
        )
    v_ax = np.cross(w_ax, u_ax)
    left = centre + L.end * u_ax + L.v * v_ax + L.w * w_ax
    right = centre - R.end * u_ax + R.v * v_ax + R.w * w_ax
    return HandleFit(left, right, tray[L.points], tray[R.points], axis=u_ax)
