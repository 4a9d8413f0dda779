"""Search coverage: the floor the camera has looked at from near enough to find a small object.

The occupancy grid marks the floor free as far as the Kinect's depth reaches (4 m and more),
but a 5 cm object 4.5 m away at the edge of the image is a few pixels and is missed. A search
has covered a cell only once the camera saw it from within ``range_m``, inside its horizontal
field of view and with a line of sight through the grid. Frontier exploration on
``masked(grid)`` (free cells not yet covered count as unknown) then drives to the closest floor
the search has not covered, not only to the closest unmapped space.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .grid import FREE, OCCUPIED, UNKNOWN, Grid


@dataclass
class CoverageParams:
    range_m: float = 3.0            # m, a cell seen from farther than this is not covered
    min_range_m: float = 0.6        # m, the Kinect on its mast does not see the floor closer
    fov_deg: float = 54.0           # the camera's horizontal field of view (57 deg, less a margin)
    min_pose_step_m: float = 0.1    # views closer than this to the last one (and turned less
    min_pose_turn_deg: float = 10.0  # than this) add nothing


class SearchCoverage:
    """Covered floor cells in the frame of the occupancy grid (which may grow; the coverage is
    kept in world coordinates at the grid's resolution)."""

    def __init__(self, params: CoverageParams | None = None):
        self.p = params or CoverageParams()
        self._cells: set[tuple[int, int]] = set()   # (ix, iy) = floor(world / resolution)
        self._res: float | None = None
        self._last = None

    def add_views(self, grid: Grid, poses) -> int:
        """Marks what the camera saw from each (x, y, yaw); returns how many views counted."""
        if grid is None:
            return 0
        if self._res is None:
            self._res = grid.resolution
        n = 0
        for pose in poses:
            x, y, yaw = (float(v) for v in pose[:3])
            if not all(map(math.isfinite, (x, y, yaw))):
                continue
            if self._last is not None:
                lx, ly, lyaw = self._last
                turn = abs((yaw - lyaw + math.pi) % (2 * math.pi) - math.pi)
                if math.hypot(x - lx, y - ly) < self.p.min_pose_step_m and \
                        turn < math.radians(self.p.min_pose_turn_deg):
                    continue
            self._last = (x, y, yaw)
            self._add_view(grid, x, y, yaw)
            n += 1
        return n

    def _add_view(self, grid: Grid, x: float, y: float, yaw: float) -> None:
        res = grid.resolution
        r = self.p.range_m
        h, w = grid.shape
        r0, c0 = grid.to_cell(x, y)
        k = int(math.ceil(r / res)) + 1
        rr, cc = np.mgrid[max(0, r0 - k):min(h, r0 + k + 1), max(0, c0 - k):min(w, c0 + k + 1)]
        if rr.size == 0:
            return
        xy = grid.to_world(np.stack([rr.ravel(), cc.ravel()], 1))
        dx, dy = xy[:, 0] - x, xy[:, 1] - y
        d = np.hypot(dx, dy)
        # the blind zone below the camera was in view on the way here
        blind = xy[(d < self.p.min_range_m) & (grid.data[rr.ravel(), cc.ravel()] != UNKNOWN)]
        bearing = np.abs((np.arctan2(dy, dx) - yaw + np.pi) % (2 * np.pi) - np.pi)
        sel = (d <= r) & (d >= self.p.min_range_m) & (bearing <= math.radians(self.p.fov_deg) / 2)
        rr, cc, d = rr.ravel()[sel], cc.ravel()[sel], d[sel]
        # line of sight: no occupied cell on the ray, sampled at half a cell (the target cell
        # itself may be occupied: an object on the floor is seen)
        n = max(2, int(math.ceil(r / (0.5 * res))))
        t = np.linspace(0.0, 1.0, n, endpoint=False)[1:]
        pr = np.rint(r0 + (rr[:, None] - r0) * t[None, :]).astype(int)
        pc = np.rint(c0 + (cc[:, None] - c0) * t[None, :]).astype(int)
        inside = (pr >= 0) & (pr < h) & (pc >= 0) & (pc < w)
        blocked = np.zeros(pr.shape, bool)
        blocked[inside] = grid.data[pr[inside], pc[inside]] == OCCUPIED
        blocked &= (pr != rr[:, None]) | (pc != cc[:, None])
        seen = ~blocked.any(axis=1) & (grid.data[rr, cc] != UNKNOWN)
        wx = np.vstack([xy[sel][seen], blind])
        for ix, iy in np.floor(wx / res).astype(int):
            self._cells.add((int(ix), int(iy)))

    def covered(self, grid: Grid) -> np.ndarray:
        """Boolean mask on ``grid``: the cells the search has covered."""
        out = np.zeros(grid.shape, bool)
        if not self._cells or self._res is None:
            return out
        ij = np.array(list(self._cells), float)
        xy = (ij + 0.5) * self._res
        c = np.floor((xy[:, 0] - grid.origin_x) / grid.resolution).astype(int)
        r = np.floor((xy[:, 1] - grid.origin_y) / grid.resolution).astype(int)
        ok = (r >= 0) & (r < grid.shape[0]) & (c >= 0) & (c < grid.shape[1])
        out[r[ok], c[ok]] = True
        return out

    def masked(self, grid: Grid) -> Grid:
        """The grid with every free cell the search has not covered marked unknown."""
        data = grid.data.copy()
        data[(data == FREE) & ~self.covered(grid)] = UNKNOWN
        return Grid(data, grid.resolution, grid.origin_x, grid.origin_y)

    def fraction(self, grid: Grid) -> float:
        """Share of the grid's free cells covered."""
        free = grid.data == FREE
        return float((free & self.covered(grid)).sum() / max(1, free.sum()))
