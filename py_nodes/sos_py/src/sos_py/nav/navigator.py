"""ROS-free navigation loop: plan on the latest grid, follow with pure pursuit, replan when the
grid changes, and end with a clear status (see ``NavStatus``). The rospy action server
(nodes/navigator) and the benchmarks drive the same class."""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from sos_py.common.params import Param, params_dataclass

from .follower import FollowerParams, PurePursuit
from .grid import Grid, known_window, obstacle_distance
from .planner import NavStatus, Plan, PlanParams, plan_path


def _build(kls, d: dict, where: str):
    """A params dataclass from a mapping, casting to the defaults' types; unknown keys raise."""
    defaults = kls()
    names = {f.name for f in fields(kls)} - {"plan", "follow"}
    bad = sorted(set(d) - names)
    if bad:
        raise ValueError(f"unknown navigation parameter(s): {', '.join(where + b for b in bad)}")
    try:
        return kls(**{k: type(getattr(defaults, k))(v) for k, v in d.items()})
    except (TypeError, ValueError) as e:
        raise ValueError(f"bad navigation parameter value in {where or 'navigation'}: {e}") from e


NAV_SPEC = [
    Param("replan_period", 2.0, "replan on a new grid at least this often, even if the path is clear", 0.5, 10.0, unit="s"),
    Param("timeout", 120.0, "per goal; then the goal aborts with TIMEOUT", unit="s"),
    Param("stuck_time", 10.0, "no progress for this long while active -> STUCK", unit="s"),
    Param("stuck_distance", 0.05, "displacement that counts as progress", unit="m"),
    Param("stuck_yaw", 0.3, "rotation that counts as progress", unit="rad"),
    Param("max_plan_failures", 3, "consecutive failed replans (on new grids) before NO_PATH"),
    Param("detour_factor", 2.0, "NO_PATH after driving more than this x the goal's straight distance ..."),
    Param("detour_m", 3.0, "... plus this (a goal behind an unmapped wall looks reachable); 0 factor: off", unit="m"),
    Param("check_period", 0.5, "check the path against a new grid at most this often", unit="s"),
    Param("window_margin", 1.0, "unknown kept around the seen part of the grid", unit="m"),
]
IN_NAV_YAML = ("replan_period", "timeout", "stuck_time", "stuck_distance", "stuck_yaw", "max_plan_failures",
               "detour_factor", "detour_m")     # the others keep their defaults unless set


@params_dataclass(NAV_SPEC, error=ValueError, what="navigation parameter")
class NavigatorParams:
    """Navigation loop parameters: one field per ``NAV_SPEC`` entry, plus the planner's and the
    follower's."""

    plan: PlanParams = field(default_factory=PlanParams)
    follow: FollowerParams = field(default_factory=FollowerParams)

    @classmethod
    def from_dict(cls, nav: dict, robot: dict | None = None) -> "NavigatorParams":
        """From nav.yaml's ``navigation`` mapping and robot.yaml's ``robot`` mapping; unknown
        keys raise so that a typo does not pass silently."""
        nav = dict(nav or {})
        plan_d, follow_d = dict(nav.pop("plan", {}) or {}), dict(nav.pop("follow", {}) or {})
        if robot:
            plan_d.setdefault("robot_radius", float(robot["base_radius"]))
            follow_d.setdefault("max_linear", min(float(robot["max_linear_speed"]),
                                                  FollowerParams.max_linear))
            follow_d.setdefault("max_angular", min(float(robot["max_angular_speed"]),
                                                   FollowerParams.max_angular))
        params = cls(plan=_build(PlanParams, plan_d, "plan/"),
                     follow=_build(FollowerParams, follow_d, "follow/"))
        top = _build(cls, nav, "")
        for f in fields(cls):
            if f.name not in ("plan", "follow"):
                setattr(params, f.name, getattr(top, f.name))
        if params.follow.goal_tolerance <= 0 or params.plan.robot_radius <= 0:
            raise ValueError("goal_tolerance and robot_radius must be > 0")
        return params


@dataclass
class StepResult:
    v: float
    w: float
    status: NavStatus
    message: str = ""


