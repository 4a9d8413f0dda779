"""Pure functions of the simulated base: differential-drive motion, 2-D contact with walls and
furniture, and the odometry error model.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sos_py.common.config import load_yaml
from sos_py.common.transforms import pose_matrix, wrap_angle  # noqa: F401 - re-exported


@dataclass(frozen=True)
class BaseModel:
    """TurtleBot 2 (Kobuki) limits and size (catkin_ws_config/robot.yaml)."""
    radius: float = 0.177
    max_linear: float = 0.7     # m/s
    max_angular: float = 3.0    # rad/s
    mast_height: float = 0.45   # m, optical centre above the floor
    tilt_deg: float = 10.0      # camera pitch, positive looking down
    camera_x: float = 0.05      # m ahead of the base centre

    @classmethod
    def from_yaml(cls) -> "BaseModel":
        y = load_yaml("robot.yaml")
        r, c = y["robot"], y["camera"]
        return cls(float(r["base_radius"]), float(r["max_linear_speed"]),
                   float(r["max_angular_speed"]), float(c["mast_height"]), float(c["tilt_deg"]),
                   float(c.get("x_offset", 0.0)))


@dataclass(frozen=True)
class OdomNoise:
    """Wheel-odometry error. Scale errors are fixed biases (a wheel diameter is a little off);
    the noise terms are random walks whose variance grows with distance/angle travelled."""
    linear_scale: float = 0.01       # fractional bias of travelled distance
    angular_scale: float = 0.02      # fractional bias of turned angle
    linear_sigma: float = 0.01       # m per sqrt(m) travelled
    angular_sigma: float = 0.01      # rad per sqrt(rad) turned
    yaw_drift: float = 0.002         # rad per m travelled (a slight curve)


def clamp_command(v: float, w: float, max_v: float, max_w: float) -> tuple[float, float]:
    return float(np.clip(v, -max_v, max_v)), float(np.clip(w, -max_w, max_w))


def diff_drive(pose, v: float, w: float, dt: float) -> tuple[float, float, float]:
    """Integrate (x, y, yaw) under constant v (m/s) and w (rad/s) for dt seconds, exactly (arc)."""
    x, y, th = pose
    if abs(w) < 1e-9:
        return x + v * dt * math.cos(th), y + v * dt * math.sin(th), th
    th2 = th + w * dt
    r = v / w
    return (x + r * (math.sin(th2) - math.sin(th)), y - r * (math.cos(th2) - math.cos(th)),
            wrap_angle(th2))


@dataclass(frozen=True)
class Obstacle:
    """An oriented rectangle on the floor (furniture footprint or wall), world frame."""
    x: float
    y: float
    yaw: float
    half_x: float
    half_y: float
    name: str = ""


def circle_hits(x: float, y: float, r: float, obstacles) -> Obstacle | None:
    """The first obstacle a disc of radius r at (x, y) overlaps, or None."""
    for ob in obstacles:
        c, s = math.cos(ob.yaw), math.sin(ob.yaw)
        dx, dy = x - ob.x, y - ob.y
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        qx = max(abs(lx) - ob.half_x, 0.0)
        qy = max(abs(ly) - ob.half_y, 0.0)
        if qx * qx + qy * qy < r * r:
            return ob
    return None


def move_with_contacts(pose, v: float, w: float, dt: float, radius: float, obstacles,
                       max_step: float = 0.02):
    """Diff-drive in sub-steps of at most ``max_step`` m / rad; on contact the base stops at the
    last free pose. Returns (pose, travelled distance, turned angle, obstacle hit or None)."""
    n = max(1, int(math.ceil(max(abs(v) * dt, abs(w) * dt * radius) / max_step)))
    h = dt / n
    cur = tuple(pose)
    dist = turned = 0.0
    for _ in range(n):
        nxt = diff_drive(cur, v, w, h)
        hit = circle_hits(nxt[0], nxt[1], radius, obstacles)
        if hit is not None and circle_hits(cur[0], cur[1], radius, obstacles) is None:
            return cur, dist, turned, hit
        if hit is not None:
            # already in contact (e.g. spawned touching): only motion that leaves it is allowed
            ob = hit
            d_now = math.hypot(cur[0] - ob.x, cur[1] - ob.y)
            d_next = math.hypot(nxt[0] - ob.x, nxt[1] - ob.y)
            if d_next < d_now - 1e-9:
                return cur, dist, turned, hit
        cur = nxt
        dist += v * h
        turned += w * h
    return cur, dist, turned, None


def odom_update(odom_pose, dist: float, turned: float, noise: OdomNoise,
                rng: np.random.Generator):
    """Dead-reckon the odometry pose from the true travelled distance and turned angle, with the
    biases and random walks of ``noise``."""
    d = dist * (1.0 + noise.linear_scale)
    if noise.linear_sigma > 0 and dist != 0.0:
        d += rng.standard_normal() * noise.linear_sigma * math.sqrt(abs(dist))
    a = turned * (1.0 + noise.angular_scale) + noise.yaw_drift * abs(dist)
    if noise.angular_sigma > 0 and turned != 0.0:
        a += rng.standard_normal() * noise.angular_sigma * math.sqrt(abs(turned))
    x, y, th = odom_pose
    mid = th + a / 2  # midpoint heading: exact enough for small sub-steps
    return x + d * math.cos(mid), y + d * math.sin(mid), wrap_angle(th + a)


