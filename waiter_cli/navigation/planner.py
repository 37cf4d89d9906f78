"""Global planner on a costmap: Dijkstra (scipy.sparse.csgraph) or A* (heapq), 8-connected.

Step cost as in ROS ``global_planner`` / navfn: each cell costs
``neutral_cost + cost_factor * cell_cost`` (defaults 66 / 0.55, the thesis's settings)
per cell length travelled, i.e. a step into cell ``v`` of length ``d`` cells costs
``d * (neutral_cost + cost_factor * cost[v])`` (``cost_per_length=False`` gives the
cheaper-for-diagonals variant ``neutral_cost * d + cost_factor * cost[v]``). Cells with a
cost >= ``lethal`` (253: inscribed, lethal, unknown) are not traversed; a diagonal step
needs both side cells free (no corner cutting). The A* heuristic is
``neutral_cost * octile distance`` (admissible and consistent), so both methods return
paths of the same optimal cost.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from .costmap import NO_INFO, Costmap

GOAL_TOO_CLOSE = "goal in the inflated zone of an obstacle (too close to a wall or table)"
START_IN_COLLISION = "start in collision"
NO_PATH = "no path"
SQRT2 = math.sqrt(2.0)
_NBRS = ((-1, 0, 1.0), (1, 0, 1.0), (0, -1, 1.0), (0, 1, 1.0),
         (-1, -1, SQRT2), (-1, 1, SQRT2), (1, -1, SQRT2), (1, 1, SQRT2))


@dataclass
class PlanResult:
    ok: bool
    reason: str
    path: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  # (N, 2) world points
    length_m: float = 0.0
    expansions: int = 0
    cost: float = math.inf
    cells: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))  # (N, 2) [row, col]


def plan(costmap: Costmap, start_xy, goal_xy, method: str = "dijkstra", neutral_cost: float = 66.0,
         cost_factor: float = 0.55, lethal: int = 253, allow_unknown: bool = False,
         cost_per_length: bool = True) -> PlanResult:
    if method not in ("dijkstra", "astar"):
        raise ValueError(f"unknown method '{method}' (dijkstra, astar)")
    C = costmap.costs.astype(np.float64)
    H, W = C.shape
    passable = C < lethal
    if allow_unknown:
        passable |= costmap.costs == NO_INFO
    s_rc = costmap.world_to_cell(np.asarray(start_xy, dtype=float)[:2])
    g_rc = costmap.world_to_cell(np.asarray(goal_xy, dtype=float)[:2])
    if not costmap._inb(s_rc):
        return PlanResult(False, "start outside the map")
    if not costmap._inb(g_rc):
        return PlanResult(False, "goal outside the map")
    if not passable[tuple(s_rc)]:
        return PlanResult(False, START_IN_COLLISION)
    if not passable[tuple(g_rc)]:
        reason = "goal in unknown space" if costmap.costs[tuple(g_rc)] == NO_INFO else GOAL_TOO_CLOSE
        return PlanResult(False, reason)
    s, g = int(s_rc[0] * W + s_rc[1]), int(g_rc[0] * W + g_rc[1])
    if method == "dijkstra":
        cells, total, expansions = _dijkstra(C, passable, s, g, neutral_cost, cost_factor, cost_per_length)
    else:
        cells, total, expansions = _astar(C, passable, s, g, neutral_cost, cost_factor, cost_per_length)
    if cells is None:
        return PlanResult(False, NO_PATH, expansions=expansions)
    rc = np.stack(np.divmod(cells, W), axis=-1)
    path = (rc[:, ::-1] + 0.5) * costmap.resolution + np.asarray(costmap.origin)
    path[0] = np.asarray(start_xy, dtype=float)[:2]
    path[-1] = np.asarray(goal_xy, dtype=float)[:2]
    return PlanResult(True, "", path, path_length(path), expansions, float(total), rc)


def path_length(path) -> float:
    p = np.asarray(path, dtype=float)
    return float(np.hypot(*np.diff(p, axis=0).T).sum()) if len(p) > 1 else 0.0


def _step_cost(d, cv, neutral, factor, per_length):
    return d * (neutral + factor * cv) if per_length else neutral * d + factor * cv


# the 8 neighbours in increasing flat-index order (row-major): each CSR row's columns come out sorted
_SORTED_NBRS = tuple(sorted(_NBRS, key=lambda n: (n[0], n[1])))


def _graph(C, passable, neutral, factor, per_length):
    """The 8-connected step graph as a canonical CSR matrix (rows and columns sorted), built
    directly: the same arrays ``csr_matrix((w, (src, dst)))`` gives, without its COO sort."""
    H, W = C.shape
    ok = np.zeros((H, W, 8), dtype=bool)
    wts = np.zeros((H, W, 8))
    offsets = np.empty(8, dtype=np.int64)
    for k, (dr, dc, d) in enumerate(_SORTED_NBRS):
        rs = slice(max(0, -dr), H - max(0, dr))
        cs = slice(max(0, -dc), W - max(0, dc))
        rd = slice(max(0, dr), H - max(0, -dr))
        cd = slice(max(0, dc), W - max(0, -dc))
        m = passable[rs, cs] & passable[rd, cd]
        if dr and dc:  # no corner cutting: both side cells must be passable
            m &= passable[rd, cs] & passable[rs, cd]
        ok[rs, cs, k] = m
        wts[rs, cs, k] = _step_cost(d, C[rd, cd], neutral, factor, per_length)
        offsets[k] = dr * W + dc
    cols = np.arange(H * W, dtype=np.int64).reshape(H, W, 1) + offsets
    itype = np.int32 if H * W * 8 < 2**31 else np.int64
    indptr = np.zeros(H * W + 1, dtype=itype)
    np.cumsum(ok.sum(axis=2).ravel(), out=indptr[1:])
    return csr_matrix((wts[ok], cols[ok].astype(itype), indptr), shape=(H * W, H * W))


def _dijkstra(C, passable, s, g, neutral, factor, per_length):
    graph = _graph(C, passable, neutral, factor, per_length)
    dist, pred = dijkstra(graph, directed=True, indices=s, return_predecessors=True)
    expansions = int(np.isfinite(dist).sum())
    if not np.isfinite(dist[g]):
        return None, math.inf, expansions
    cells = [g]
    while cells[-1] != s:
        cells.append(int(pred[cells[-1]]))
    return np.array(cells[::-1], dtype=np.int64), float(dist[g]), expansions


def _astar(C, passable, s, g, neutral, factor, per_length):
    H, W = C.shape
    cost = C.ravel().tolist()
    pas = passable.ravel().tolist()
    gscore = [math.inf] * (H * W)
    parent: dict[int, int] = {}
    closed = bytearray(H * W)
    gr, gc = divmod(g, W)
    k = SQRT2 - 1.0

    def h(r, c):
        dx, dy = abs(c - gc), abs(r - gr)
        return neutral * (max(dx, dy) + k * min(dx, dy))

    sr, sc = divmod(s, W)
    gscore[s] = 0.0
    heap = [(h(sr, sc), 0.0, s)]
    expansions = 0
    push, pop = heapq.heappush, heapq.heappop
    while heap:
        _, gs, u = pop(heap)
        if closed[u]:
            continue
        closed[u] = 1
        expansions += 1
        if u == g:
            break
        ur, uc = divmod(u, W)
        for dr, dc, d in _NBRS:
            r, c = ur + dr, uc + dc
            if r < 0 or r >= H or c < 0 or c >= W:
                continue
            v = r * W + c
            if closed[v] or not pas[v]:
                continue
            if dr and dc and not (pas[ur * W + c] and pas[r * W + uc]):
                continue
            ng = gs + (d * (neutral + factor * cost[v]) if per_length else neutral * d + factor * cost[v])
            if ng < gscore[v]:
                gscore[v] = ng
                parent[v] = u
                push(heap, (ng + h(r, c), ng, v))
    if not closed[g]:
        return None, math.inf, expansions
    cells = [g]
    while cells[-1] != s:
        cells.append(parent[cells[-1]])
    return np.array(cells[::-1], dtype=np.int64), gscore[g], expansions


def downsample_path(path, spacing: float) -> np.ndarray:
    """Points roughly ``spacing`` apart along the path (first and last kept)."""
    p = np.asarray(path, dtype=float)
    if len(p) < 3:
        return p.copy()
    s = np.r_[0.0, np.cumsum(np.hypot(*np.diff(p, axis=0).T))]
    marks = np.arange(0.0, s[-1], spacing)
    keep = np.unique(np.r_[np.searchsorted(s, marks), len(p) - 1])
    return p[keep]


def segment_clear(costmap: Costmap, a, b, max_cost: int) -> bool:
    """True if every cell along the segment a->b costs <= max_cost."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    n = max(2, int(np.ceil(np.hypot(*(b - a)) / (0.25 * costmap.resolution))) + 1)
    pts = a + (b - a) * np.linspace(0.0, 1.0, n)[:, None]
    return bool((costmap.cost_at(pts) <= max_cost).all())


def shortcut_path(path, costmap: Costmap, max_cost: int = 128) -> np.ndarray:
    """Greedy line-of-sight smoothing: from each kept point jump to the farthest later
    point reachable by a straight segment over cells costing <= max_cost."""
    p = np.asarray(path, dtype=float)
    if len(p) < 3:
        return p.copy()
    out, i = [p[0]], 0
    while i < len(p) - 1:
        j = len(p) - 1
        while j > i + 1 and not segment_clear(costmap, p[i], p[j], max_cost):
            j = (i + j) // 2 if j - i > 8 else j - 1
        out.append(p[j])
        i = j
    return np.array(out)
