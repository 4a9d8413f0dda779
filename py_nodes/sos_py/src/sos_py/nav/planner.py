"""Global paths on the inflated grid with scikit-image's minimum-cost-path routine (MCP).

MCP_Geometric is Dijkstra on the 8-connected grid with edge costs = mean cell cost x step
length, so with unit costs its cumulative cost is the Euclidean path length in cells.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import numpy as np
from scipy import ndimage
from skimage.graph import MCP_Geometric

from sos_py.common.params import Param, params_dataclass

from .grid import FREE, OCCUPIED, Grid, obstacle_distance, traversal_costs


class NavStatus(str, Enum):
    """Outcome of a navigation request; the action server puts the name in its result text."""
    SUCCEEDED = "SUCCEEDED"
    GOAL_IN_OBSTACLE = "GOAL_IN_OBSTACLE"    # goal cell occupied or within the robot radius of it
    GOAL_OUTSIDE_MAP = "GOAL_OUTSIDE_MAP"    # goal beyond the grid's bounds
    START_OUTSIDE_MAP = "START_OUTSIDE_MAP"  # the robot is not on the grid
    NO_PATH = "NO_PATH"                      # obstacles separate start and goal
    TIMEOUT = "TIMEOUT"                      # goal not reached within the time limit
    STUCK = "STUCK"                          # commanded to move but not moving
    NO_MAP = "NO_MAP"                        # no grid or no pose yet
    PREEMPTED = "PREEMPTED"                  # cancelled or replaced by a new goal
    INVALID_GOAL = "INVALID_GOAL"            # NaN coordinates, bad frame
    ACTIVE = "ACTIVE"                        # still going (not a final result)


PLAN_SPEC = [
    Param("robot_radius", 0.177, "robot radius (catkin_ws_config/robot.yaml base_radius)", 0.01, 2.0, unit="m"),
    Param("safety_margin", 0.05, "added to robot.base_radius: cells closer are untraversable", 0.0, 0.2, unit="m"),
    Param("inflation_radius", 0.55, "paths pay extra cost closer than this to obstacles", unit="m"),
    Param("unknown_cost", 2.0, "cost factor of unknown cells (1 = as free)", 1.0, None),
    Param("clearance_weight", 4.0, "extra cost at the edge of the untraversable zone"),
    Param("goal_shift", 0.1, "a goal just inside the untraversable zone moves to the nearest free cell clear "
          "of it this close, like move_base's default_tolerance (0: refuse)", unit="m"),
]


@params_dataclass(PLAN_SPEC, error=ValueError, what="navigation parameter plan/")
class PlanParams:
    """Global planner parameters: one field per ``PLAN_SPEC`` entry."""

    @property
    def lethal_radius(self) -> float:
        return self.robot_radius + self.safety_margin


@dataclass
class Plan:
    status: NavStatus
    path: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  # (N, 2) world x, y
    length: float = float("inf")     # m, polyline length
    message: str = ""

    @property
    def ok(self) -> bool:
        return self.status == NavStatus.SUCCEEDED


def _start_escape(costs: np.ndarray, grid: Grid, start_rc, radius: float) -> None:
    """Let the robot leave the lethal zone it stands in (noise or a late-seen obstacle):
    cells under its own footprint become passable unless they are themselves occupied."""
    if np.isfinite(costs[start_rc]):
        return
    x, y = grid.to_world([start_rc])[0]
    disc = grid.cells_within(x, y, radius) & (grid.data != OCCUPIED) & ~np.isfinite(costs)
    costs[disc] = 10.0


def _enclosed_unknown(costs: np.ndarray, grid: Grid, g_rc) -> bool:
    """Whether the goal's traversable region holds no seen free cell: the camera never sees the
    inside of a box, so its interior is unknown space walled in by occupied cells."""
    if not np.isfinite(costs[g_rc]):
        return False
    labels, _ = ndimage.label(np.isfinite(costs), structure=np.ones((3, 3), bool))
    region = labels == labels[g_rc]
    return not np.any(grid.data[region] == FREE) and region.sum() < 0.25 * region.size


def polyline_length(path: np.ndarray) -> float:
    path = np.asarray(path, dtype=float).reshape(-1, 2)
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()) if len(path) > 1 else 0.0


def plan_path(grid: Grid, start, goal, params: PlanParams = PlanParams(),
              dist: np.ndarray | None = None) -> Plan:
    """Cheapest path from ``start`` (x, y) to ``goal`` (x, y) in world metres."""
    if not (np.all(np.isfinite(start)) and np.all(np.isfinite(goal))):
        return Plan(NavStatus.INVALID_GOAL, message="start or goal is not finite")
    s_rc, g_rc = grid.to_cell(*start), grid.to_cell(*goal)
    if not grid.inside(g_rc):
        return Plan(NavStatus.GOAL_OUTSIDE_MAP,
                    message=f"goal ({goal[0]:.2f}, {goal[1]:.2f}) is outside the map")
    if not grid.inside(s_rc):
        return Plan(NavStatus.START_OUTSIDE_MAP,
                    message=f"robot ({start[0]:.2f}, {start[1]:.2f}) is outside the map")
    if dist is None:
        dist = obstacle_distance(grid)
    def lethal(rc) -> bool:
        return grid.data[rc] == OCCUPIED or dist[rc] <= params.lethal_radius

    moved = 0.0
    if lethal(g_rc):
        # an obstacle mapped after the goal was chosen (a small object's footprint grows as
        # frames come in) often leaves it a few cm inside the lethal zone: go just beside it
        alt = _clear_cell_near(grid, dist, g_rc, params)
        if alt is not None:
            moved = float(np.hypot(*(np.subtract(alt, g_rc)))) * grid.resolution
            g_rc = alt
            goal = tuple(grid.to_world([alt])[0])
    if lethal(g_rc):
        return Plan(NavStatus.GOAL_IN_OBSTACLE,
                    message=f"goal ({goal[0]:.2f}, {goal[1]:.2f}) is {dist[g_rc]:.2f} m from an "
                            f"obstacle, closer than the robot radius + margin "
                            f"{params.lethal_radius:.2f} m")
    costs = traversal_costs(grid, params.lethal_radius, params.inflation_radius,
                            params.unknown_cost, params.clearance_weight, dist)
    _start_escape(costs, grid, s_rc, params.lethal_radius)
    mcp = MCP_Geometric(costs, fully_connected=True)
    cum, _ = mcp.find_costs([s_rc], [g_rc])
    if not np.isfinite(cum[g_rc]):
        if _enclosed_unknown(costs, grid, g_rc):
            return Plan(NavStatus.GOAL_IN_OBSTACLE,
                        message=f"goal ({goal[0]:.2f}, {goal[1]:.2f}) lies in unseen space enclosed "
                                f"by obstacles (the inside of an obstacle)")
        return Plan(NavStatus.NO_PATH, message=f"no collision-free path to ({goal[0]:.2f}, "
                                               f"{goal[1]:.2f})")
    cells = np.array(mcp.traceback(g_rc))
    pts = grid.to_world(cells)
    pts[0] = start
    pts[-1] = goal
    return Plan(NavStatus.SUCCEEDED, pts, polyline_length(pts),
                f"ok (goal moved {moved:.2f} m out of the lethal zone)" if moved else "ok")


def _clear_cell_near(grid: Grid, dist: np.ndarray, g_rc, params: PlanParams):
    """The free cell clear of the lethal zone nearest to ``g_rc`` within ``params.goal_shift``."""
    k = int(params.goal_shift / grid.resolution)
    if k < 1:
        return None
    r0, c0 = g_rc
    rows = slice(max(0, r0 - k), min(grid.shape[0], r0 + k + 1))
    cols = slice(max(0, c0 - k), min(grid.shape[1], c0 + k + 1))
    rr, cc = np.mgrid[rows, cols]
    d = np.hypot(rr - r0, cc - c0)
    # only cells seen free: unknown cells beyond a wall are far from any mapped obstacle too, and
    # a goal by the wall once moved through it, out of the room
    ok = (d <= k + 1e-9) & (dist[rows, cols] > params.lethal_radius) & (grid.data[rows, cols] == FREE)
    if not ok.any():
        return None
    i = np.argmin(np.where(ok, d, np.inf))
    return int(rr.flat[i]), int(cc.flat[i])


def distance_field(grid: Grid, start, robot_radius: float = 0.227,
                   allow_unknown: bool = True) -> np.ndarray:
    """Shortest collision-free path length (m) from ``start`` (x, y) to every cell (inf where
    unreachable). One Dijkstra run serves many goals (frontiers, viewpoints)."""
    s_rc = grid.to_cell(*start)
    if not grid.inside(s_rc):
        return np.full(grid.shape, np.inf)
    dist = obstacle_distance(grid)
    costs = np.ones(grid.shape)
    costs[dist <= robot_radius] = np.inf
    if not allow_unknown:
        costs[grid.data < 0] = np.inf
    _start_escape(costs, grid, s_rc, robot_radius)
    cum, _ = MCP_Geometric(costs, fully_connected=True).find_costs([s_rc])
    return cum * grid.resolution


def path_length(grid: Grid, start, goal, robot_radius: float = 0.227,
                allow_unknown: bool = True) -> float:
    """Length (m) of the shortest collision-free path between two world points on the grid,
    inf when there is none or either is off the grid; what the planner and mission charge
    for travel between viewpoints."""
    g_rc = grid.to_cell(*goal)
    if not grid.inside(g_rc):
        return float("inf")
    return float(distance_field(grid, start, robot_radius, allow_unknown)[g_rc])
