"""Frontiers of the projected grid and the closest reachable one as the exploration goal.

Yamauchi's frontier-based exploration (ref. [13] of paper 000, used in its section 4.4 once an
object is found): frontier cells are free cells next to unknown ones; 8-connected frontier cells
form a frontier; the robot drives to the closest reachable frontier that is large enough and
not blacklisted (a goal that failed before).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from sos_py.common.params import Param, params_dataclass

from .grid import FREE, UNKNOWN, Grid, obstacle_distance
from .planner import distance_field


@dataclass
class Frontier:
    cells: np.ndarray          # (N, 2) row, col
    centroid: np.ndarray       # world x, y
    goal: np.ndarray           # world x, y: a reachable frontier cell near the centroid
    distance: float = float("inf")  # m, path length from the robot to the goal

    @property
    def size(self) -> int:
        return len(self.cells)


FRONTIER_SPEC = [
    Param("min_size", 8, "smaller frontiers are ignored (noise)", 1, None, unit="cells"),
    Param("robot_radius", 0.227, "radius + margin: goals must be this far from obstacles (the navigator's)", unit="m"),
    Param("blacklist_radius", 1.0, "skip frontier cells this close to a goal already tried (about what the "
          "camera sees of a frontier from view_distance)", unit="m"),
    Param("min_distance", 0.0, "skip frontiers closer than this", unit="m"),
]


@params_dataclass(FRONTIER_SPEC, error=ValueError, what="exploration parameter")
class FrontierParams:
    """Frontier selection parameters: one field per ``FRONTIER_SPEC`` entry."""

    blacklist: list = field(default_factory=list)   # [(x, y), ...]


def frontier_mask(grid: Grid) -> np.ndarray:
    """Free cells with an unknown 4-neighbour."""
    unknown = grid.data == UNKNOWN
    near_unknown = ndimage.binary_dilation(unknown, structure=ndimage.generate_binary_structure(2, 1))
    return (grid.data == FREE) & near_unknown


def find_frontiers(grid: Grid, min_size: int = 8) -> list[Frontier]:
    """Frontier clusters (8-connected) of at least ``min_size`` cells, goal not yet chosen."""
    labels, n = ndimage.label(frontier_mask(grid), structure=np.ones((3, 3), bool))
    out = []
    for k, sl in enumerate(ndimage.find_objects(labels), start=1):
        if sl is None:
            continue
        rr, cc = np.nonzero(labels[sl] == k)
        if len(rr) < min_size:
            continue
        cells = np.stack([rr + sl[0].start, cc + sl[1].start], axis=1)
        centroid = grid.to_world(cells).mean(axis=0)
        out.append(Frontier(cells, centroid, centroid.copy()))
    return out


def closest_frontier(grid: Grid, robot_xy, params: FrontierParams = FrontierParams()
                     ) -> tuple[Frontier | None, list[Frontier]]:
    """The closest reachable frontier (by path length on the grid) and all candidates with
    their distances. Returns (None, frontiers) when none is reachable: exploration is done."""
    frontiers = find_frontiers(grid, params.min_size)
    if not frontiers:
        return None, []
    reach = distance_field(grid, robot_xy, params.robot_radius, allow_unknown=False)
    clear = obstacle_distance(grid) > params.robot_radius
    black = np.asarray(params.blacklist, dtype=float).reshape(-1, 2)
    best = None
    for f in frontiers:
        xy = grid.to_world(f.cells)
        ok = np.isfinite(reach[f.cells[:, 0], f.cells[:, 1]]) & clear[f.cells[:, 0], f.cells[:, 1]]
        if len(black):
            # only the cells near a goal already tried: one frontier can run around the whole
            # seen area, and dropping all of it for one tried goal ends exploration early
            d_black = np.min(np.hypot(xy[:, None, 0] - black[None, :, 0],
                                      xy[:, None, 1] - black[None, :, 1]), axis=1)
            ok &= d_black >= params.blacklist_radius
        if not ok.any():
            continue
        d = reach[f.cells[:, 0], f.cells[:, 1]]
        # goal: the reachable cell nearest the centroid, so the robot faces the frontier's middle
        cand = np.nonzero(ok)[0]
        j = cand[np.argmin(np.hypot(*(xy[cand] - f.centroid).T))]
        f.goal = xy[j]
        f.distance = float(d[j])
        if f.distance < params.min_distance:
            continue
        if best is None or f.distance < best.distance:
            best = f
    return best, frontiers