class Navigator:
    def __init__(self, params: NavigatorParams = NavigatorParams()):
        self.p = params
        self.grid: Grid | None = None
        self._grid_version = 0
        self._planned_version = -1
        self._window: tuple[Grid, np.ndarray] | None = None  # planning window and its distances
        self._t_check = -math.inf
        self.status = NavStatus.SUCCEEDED
        self.message = ""
        self.plan: Plan | None = None
        self.follower: PurePursuit | None = None
        self.goal: np.ndarray | None = None
        self.goal_yaw: float | None = None
        self.replans = 0
        self.travelled = 0.0

    # -- inputs ----------------------------------------------------------------------------
    def set_grid(self, grid: Grid) -> None:
        self.grid = grid
        self._grid_version += 1
        self._window = None

    @property
    def active(self) -> bool:
        return self.status == NavStatus.ACTIVE

    def start(self, goal_xy, goal_yaw: float | None, pose, t: float) -> NavStatus:
        """Begin a new goal from ``pose`` (x, y, yaw) at time ``t``; returns ACTIVE or a failure."""
        self.goal = np.asarray(goal_xy, dtype=float).reshape(2)
        self.goal_yaw = None if goal_yaw is None or not math.isfinite(goal_yaw) else float(goal_yaw)
        self.t_start = t
        self._max_travel = (self.p.detour_factor * math.hypot(self.goal[0] - pose[0], self.goal[1] - pose[1])
                            + self.p.detour_m) if self.p.detour_factor > 0 else math.inf
        self._ref = (t, pose[0], pose[1], pose[2])
        self._last_pose = pose
        self._failures = 0
        self.replans = 0
        self.travelled = 0.0
        self.follower = None
        if not np.all(np.isfinite(self.goal)):
            return self._finish(NavStatus.INVALID_GOAL, "goal coordinates are not finite")
        if self.grid is None:
            return self._finish(NavStatus.NO_MAP, "no map received yet")
        plan = self._plan(pose)
        if not plan.ok:
            return self._finish(plan.status, plan.message)
        self.status, self.message = NavStatus.ACTIVE, "following a %.2f m path" % plan.length
        return self.status

    def cancel(self, why: str = "cancelled") -> None:
        if self.active:
            self._finish(NavStatus.PREEMPTED, why)

    # -- loop ------------------------------------------------------------------------------
    def step(self, pose, t: float, dt: float) -> StepResult:
        """One control period: (v, w) to send and the status after it."""
        if not self.active:
            return StepResult(0.0, 0.0, self.status, self.message)
        x, y, yaw = pose
        self.travelled += math.hypot(x - self._last_pose[0], y - self._last_pose[1])
        self._last_pose = pose
        if t - self.t_start > self.p.timeout:
            return self._stop(NavStatus.TIMEOUT, f"goal not reached within {self.p.timeout:.0f} s")
        if self.travelled > self._max_travel:
            return self._stop(NavStatus.NO_PATH, f"no way found: {self.travelled:.1f} m driven, "
                                                 f"{self._max_travel:.1f} m allowed for this goal")
        t0, x0, y0, yaw0 = self._ref
        if math.hypot(x - x0, y - y0) > self.p.stuck_distance or abs(yaw - yaw0) > self.p.stuck_yaw:
            self._ref = (t, x, y, yaw)
        elif t - t0 > self.p.stuck_time:
            return self._stop(NavStatus.STUCK, f"no progress for {self.p.stuck_time:.0f} s at "
                                               f"({x:.2f}, {y:.2f})")
        if self._grid_version != self._planned_version and not self.follower.position_reached:
            due = t - self._t_plan >= self.p.replan_period
            check = t - self._t_check >= self.p.check_period
            if check:
                self._t_check = t
            if due or (check and self._blocked(x, y)):
                plan = self._plan(pose, t)
                if not plan.ok:
                    self._failures += 1
                    if self._failures >= self.p.max_plan_failures or plan.status in (
                            NavStatus.GOAL_IN_OBSTACLE, NavStatus.GOAL_OUTSIDE_MAP):
                        return self._stop(plan.status, plan.message)
                    return StepResult(0.0, 0.0, NavStatus.ACTIVE, "replanning: " + plan.message)
                self._failures = 0
                self.replans += 1
        v, w, done = self.follower.command(x, y, yaw, dt)
        if done:
            d = math.hypot(self.goal[0] - x, self.goal[1] - y)
            return self._stop(NavStatus.SUCCEEDED, f"reached the goal within {d:.3f} m")
        return StepResult(v, w, NavStatus.ACTIVE, self.message)

    # -- internals -------------------------------------------------------------------------
    def _planning_window(self, pose) -> tuple[Grid, np.ndarray]:
        if self._window is None:
            g = known_window(self.grid, [pose[:2], self.goal], self.p.window_margin)
            g = g.with_free_disc(pose[0], pose[1], self.p.plan.robot_radius)
            self._window = (g, obstacle_distance(g))
        return self._window

    def _plan(self, pose, t: float | None = None) -> Plan:
        if not self.grid.inside(self.grid.to_cell(*self.goal)):  # judged on the whole map
            return plan_path(self.grid, pose[:2], self.goal, self.p.plan, np.zeros(self.grid.shape))
        grid, dist = self._planning_window(pose)
        plan = plan_path(grid, pose[:2], self.goal, self.p.plan, dist)
        self._planned_version = self._grid_version
        self._t_plan = self.t_start if t is None else t
        if plan.ok:
            self.plan = plan
            if self.follower is None:
                self.follower = PurePursuit(plan.path, self.p.follow, self.goal_yaw)
            else:
                self.follower.reset_path(plan.path)
        return plan

    def _blocked(self, x: float, y: float) -> bool:
        """Whether the path ahead now crosses the lethal zone (ignoring the robot's own spot)."""
        path = self.follower.remaining(x, y)
        grid, dist = self._planning_window((x, y, 0.0))
        for px, py in path:
            if math.hypot(px - x, py - y) < self.p.plan.lethal_radius:
                continue
            rc = grid.to_cell(px, py)
            if grid.inside(rc) and dist[rc] <= self.p.plan.lethal_radius:
                return True
        return False

    def _finish(self, status: NavStatus, message: str) -> NavStatus:
        self.status, self.message = status, message
        return status

    def _stop(self, status: NavStatus, message: str) -> StepResult:
        self._finish(status, message)
        return StepResult(0.0, 0.0, status, message)
