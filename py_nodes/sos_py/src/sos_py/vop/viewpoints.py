"""Viewpoints from CVOPs (001 sec. III-D.2-3, III-F eq. 7).

1. High-potential cells of a blob's CVOP (at least ``high_rel`` of its maximum and
   ``high_abs``) form 8-connected clusters.
2. Start viewpoints are sampled on each cluster's *outer* boundary (cells with a neighbour
   outside the cluster that is farther from the object), best potential first, spread apart.
3. From each start, the approach trajectory: repeated 8-neighbour steps to a free cell of equal
   or higher potential (within ``step_tolerance``) that is closer to the object, while the object stays in the Kinect
   image (the robot drives forward, so the camera looks along each step) and no occupied cell
   stands between camera and object.
4. Recognition belief along the trajectory (001 eq. 6), for each query ``a`` of the blob::

       RB_a = prod_i p_a(v_i) / (prod_i p_a(v_i) + prod_i (1 - p_a(v_i)))

   with ``p_a`` the unweighted VOP of ``a`` rotated by the blob's pose and ``v_i`` the frames
   registered along the trajectory (``rb_frames``, spread evenly from start to end).
5. Chance-node success probability (001 eq. 7): ``P_s = 1 - prod_a (1 - RB_a)`` (the union,
   with the queries' recognitions taken as independent).
6. Where CVOPs of two blobs overlap, a joint map ``min(CV_1/max CV_1, CV_2/max CV_2)`` gives
   viewpoints that see both objects (000 Fig. 6), approached towards the pair's midpoint with
   both objects kept in view.

``plan_viewpoints`` is the API for the planner and the mission core.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np
from scipy import ndimage

from ..common.camera import PinholeCamera, kinect, optical_from_base
from ..common.params import Param, params_dataclass
from .cvop import Blob, OccupancyGrid, cvop, query_potentials
from .vop import Vop, VopError

OCCUPIED_MIN = 50  # occupancy value from which a cell blocks the view (nav_msgs: 100 = occupied)
_NEIGHBOURS = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]


VIEWPOINT_SPEC = [
    Param("ep_min", 0.45, "queries with lower EP are left out of the CVOP, S_q^v (001 III-A)", 0.0, 1.0),
    Param("pose_mode", "expected", "'expected': VOP averaged over the yaw belief; 'mode': its argmax only"),
    Param("position_sigma_m", 0.15, "least blob position uncertainty (per axis) the VOP is averaged over: far "
          "blobs in missions lie a median 4 cm, RMS 21 cm from the object", 0.0, None, unit="m"),
    Param("high_rel", 0.8, "high-potential cells are >= high_rel * max(CVOP) ... (> 0)", 0.0, 1.0),
    Param("high_abs", 0.2, "... and >= high_abs", 0.0, 1.0),
    Param("min_cluster_cells", 3, "smaller clusters are ignored", 0, None, unit="cells"),
    Param("starts_per_cluster", 2, "start viewpoints sampled on each cluster's outer boundary", 1, None),
    Param("start_separation_m", 0.3, "between start viewpoints of one cluster", 0.0, None, unit="m"),
    Param("inflate_m", 0.25, "robot footprint kept clear of non-free cells (navigator: 0.177 + 0.05)", 0.0, None,
          unit="m"),
    Param("max_steps", 60, "longest approach trajectory", 0, None, unit="cells"),
    Param("step_tolerance", 0.05, "a step may lose this much potential (empirical VOPs are noisy)", 0.0, 1.0),
    Param("rb_frames", 4, "frames of eq. 6 along the approach (001 Fig. 7: 4 registered frames)", 1, None),
    Param("rb_clip", 0.01, "per-frame probabilities clipped to [clip, 1-clip] so one frame cannot veto", 0.0, 0.5),
    Param("image_margin_px", 20, "object centre kept this far inside the image", 0, None, unit="px"),
    Param("object_height_m", 0.05, "the point kept in view is at half this height", 0.0, None, unit="m"),
    Param("depth_min_m", 0.5, "Kinect gives no depth closer than this", 0.0, None, unit="m"),
    Param("line_of_sight", True, "occupied cells (>= 50) between camera and object block the view"),
    Param("los_ignore_m", 0.15, "... except this close to the object (it may be in the map)", 0.0, None, unit="m"),
    Param("joint", True, "also find viewpoints that serve two blobs (000 Fig. 6)"),
    Param("joint_rel", 0.7, "joint map threshold, fraction of each CVOP's maximum (> 0)", 0.0, 1.0),
    Param("drop_unreachable", True, "drop viewpoints with no free path from the robot"),
    Param("camera_height_m", 0.45, "optical centre above the floor (robot.yaml camera/mast_height)", unit="m"),
    Param("camera_tilt_deg", 10.0, "camera pitch below horizontal (robot.yaml camera/tilt_deg)", unit="deg"),
    Param("camera_x_offset_m", 0.05, "camera ahead of the base centre (robot.yaml camera/x_offset)", unit="m"),
]
CAMERA_FIELDS = ("camera_height_m", "camera_tilt_deg", "camera_x_offset_m")   # from robot.yaml, not vop.yaml


@params_dataclass(VIEWPOINT_SPEC, error=VopError, what="viewpoint parameter")
class ViewpointParams:
    """Viewpoint tunables: one field per ``VIEWPOINT_SPEC`` entry (config/vop.yaml is made from it)."""

    @classmethod
    def from_dict(cls, d: dict | None) -> "ViewpointParams":
        d = dict(d or {})
        known = set(cls.__dataclass_fields__)
        unknown = sorted(set(d) - known)
        if unknown:
            raise VopError(f"unknown viewpoint parameter(s): {', '.join(unknown)}")
        p = cls(**d)
        if not (0 < p.high_rel <= 1 and 0 <= p.high_abs <= 1 and 0 < p.joint_rel <= 1):
            raise VopError("high_rel and joint_rel must be in (0, 1], high_abs in [0, 1]")
        if p.rb_frames < 1 or p.max_steps < 0 or p.starts_per_cluster < 1:
            raise VopError("rb_frames and starts_per_cluster must be >= 1, max_steps >= 0")
        return p


@dataclass
class Viewpoint:
    """A chance node for the decision graph: where to start the approach, and its odds."""

    id: int
    pose: tuple[float, float, float]             # x, y (m), yaw (rad), map frame: approach start
    object_ids: list[int]
    potential: float                             # CVOP (or joint map) at the start
    success_probability: float                   # eq. 7 (product over objects when several)
    success_by_object: dict[int, float]          # eq. 7 per served object
    rb_by_object: dict[int, dict[str, float]]    # eq. 6 per object and query
    p_found_by_object: dict[int, float]          # sum_q EP_q * RB_q (object is a query AND recognised)
    approach: list[tuple[float, float, float]]   # poses along the trajectory, start first
    path_length_m: float = float("nan")          # robot -> start over free cells (inf: unreachable)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["success_by_object"] = {str(k): v for k, v in self.success_by_object.items()}
        d["rb_by_object"] = {str(k): v for k, v in self.rb_by_object.items()}
        d["p_found_by_object"] = {str(k): v for k, v in self.p_found_by_object.items()}
        return d


class ViewChecker:
    """Is a floor object inside the Kinect image from a robot pose?"""

    def __init__(self, params: ViewpointParams, cam: PinholeCamera | None = None):
        self.cam = cam or kinect()
        self.p = params
        T = optical_from_base(params.camera_height_m, params.camera_tilt_deg, params.camera_x_offset_m)
        self.T_opt_base = np.linalg.inv(T)

    def pixels(self, pose, targets) -> tuple[np.ndarray, np.ndarray]:
        """(uv Nx2, depth N) of target floor objects seen from robot ``pose`` (x, y, yaw)."""
        x, y, yaw = pose
        t = np.atleast_2d(np.asarray(targets, dtype=float))
        c, s = math.cos(yaw), math.sin(yaw)
        dx, dy = t[:, 0] - x, t[:, 1] - y
        pb = np.stack([c * dx + s * dy, -s * dx + c * dy,
                       np.full(len(t), 0.5 * self.p.object_height_m), np.ones(len(t))], axis=1)
        po = pb @ self.T_opt_base.T
        return self.cam.project(po[:, :3]), po[:, 2]

    def clear(self, xy, target, occupancy: OccupancyGrid) -> bool:
        """No occupied cell on the floor segment from ``xy`` to ``target`` (001: the object
        must be seen), ignoring the last ``los_ignore_m`` where the object itself may be mapped."""
        if not self.p.line_of_sight:
            return True
        spec = occupancy.spec
        dx, dy = target[0] - xy[0], target[1] - xy[1]
        d = math.hypot(dx, dy)
        n = int(d / (0.5 * spec.resolution))
        if d <= self.p.los_ignore_m or n < 1:
            return True
        s = np.linspace(0.0, (d - self.p.los_ignore_m) / d, n)
        r, c = spec.world_to_cell(xy[0] + s * dx, xy[1] + s * dy)
        inside = spec.inside(r, c)
        return not np.any(occupancy.data[r[inside], c[inside]] >= OCCUPIED_MIN)

    def in_view(self, pose, targets) -> bool:
        uv, z = self.pixels(pose, targets)
        m = self.p.image_margin_px
        ok = (np.isfinite(uv).all(axis=1) & (z >= self.p.depth_min_m)
              & (uv[:, 0] >= m) & (uv[:, 0] <= self.cam.width - 1 - m)
              & (uv[:, 1] >= m) & (uv[:, 1] <= self.cam.height - 1 - m))
        return bool(ok.all())


def recognition_belief(p_along: np.ndarray, clip: float = 0.01) -> float:
    """001 eq. 6: normalised product of per-frame recognition probabilities."""
    p = np.clip(np.asarray(p_along, dtype=float), clip, 1.0 - clip)
    if p.size == 0:
        return 0.0
    # log space: a long path would underflow the plain product
    lp, lq = np.log(p).sum(), np.log1p(-p).sum()
    m = max(lp, lq)
    return float(math.exp(lp - m) / (math.exp(lp - m) + math.exp(lq - m)))


def chance_success(rbs) -> float:
    """001 eq. 7: probability of recognising the blob as one of its anticipated queries."""
    rbs = np.asarray(list(rbs), dtype=float)
    return float(1.0 - np.prod(1.0 - rbs)) if rbs.size else 0.0


def frame_indices(n: int, k: int) -> np.ndarray:
    return np.unique(np.round(np.linspace(0, n - 1, min(n, k))).astype(int))


def high_clusters(potential: np.ndarray, params: ViewpointParams,
                  rel_to: float | None = None) -> list[np.ndarray]:
    """Boolean masks of the 8-connected clusters of high potential, largest first."""
    top = float(potential.max()) if rel_to is None else rel_to
    if top <= 0:
        return []
    thr = max(params.high_rel * top, params.high_abs)
    lab, n = ndimage.label(potential >= thr - 1e-12, structure=np.ones((3, 3), dtype=int))
    sizes = ndimage.sum(np.ones_like(lab), lab, index=np.arange(1, n + 1))
    order = np.argsort(-sizes, kind="stable")
    return [lab == (i + 1) for i in order if sizes[i] >= params.min_cluster_cells]


def outer_boundary(mask: np.ndarray, dist_to_object: np.ndarray) -> np.ndarray:
    """(row, col) of cluster cells with a neighbour outside the cluster farther from the object."""
    H, W = mask.shape
    out = np.zeros_like(mask)
    for dr, dc in _NEIGHBOURS:
        nb_in = np.zeros_like(mask)
        nb_d = np.full(mask.shape, -np.inf)
        rs, re = max(0, -dr), H - max(0, dr)
        cs, ce = max(0, -dc), W - max(0, dc)
        nb_in[rs:re, cs:ce] = mask[rs + dr:re + dr, cs + dc:ce + dc]
        nb_d[rs:re, cs:ce] = dist_to_object[rs + dr:re + dr, cs + dc:ce + dc]
        # a neighbour off the grid counts as outside and farther
        off = np.ones_like(mask)
        off[rs:re, cs:ce] = False
        out |= mask & ((~nb_in & (nb_d > dist_to_object)) | off)
    return np.argwhere(out)


def sample_starts(cells: np.ndarray, potential: np.ndarray, dist_to_object: np.ndarray,
                  k: int, sep_cells: float) -> list[tuple[int, int]]:
    """Up to k cells, best potential (then outermost) first, at least ``sep_cells`` apart."""
    if len(cells) == 0:
        return []
    pot = potential[cells[:, 0], cells[:, 1]]
    dd = dist_to_object[cells[:, 0], cells[:, 1]]
    order = np.lexsort((-dd, -pot))
    chosen: list[np.ndarray] = []
    for i in order:
        c = cells[i]
        if all(np.hypot(*(c - o)) >= sep_cells for o in chosen):
            chosen.append(c)
            if len(chosen) >= k:
                break
    return [(int(r), int(c)) for r, c in chosen]


def approach_trajectory(start: tuple[int, int], potential: np.ndarray, free: np.ndarray,
                        grid, targets, checker: ViewChecker, max_steps: int,
                        tolerance: float = 0.0) -> list[tuple[int, int, float]]:
    """001 III-D.2: cells (row, col, heading) from ``start`` towards ``targets``' centroid.

    Each step goes to one of the 8 neighbours that is free, has equal or higher potential
    (less at most ``tolerance``, against histogram noise), is
    closer to the centroid, and keeps every target in the image at both ends of the step with
    the camera along the step. The best potential wins; ties go to the most progress. An empty
    list means the start itself cannot see the targets.
    """
    spec = grid.spec
    t = np.atleast_2d(np.asarray(targets, dtype=float))
    goal = t.mean(axis=0)
    x0, y0 = spec.cell_to_world(*start)
    if not all(checker.clear((x0, y0), tt, grid) for tt in t):
        return []
    path: list[tuple[int, int]] = [start]
    headings: list[float] = []
    r, c = start
    for _ in range(max_steps):
        x, y = spec.cell_to_world(r, c)
        d0 = math.hypot(goal[0] - x, goal[1] - y)
        best = None
        for dr, dc in _NEIGHBOURS:
            nr, nc = r + dr, c + dc
            if not (0 <= nr < spec.height and 0 <= nc < spec.width) or not free[nr, nc]:
                continue
            if potential[nr, nc] <= 0 or potential[nr, nc] < potential[r, c] - tolerance - 1e-12:
                continue
            nx, ny = spec.cell_to_world(nr, nc)
            d1 = math.hypot(goal[0] - nx, goal[1] - ny)
            if d1 >= d0 - 1e-9:
                continue
            h = math.atan2(ny - y, nx - x)
            if not (checker.in_view((x, y, h), t) and checker.in_view((nx, ny, h), t)):
                continue
            if not all(checker.clear((nx, ny), tt, grid) for tt in t):
                continue
            key = (potential[nr, nc], d0 - d1)
            if best is None or key > best[0]:
                best = (key, nr, nc, h)
        if best is None:
            break
        _, r, c, h = best
        headings.append(h)
        path.append((r, c))
    if not headings:
        # no step possible: the viewpoint is a single pose facing the targets
        x, y = spec.cell_to_world(*start)
        h = math.atan2(goal[1] - y, goal[0] - x)
        ok = checker.in_view((x, y, h), t) and all(checker.clear((x, y), tt, grid) for tt in t)
        return [(start[0], start[1], h)] if ok else []
    headings.append(headings[-1])
    return [(rr, cc, hh) for (rr, cc), hh in zip(path, headings)]


def path_lengths_from(free: np.ndarray, spec, robot_xy) -> np.ndarray:
    """Shortest 8-connected path length (m) over free cells from the robot to every cell."""
    from skimage.graph import MCP_Geometric

    cost = np.where(free, 1.0, -1.0)  # negative = impassable for MCP
    r, c = spec.world_to_cell(robot_xy[0], robot_xy[1])
    r, c = int(r), int(c)
    if not spec.inside(r, c):
        raise VopError(f"robot pose ({robot_xy[0]:.2f}, {robot_xy[1]:.2f}) is outside the map")
    cost[r, c] = 1.0  # the robot's own cell may be inside the inflated footprint
    mcp = MCP_Geometric(cost, fully_connected=True)
    lengths, _ = mcp.find_costs([(r, c)])
    # MCP charges half a cell at each end of a step; that is the metric path length
    return np.where(np.isfinite(lengths), lengths * spec.resolution, np.inf)


@dataclass
class BlobMaps:
    blob: Blob
    queries: list[str]
    per_query: dict[str, np.ndarray]     # unweighted rotated VOP per query
    cvop: np.ndarray
    dist: np.ndarray = field(repr=False, default=None)


def blob_maps(blob: Blob, vops: dict[str, Vop], occ: OccupancyGrid,
              params: ViewpointParams) -> BlobMaps | None:
    queries = [b.query for b in blob.beliefs if b.ep >= params.ep_min]
    if not queries:
        return None
    per_q = query_potentials(blob, vops, occ.spec, queries, params.pose_mode, params.position_sigma_m)
    cv = cvop(blob, vops, occ, queries, params.pose_mode, params.inflate_m, per_query=per_q)
    X, Y = occ.spec.cell_centres()
    return BlobMaps(blob, queries, per_q, cv, np.hypot(X - blob.x, Y - blob.y))


def _score_path(path, maps: list[BlobMaps], params: ViewpointParams):
    idx = frame_indices(len(path), params.rb_frames)
    rows = np.array([path[i][0] for i in idx])
    cols = np.array([path[i][1] for i in idx])
    rb_by, succ_by, found_by = {}, {}, {}
    for m in maps:
        rbs = {q: recognition_belief(m.per_query[q][rows, cols], params.rb_clip) for q in m.queries}
        ep = {b.query: float(b.ep) for b in m.blob.beliefs}
        rb_by[m.blob.id] = rbs
        succ_by[m.blob.id] = chance_success(rbs.values())
        norm = max(1.0, sum(ep[q] for q in m.queries))
        found_by[m.blob.id] = float(sum(ep[q] * rbs[q] for q in m.queries) / norm)
    return rb_by, succ_by, found_by


def _viewpoints_on(potential, clusters_of, maps: list[BlobMaps], occ, free, checker,
                   params, next_id: int) -> list[Viewpoint]:
    spec = occ.spec
    targets = np.array([[m.blob.x, m.blob.y] for m in maps])
    goal = targets.mean(axis=0)
    X, Y = spec.cell_centres()
    dist = np.hypot(X - goal[0], Y - goal[1])
    out = []
    sep = params.start_separation_m / spec.resolution
    for mask in clusters_of:
        cells = outer_boundary(mask, dist)
        starts = sample_starts(cells, potential, dist, 4 * params.starts_per_cluster, sep)
        kept = 0
        for s in starts:
            path = approach_trajectory(s, potential, free, occ, targets, checker, params.max_steps,
                                       params.step_tolerance)
            if not path:
                continue
            rb_by, succ_by, found_by = _score_path(path, maps, params)
            poses = []
            for r, c, h in path:
                x, y = spec.cell_to_world(r, c)
                poses.append((float(x), float(y), float(h)))
            out.append(Viewpoint(next_id + len(out), poses[0], [m.blob.id for m in maps],
                                 float(potential[s]), float(np.prod(list(succ_by.values()))),
                                 succ_by, rb_by, found_by, poses))
            kept += 1
            if kept >= params.starts_per_cluster:
                break
    return out


def plan_viewpoints(blobs: list[Blob], vops: dict[str, Vop], occupancy: OccupancyGrid,
                    robot_pose=None, params: ViewpointParams | None = None,
                    camera: PinholeCamera | None = None) -> tuple[list[Viewpoint], dict[int, np.ndarray]]:
    """Viewpoints for all blobs (and pairs of blobs) plus each blob's CVOP.

    ``blobs``: positions, EP and yaw belief per query; ``vops``: VOP per query class;
    ``occupancy``: the map (-1 unknown, 0 free, 100 occupied); ``robot_pose`` (x, y, yaw) gives
    each viewpoint's path length (None: not computed). Blobs with no query above ``ep_min``
    get no viewpoint. Returns (viewpoints sorted by id, {blob id: CVOP grid}).
    """
    params = params or ViewpointParams()
    checker = ViewChecker(params, camera)
    free = occupancy.free_mask(params.inflate_m)
    maps = [m for m in (blob_maps(b, vops, occupancy, params) for b in blobs) if m is not None]
    vps: list[Viewpoint] = []
    for m in maps:
        vps += _viewpoints_on(m.cvop, high_clusters(m.cvop, params), [m], occupancy, free,
                              checker, params, len(vps))
    if params.joint:
        reach = {m.blob.id: max(vops[q].r_max for q in m.queries) for m in maps}
        for i in range(len(maps)):
            for j in range(i + 1, len(maps)):
                a, b = maps[i], maps[j]
                if math.hypot(a.blob.x - b.blob.x, a.blob.y - b.blob.y) >= reach[a.blob.id] + reach[b.blob.id]:
                    continue
                ma, mb = a.cvop.max(), b.cvop.max()
                if ma <= 0 or mb <= 0:
                    continue
                joint = np.minimum(a.cvop / ma, b.cvop / mb)
                if joint.max() < params.joint_rel:
                    continue
                jp = ViewpointParams(**{**asdict(params), "high_rel": params.joint_rel, "high_abs": 0.0})
                vps += _viewpoints_on(joint, high_clusters(joint, jp, rel_to=1.0), [a, b],
                                      occupancy, free, checker, params, len(vps))
    if robot_pose is not None and vps:
        lengths = path_lengths_from(free, occupancy.spec, robot_pose[:2])
        for v in vps:
            r, c = occupancy.spec.world_to_cell(v.pose[0], v.pose[1])
            v.path_length_m = float(lengths[int(r), int(c)])
        if params.drop_unreachable:
            vps = [v for v in vps if np.isfinite(v.path_length_m)]
            for k, v in enumerate(vps):
                v.id = k
    return vps, {m.blob.id: m.cvop for m in maps}
