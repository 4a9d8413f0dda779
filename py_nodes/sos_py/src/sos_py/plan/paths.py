"""Control lengths for the decision graph: shortest paths on an occupancy grid, or straight lines.

The planner weighs a control edge by the length the robot drives, which goes around walls and
objects (001 III-F): ``GridPathLengths`` runs scikit-image's geometric minimum-cost-path
(8-connected, diagonal steps cost sqrt(2) cells) once per source point on the free cells of the
grid, after growing the obstacles by the robot radius. The navigation module may supply its own
function with the same signature: points (m, 2) in metres -> (m, m) lengths in metres, inf
where there is no path.
"""
from __future__ import annotations

import math

import numpy as np

from .model import PlanInputError


def euclidean_lengths(points: np.ndarray) -> np.ndarray:
    """Straight-line lengths between all pairs of points (m, 2) -> (m, m)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    return np.hypot(p[:, None, 0] - p[None, :, 0], p[:, None, 1] - p[None, :, 1])


class GridPathLengths:
    """Shortest 8-connected path lengths on an occupancy grid.

    ``grid`` is (height, width) as nav_msgs/OccupancyGrid data: 0..100 occupancy, -1 unknown.
    Cell (row, col) covers x in origin_x + [col, col+1) * resolution, y likewise with row.
    Cells with occupancy >= ``occupied_threshold`` (and unknown ones unless ``unknown_free``)
    are obstacles, grown by ``inflation_radius_m``. A point inside an obstacle, or outside the
    grid, has no path (inf), except that the start of each row is snapped to the nearest free
    cell within ``snap_radius_m`` (a robot or a viewpoint touching an inflated wall).
    """

    def __init__(self, grid: np.ndarray, resolution: float, origin: tuple[float, float] = (0.0, 0.0),
                 occupied_threshold: int = 50, inflation_radius_m: float = 0.0,
                 unknown_free: bool = False, snap_radius_m: float = 0.0) -> None:
        g = np.asarray(grid)
        if g.ndim != 2 or g.size == 0:
            raise PlanInputError(f"occupancy grid must be a non-empty 2-d array, got shape {g.shape}")
        if not (resolution > 0 and math.isfinite(resolution)):
            raise PlanInputError(f"grid resolution must be > 0 m, got {resolution}")
        blocked = g >= occupied_threshold
        if not unknown_free:
            blocked |= g < 0
        if inflation_radius_m > 0 and blocked.any():
            from scipy.ndimage import distance_transform_edt
            dist = distance_transform_edt(~blocked) * resolution
            blocked = dist <= inflation_radius_m
        self.free = ~blocked
        self.resolution = float(resolution)
        self.origin = (float(origin[0]), float(origin[1]))
        self.snap_cells = int(math.ceil(snap_radius_m / resolution)) if snap_radius_m > 0 else 0

    def cell(self, x: float, y: float) -> tuple[int, int] | None:
        r = int(math.floor((y - self.origin[1]) / self.resolution))
        c = int(math.floor((x - self.origin[0]) / self.resolution))
        h, w = self.free.shape
        if not (0 <= r < h and 0 <= c < w):
            return None
        if self.free[r, c]:
            return r, c
        if self.snap_cells:
            k = self.snap_cells
            r0, r1, c0, c1 = max(0, r - k), min(h, r + k + 1), max(0, c - k), min(w, c + k + 1)
            rr, cc = np.nonzero(self.free[r0:r1, c0:c1])
            if len(rr):
                i = int(np.argmin((rr + r0 - r) ** 2 + (cc + c0 - c) ** 2))
                return int(rr[i] + r0), int(cc[i] + c0)
        return None

    def __call__(self, points: np.ndarray) -> np.ndarray:
        from skimage.graph import MCP_Geometric

        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        m = len(pts)
        cells = [self.cell(x, y) for x, y in pts]
        out = np.full((m, m), np.inf)
        if not self.free.any():
            return out
        costs = np.where(self.free, 1.0, np.inf)
        mcp = MCP_Geometric(costs, fully_connected=True)
        for i, ci in enumerate(cells):
            out[i, i] = 0.0
            if ci is None:
                continue
            cum, _ = mcp.find_costs([ci])
            for j, cj in enumerate(cells):
                if j != i and cj is not None:
                    out[i, j] = cum[cj] * self.resolution
        # the cell centres sit up to half a cell from the points: never report less than the line
        return np.maximum(out, euclidean_lengths(pts) * np.isfinite(out))
