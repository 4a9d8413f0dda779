"""Closest-frontier exploration as a goal generator: where to stand to look at the next frontier.

The Kinect on its mast cannot see the floor closer than about 0.65 m (tilt 10 degrees, 43
degree vertical field), so driving onto a frontier cell does not reveal what lies beyond it.
The goal is therefore a view pose ``view_distance`` before the frontier, facing it. A frontier
is blacklisted once the robot has tried to view it, so one that cannot be seen (behind a low
obstacle, under furniture) is not chosen again.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sos_py.common.params import Param

from .frontier import Frontier, FrontierParams, closest_frontier
from .grid import Grid, obstacle_distance


@dataclass
class ExploreGoal:
    x: float
    y: float
    yaw: float
    frontier: Frontier


VIEW_DISTANCE = Param("view_distance", 1.0, "look at a frontier from this far (the camera is blind "
                      "below ~0.65 m)", 0.0, 5.0, unit="m")


@dataclass
class Explorer:
    params: FrontierParams = field(default_factory=FrontierParams)
    view_distance: float = VIEW_DISTANCE.default   # m, stand this far before the frontier
    footprint_radius: float = 0.177  # m, cells the base has stood on are free
    visited: list = field(default_factory=list)

    def mark_visited(self, x: float, y: float) -> None:
        if not self.visited or math.hypot(x - self.visited[-1][0], y - self.visited[-1][1]) > 0.1:
            self.visited.append((x, y))

    def prepare(self, grid: Grid, pose) -> Grid:
        """The grid with every footprint the robot has stood on (and its current one) free."""
        g = grid.with_free_disc(pose[0], pose[1], self.footprint_radius)
        for x, y in self.visited[-400:]:
            g = g.with_free_disc(x, y, self.footprint_radius)
        return g

    def next_goal(self, grid: Grid, pose) -> tuple[ExploreGoal | None, list[Frontier]]:
        """The view pose for the closest reachable frontier, or None when exploration is done."""
        g = self.prepare(grid, pose)
        best, frontiers = closest_frontier(g, pose[:2], self.params)
        if best is None:
            return None, frontiers
        fx, fy = best.goal
        u = np.array([fx - pose[0], fy - pose[1]])
        n = float(np.hypot(*u))
        u = u / n if n > 1e-6 else np.array([math.cos(pose[2]), math.sin(pose[2])])
        clear = obstacle_distance(g) > self.params.robot_radius
        # first choice: on the line from the robot, view_distance before the frontier; else
        # the cleared cell nearest that distance around the frontier
        for scale in (1.0, 0.8, 1.3, 0.6):
            vx, vy = fx - scale * self.view_distance * u[0], fy - scale * self.view_distance * u[1]
            rc = g.to_cell(vx, vy)
            if g.inside(rc) and clear[rc] and g.data[rc] != 100:
                break
        else:
            rr, cc = np.nonzero(clear & (g.data == 0))
            if len(rr) == 0:
                return None, frontiers
            xy = g.to_world(np.stack([rr, cc], axis=1))
            d = np.abs(np.hypot(xy[:, 0] - fx, xy[:, 1] - fy) - self.view_distance)
            vx, vy = xy[int(np.argmin(d))]
        self.params.blacklist.append((float(fx), float(fy)))
        return ExploreGoal(float(vx), float(vy), math.atan2(fy - vy, fx - vx), best), frontiers
