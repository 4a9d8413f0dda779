"""Composite VOP (001 sec. III-D.1, eq. 5) of a blob, laid on the map grid.

For a blob that may be any of the queries ``o_1..o_t`` with existential probabilities
``EP_q`` and estimated yaws ``theta_q``::

    CV(x, y) = min_q  EP_q * V_q(bearing(x, y) - theta_q, dist(x, y))

and 0 on every cell that is not free in the occupancy grid. ``bearing`` is the map-frame
direction from the blob to the cell centre. Given a yaw belief instead of a single yaw,
``V_q`` is the VOP averaged over that belief (the probability of recognising from that cell
when the yaw is uncertain); with a one-bin belief it is exactly the rotated VOP of eq. 5.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .vop import Vop, VopError

FREE, UNKNOWN, OCCUPIED = 0, -1, 100


@dataclass(frozen=True)
class GridSpec:
    """Geometry of a map grid, as nav_msgs/MapMetaData: cell (row, col) covers
    ``origin + R(origin_yaw) @ [col*res .. (col+1)*res, row*res .. (row+1)*res]``."""

    resolution: float
    width: int
    height: int
    origin_x: float = 0.0
    origin_y: float = 0.0
    origin_yaw: float = 0.0  # rad

    def __post_init__(self) -> None:
        if not (self.resolution > 0 and self.width > 0 and self.height > 0):
            raise VopError(f"bad grid: resolution={self.resolution}, width={self.width}, "
                           f"height={self.height}")

    @property
    def shape(self) -> tuple[int, int]:
        return (self.height, self.width)

    def cell_centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Map-frame x, y of every cell centre, each of shape (height, width)."""
        c = (np.arange(self.width) + 0.5) * self.resolution
        r = (np.arange(self.height) + 0.5) * self.resolution
        C, R = np.meshgrid(c, r)
        cy, sy = math.cos(self.origin_yaw), math.sin(self.origin_yaw)
        return self.origin_x + cy * C - sy * R, self.origin_y + sy * C + cy * R

    def world_to_cell(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """(row, col) integer indices of map points (may be outside the grid)."""
        dx = np.asarray(x, dtype=float) - self.origin_x
        dy = np.asarray(y, dtype=float) - self.origin_y
        cy, sy = math.cos(self.origin_yaw), math.sin(self.origin_yaw)
        u, v = cy * dx + sy * dy, -sy * dx + cy * dy
        return (np.floor(v / self.resolution).astype(int), np.floor(u / self.resolution).astype(int))

    def cell_to_world(self, row, col) -> tuple[np.ndarray, np.ndarray]:
        u = (np.asarray(col, dtype=float) + 0.5) * self.resolution
        v = (np.asarray(row, dtype=float) + 0.5) * self.resolution
        cy, sy = math.cos(self.origin_yaw), math.sin(self.origin_yaw)
        return self.origin_x + cy * u - sy * v, self.origin_y + sy * u + cy * v

    def inside(self, row, col) -> np.ndarray:
        row, col = np.asarray(row), np.asarray(col)
        return (row >= 0) & (row < self.height) & (col >= 0) & (col < self.width)


@dataclass
class OccupancyGrid:
    """An occupancy grid as nav_msgs/OccupancyGrid: int8 (height, width), -1 / 0 / 100."""

    spec: GridSpec
    data: np.ndarray

    def __post_init__(self) -> None:
        self.data = np.asarray(self.data)
        if self.data.ndim == 1:
            if self.data.size != self.spec.width * self.spec.height:
                raise VopError(f"occupancy data has {self.data.size} cells, grid is "
                               f"{self.spec.width}x{self.spec.height}")
            self.data = self.data.reshape(self.spec.shape)
        if self.data.shape != self.spec.shape:
            raise VopError(f"occupancy data shape {self.data.shape} != grid {self.spec.shape}")

    def free_mask(self, inflate_m: float = 0.0, free_below: int = 1) -> np.ndarray:
        """Cells known free (value in [0, free_below)); with ``inflate_m``, also at least that far
        from every cell that is not free (the robot's footprint)."""
        free = (self.data >= 0) & (self.data < free_below)
        if inflate_m > 0:
            from scipy.ndimage import distance_transform_edt

            dist = distance_transform_edt(free) * self.spec.resolution
            free = free & (dist > inflate_m)
        return free

    @classmethod
    def all_free(cls, spec: GridSpec) -> "OccupancyGrid":
        return cls(spec, np.zeros(spec.shape, dtype=np.int8))


@dataclass
class QueryBelief:
    """What the far guess believes about one blob being one query (sos_msgs/QueryBelief).

    ``yaw_bins_deg`` / ``yaw_belief``: map-frame yaw of the object's +x axis and its belief;
    when empty, ``yaw_deg`` alone is used.
    """

    query: str
    ep: float
    yaw_deg: float = 0.0
    yaw_bins_deg: np.ndarray = field(default_factory=lambda: np.zeros(0))
    yaw_belief: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def yaw_distribution(self, mode: str = "expected", min_weight: float = 1e-3):
        """(yaws_deg, weights) to average the rotated VOP over."""
        bins = np.asarray(self.yaw_bins_deg, dtype=float).ravel()
        bel = np.asarray(self.yaw_belief, dtype=float).ravel()
        if mode == "mode" or bins.size == 0 or bel.size != bins.size or bel.sum() <= 0:
            return np.array([float(self.yaw_deg)]), np.array([1.0])
        if mode != "expected":
            raise VopError(f"pose mode must be 'expected' or 'mode', got '{mode}'")
        w = bel / bel.sum()
        keep = w >= min_weight
        return bins[keep], w[keep] / w[keep].sum()


@dataclass
class Blob:
    """A floor object to inspect: map position and beliefs per query (ExistenceBelief)."""

    id: int
    x: float
    y: float
    beliefs: list[QueryBelief]
    sigma_m: float = 0.0        # position uncertainty (1-sigma per axis) of (x, y)

    def belief(self, query: str) -> QueryBelief:
        for b in self.beliefs:
            if b.query == query:
                return b
        raise KeyError(query)


def _window(spec: GridSpec, x: float, y: float, r: float):
    """Row and column slices of the cells within ``r`` of (x, y) (all cells for a rotated map)."""
    if spec.origin_yaw != 0.0:
        return slice(0, spec.height), slice(0, spec.width)
    res = spec.resolution
    c0 = max(0, int(math.floor((x - r - spec.origin_x) / res)))
    c1 = min(spec.width, int(math.ceil((x + r - spec.origin_x) / res)) + 1)
    r0 = max(0, int(math.floor((y - r - spec.origin_y) / res)))
    r1 = min(spec.height, int(math.ceil((y + r - spec.origin_y) / res)) + 1)
    return slice(r0, max(r0, r1)), slice(c0, max(c0, c1))


def rotated_vop_on_grid(vop: Vop, spec: GridSpec, x: float, y: float, yaws_deg, weights=None):
    """VOP of an object at (x, y) with yaw(s) ``yaws_deg`` on the grid, averaged over yaws.

    Only the window within the VOP's outer radius is evaluated; the rest is 0.
    """
    rows, cols = _window(spec, x, y, vop.r_max)
    out = np.zeros(spec.shape)
    if rows.stop <= rows.start or cols.stop <= cols.start:
        return out
    X, Y = spec.cell_centres()
    dx, dy = X[rows, cols] - x, Y[rows, cols] - y
    dist = np.hypot(dx, dy)
    bearing = np.degrees(np.arctan2(dy, dx))
    yaws = np.atleast_1d(np.asarray(yaws_deg, dtype=float))
    w = np.full(yaws.shape, 1.0 / len(yaws)) if weights is None else np.asarray(weights, float)
    win = out[rows, cols]
    for yaw, wk in zip(yaws, w):
        win += wk * vop.value(bearing - yaw, dist)
    return out


def query_potentials(blob: Blob, vops: dict[str, Vop], spec: GridSpec, queries=None,
                     pose_mode: str = "expected", position_sigma_m: float = 0.0) -> dict[str, np.ndarray]:
    """Unweighted rotated VOP of each query on the grid (the ``p(E|v)`` of 001 eq. 6).

    With a position uncertainty (the larger of ``blob.sigma_m`` and ``position_sigma_m``) the
    VOP is the expected one over where the object may really be: the rotated VOP convolved
    with that Gaussian. Near the object this matters most: at the inner ring a blob 20 cm off
    towards the robot is below the image's lower edge.
    """
    out = {}
    s = float(blob.sigma_m)
    sigma = max(s if math.isfinite(s) else 0.0, float(position_sigma_m))   # NaN: no estimate
    for b in blob.beliefs:
        if queries is not None and b.query not in queries:
            continue
        if b.query not in vops:
            raise VopError(f"no VOP for query class '{b.query}' (blob {blob.id}); "
                           f"have: {', '.join(sorted(vops)) or 'none'}")
        yaws, w = b.yaw_distribution(pose_mode)
        pot = rotated_vop_on_grid(vops[b.query], spec, blob.x, blob.y, yaws, w)
        if sigma > 0.5 * spec.resolution:
            from scipy.ndimage import gaussian_filter
            pot = gaussian_filter(pot, sigma / spec.resolution, mode="constant", truncate=3.0)
        out[b.query] = pot
    return out


def cvop(blob: Blob, vops: dict[str, Vop], occupancy: OccupancyGrid, queries=None,
         pose_mode: str = "expected", inflate_m: float = 0.0,
         per_query: dict[str, np.ndarray] | None = None) -> np.ndarray:
    """The CVOP of ``blob`` (001 eq. 5) on ``occupancy``'s grid; 0 where not free.

    ``queries`` restricts the minimum to those queries (the set S_q^v); default all beliefs.
    """
    if per_query is None:
        per_query = query_potentials(blob, vops, occupancy.spec, queries, pose_mode,
                                     blob.sigma_m)
    if not per_query:
        raise VopError(f"blob {blob.id} has no query beliefs to build a CVOP from")
    ep = {b.query: float(np.clip(b.ep, 0.0, 1.0)) for b in blob.beliefs}
    stack = np.stack([ep[q] * v for q, v in per_query.items()])
    out = stack.min(axis=0)
    out[~occupancy.free_mask(inflate_m)] = 0.0
    return out
