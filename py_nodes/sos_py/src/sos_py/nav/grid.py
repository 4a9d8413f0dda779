"""Occupancy grids as numpy arrays, and the inflated traversability the planner works on.

Conventions follow nav_msgs/OccupancyGrid: ``data[row, col]`` with row along y, -1 unknown,
0 free, 100 occupied; cell (row, col) has its centre at
``origin + ((col + 0.5) * resolution, (row + 0.5) * resolution)``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

UNKNOWN, FREE, OCCUPIED = -1, 0, 100


@dataclass
class Grid:
    data: np.ndarray          # int8 (height, width)
    resolution: float         # m per cell
    origin_x: float = 0.0     # m, world position of the corner of cell (0, 0)
    origin_y: float = 0.0

    def __post_init__(self):
        self.data = np.asarray(self.data, dtype=np.int8)
        if self.data.ndim != 2:
            raise ValueError(f"grid data must be 2-D, got shape {self.data.shape}")
        if not self.resolution > 0:
            raise ValueError(f"grid resolution must be > 0, got {self.resolution}")

    @classmethod
    def from_flat(cls, data, width: int, height: int, resolution: float, origin_x: float,
                  origin_y: float) -> "Grid":
        """From an OccupancyGrid's flat row-major data (what the ROS adapter has)."""
        arr = np.asarray(data, dtype=np.int8)
        if arr.size != width * height:
            raise ValueError(f"grid has {arr.size} cells, expected {width} x {height}")
        return cls(arr.reshape(height, width), float(resolution), float(origin_x), float(origin_y))

    @property
    def shape(self) -> tuple[int, int]:
        return self.data.shape

    def to_cell(self, x: float, y: float) -> tuple[int, int]:
        """(row, col) of the cell holding world point (x, y); may be outside the grid."""
        return (int(np.floor((y - self.origin_y) / self.resolution)),
                int(np.floor((x - self.origin_x) / self.resolution)))

    def to_world(self, rc) -> np.ndarray:
        """World (x, y) of cell centres for an (N, 2) array of (row, col)."""
        rc = np.asarray(rc, dtype=float).reshape(-1, 2)
        return np.stack([self.origin_x + (rc[:, 1] + 0.5) * self.resolution,
                         self.origin_y + (rc[:, 0] + 0.5) * self.resolution], axis=1)

    def inside(self, rc) -> bool:
        r, c = rc
        return 0 <= r < self.data.shape[0] and 0 <= c < self.data.shape[1]

    def cells_within(self, x: float, y: float, radius: float) -> np.ndarray:
        """Boolean mask of the cells whose centre lies within ``radius`` of (x, y)."""
        h, w = self.data.shape
        xs = self.origin_x + (np.arange(w) + 0.5) * self.resolution
        ys = self.origin_y + (np.arange(h) + 0.5) * self.resolution
        return (xs[None, :] - x) ** 2 + (ys[:, None] - y) ** 2 <= radius ** 2

    def with_free_disc(self, x: float, y: float, radius: float) -> "Grid":
        """A copy where the unknown cells under a disc (the robot's footprint) are free: the
        camera cannot see the floor below and just ahead of the base, but the base stands there."""
        d = self.data.copy()
        m = self.cells_within(x, y, radius) & (d == UNKNOWN)
        d[m] = FREE
        return Grid(d, self.resolution, self.origin_x, self.origin_y)


def known_window(grid: Grid, points, margin: float) -> Grid:
    """The part of ``grid`` that holds every known cell and ``points`` (world x, y), plus
    ``margin`` m, clipped to the grid. The mapper's grid covers the whole area the robot may go
    (fixed bounds); planning on the seen part with a margin of unknown is as good and faster."""
    known = grid.data != UNKNOWN
    rows, cols = np.nonzero(known.any(axis=1))[0], np.nonzero(known.any(axis=0))[0]
    rc = [grid.to_cell(x, y) for x, y in points]
    r_all = list(rows[[0, -1]]) if len(rows) else []
    c_all = list(cols[[0, -1]]) if len(cols) else []
    r_all += [r for r, _ in rc]
    c_all += [c for _, c in rc]
    if not r_all:
        return grid
    m = int(np.ceil(margin / grid.resolution))
    h, w = grid.shape
    r0, r1 = max(0, min(r_all) - m), min(h, max(r_all) + m + 1)
    c0, c1 = max(0, min(c_all) - m), min(w, max(c_all) + m + 1)
    if r0 >= r1 or c0 >= c1:
        return grid
    return Grid(grid.data[r0:r1, c0:c1], grid.resolution,
                grid.origin_x + c0 * grid.resolution, grid.origin_y + r0 * grid.resolution)


def obstacle_distance(grid: Grid) -> np.ndarray:
    """Distance (m) from each cell centre to the nearest occupied cell (inf if none)."""
    occ = grid.data == OCCUPIED
    if not occ.any():
        return np.full(grid.shape, np.inf)
    return ndimage.distance_transform_edt(~occ) * grid.resolution


def traversal_costs(grid: Grid, robot_radius: float, inflation_radius: float,
                    unknown_cost: float = 2.0, clearance_weight: float = 4.0,
                    dist: np.ndarray | None = None) -> np.ndarray:
    """Per-cell cost for the shortest-path search: inf within ``robot_radius`` of an obstacle
    (the base would touch it), 1 in open free space, growing towards obstacles up to
    ``inflation_radius`` so that paths keep clear of walls, ``unknown_cost`` in unknown cells
    (exploring through them is allowed but dearer)."""
    if dist is None:
        dist = obstacle_distance(grid)
    cost = np.ones(grid.shape)
    cost[grid.data == UNKNOWN] = unknown_cost
    band = (dist > robot_radius) & (dist < inflation_radius)
    if inflation_radius > robot_radius:
        frac = (inflation_radius - dist[band]) / (inflation_radius - robot_radius)
        cost[band] += clearance_weight * frac ** 2
    cost[dist <= robot_radius] = np.inf
    return cost
