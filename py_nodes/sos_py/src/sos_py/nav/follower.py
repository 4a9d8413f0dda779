"""Pure pursuit path following to (v, w) with velocity and acceleration limits."""
from __future__ import annotations

import math
import numpy as np

from sos_py.common.params import Param, params_dataclass


def wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


FOLLOW_SPEC = [
    Param("lookahead", 0.35, "pure-pursuit look-ahead distance", 0.1, 1.0, unit="m"),
    Param("max_linear", 0.4, "top speed (<= robot.max_linear_speed; below the Kobuki's 0.7 for a camera "
          "that must see)", unit="m/s"),
    Param("max_angular", 1.5, "top turn rate (<= robot.max_angular_speed)", unit="rad/s"),
    Param("max_linear_accel", 0.8, "most linear acceleration", unit="m/s^2"),
    Param("max_angular_accel", 4.0, "most angular acceleration", unit="rad/s^2"),
    Param("rotate_in_place", 0.7, "heading error above which the base turns on the spot", unit="rad"),
    Param("goal_tolerance", 0.05, "position reached in the map frame (odometry drift adds to it)", unit="m"),
    Param("yaw_tolerance", 0.15, "final heading reached (when the goal has an orientation)", unit="rad"),
    Param("slow_down_distance", 0.5, "start braking this far from the goal", unit="m"),
    Param("k_angular", 2.0, "heading gain when turning on the spot", unit="1/s"),
]


@params_dataclass(FOLLOW_SPEC, error=ValueError, what="navigation parameter follow/")
class FollowerParams:
    """Path follower parameters: one field per ``FOLLOW_SPEC`` entry."""


class PurePursuit:
    """Follows one path; ``command(pose, dt)`` returns (v, w, done)."""

    def __init__(self, path: np.ndarray, params: FollowerParams = FollowerParams(),
                 goal_yaw: float | None = None):
        self.p = params
        self.path = np.asarray(path, dtype=float).reshape(-1, 2)
        if len(self.path) == 0:
            raise ValueError("empty path")
        self.goal_yaw = goal_yaw
        self._i = 0  # index of the path vertex closest to the robot, only moves forward
        self._v = 0.0
        self._w = 0.0
        self.position_reached = False

    def reset_path(self, path: np.ndarray) -> None:
        self.path = np.asarray(path, dtype=float).reshape(-1, 2)
        self._i = 0

    def remaining(self, x: float, y: float) -> np.ndarray:
        """The part of the path still ahead of the robot (for collision checks)."""
        return np.vstack([[x, y], self.path[self._i:]])

    def _lookahead_point(self, x: float, y: float) -> np.ndarray:
        pts = self.path
        window = pts[self._i:self._i + 40]
        d = np.hypot(window[:, 0] - x, window[:, 1] - y)
        self._i += int(np.argmin(d))
        for j in range(self._i, len(pts)):
            if math.hypot(pts[j, 0] - x, pts[j, 1] - y) >= self.p.lookahead:
                return pts[j]
        return pts[-1]

    def _limit(self, v: float, w: float, dt: float) -> tuple[float, float]:
        p = self.p
        v = float(np.clip(v, -p.max_linear, p.max_linear))
        w = float(np.clip(w, -p.max_angular, p.max_angular))
        if dt > 0:
            v = float(np.clip(v, self._v - p.max_linear_accel * dt, self._v + p.max_linear_accel * dt))
            w = float(np.clip(w, self._w - p.max_angular_accel * dt, self._w + p.max_angular_accel * dt))
        self._v, self._w = v, w
        return v, w

    def command(self, x: float, y: float, yaw: float, dt: float) -> tuple[float, float, bool]:
        p = self.p
        goal = self.path[-1]
        dist_goal = math.hypot(goal[0] - x, goal[1] - y)
        if self.position_reached or dist_goal <= p.goal_tolerance:
            self.position_reached = True
            if self.goal_yaw is None:
                self._v = self._w = 0.0
                return 0.0, 0.0, True
            err = wrap(self.goal_yaw - yaw)
            if abs(err) <= p.yaw_tolerance:
                self._v = self._w = 0.0
                return 0.0, 0.0, True
            w = math.copysign(max(0.3, min(p.max_angular, p.k_angular * abs(err))), err)
            return (*self._limit(0.0, w, dt), False)
        tx, ty = self._lookahead_point(x, y)
        alpha = wrap(math.atan2(ty - y, tx - x) - yaw)
        if abs(alpha) > p.rotate_in_place:
            return (*self._limit(0.0, p.k_angular * alpha, dt), False)
        ld = max(math.hypot(tx - x, ty - y), 1e-3)
        curvature = 2.0 * math.sin(alpha) / ld
        v = p.max_linear * min(1.0, dist_goal / p.slow_down_distance)
        v = max(v, 0.05)  # creep rather than stall short of the tolerance
        v *= max(0.0, math.cos(alpha))  # slow down in sharp turns
        w = v * curvature
        if abs(w) > p.max_angular:  # keep the curvature, lower the speed
            v *= p.max_angular / abs(w)
            w = math.copysign(p.max_angular, w)
        return (*self._limit(v, w, dt), False)
